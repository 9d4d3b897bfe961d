# libFuzzer targets for every parser of outside input (-DQRECOVER_FUZZ=ON, clang): the
# configuration, the DroneCAN receive path, the IMU's FIFO, the guard table and the command
# socket (its request parser and its line framing). tools/fuzz builds them and runs each for a
# bounded time from its seed corpus (corpus/<target>/); a crash it finds becomes a regression input in regressions/<target>/, which
# the fuzz run replays first.
add_custom_target(fuzz_targets)

function(qrecover_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  qrecover_target_defaults(${name})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_targets ${name})
endfunction()

qrecover_add_fuzzer(fuzz_config LIBS qrecover_config)
qrecover_add_fuzzer(fuzz_dronecan_rx LIBS qrecover_esc_link qrecover_can_memory)
qrecover_add_fuzzer(fuzz_imu_fifo LIBS qrecover_spi qrecover_emu_imu)
qrecover_add_fuzzer(fuzz_guard_table LIBS qrecover_control)
qrecover_add_fuzzer(fuzz_command LIBS qrecover_command)
qrecover_add_fuzzer(fuzz_command_framing LIBS qrecover_command)
