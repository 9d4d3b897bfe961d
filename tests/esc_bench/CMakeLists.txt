# The ESC bench tool (tools/esc_bench/): its run against the emulated ESCs on the in-process bus,
# its command line, and the qrecover-esc executable's exit statuses.
qrecover_add_gtest(esc_bench_test
  SOURCES BenchSessionTest.cpp EscBenchOptionsTest.cpp
  LIBS qrecover_esc_bench qrecover_emulator qrecover_can_memory
  LABELS unit)

set(expect ${CMAKE_SOURCE_DIR}/tests/support/expect-run)
add_test(NAME qrecover_esc_help
  COMMAND ${expect} 0 "refuse to run while another node sends"
          $<TARGET_FILE:qrecover-esc> --help)
add_test(NAME qrecover_esc_needs_a_command
  COMMAND ${expect} 2 "no command: raw, motor or status" $<TARGET_FILE:qrecover-esc>)
add_test(NAME qrecover_esc_rejects_a_duration_over_60s
  COMMAND ${expect} 2 "--duration: 61 is not a number in \\(0, 60\\]"
          $<TARGET_FILE:qrecover-esc> --duration 61 raw 0 0 0 0)
add_test(NAME qrecover_esc_rejects_a_command_outside_int14
  COMMAND ${expect} 2 "raw command 9000 is not an integer in -8192..8191"
          $<TARGET_FILE:qrecover-esc> raw 9000 0 0 0)
add_test(NAME qrecover_esc_rejects_a_missing_config
  COMMAND ${expect} 1 "no_such_file.toml: cannot open"
          $<TARGET_FILE:qrecover-esc> --config ${CMAKE_CURRENT_SOURCE_DIR}/no_such_file.toml status)
set_tests_properties(qrecover_esc_help qrecover_esc_needs_a_command
  qrecover_esc_rejects_a_duration_over_60s qrecover_esc_rejects_a_command_outside_int14
  qrecover_esc_rejects_a_missing_config PROPERTIES LABELS unit)
