include(GoogleTest)
find_package(GTest REQUIRED)

# `cmake --build DIR --target tsan_tests` builds just the test binaries
# labelled `tsan` (what tools/test runs under ThreadSanitizer).
add_custom_target(tsan_tests)

# The unit tests that also run on arm64: tools/test cross-builds them
# (cmake/toolchain-aarch64-linux-gnu.cmake, target arm64_tests) and runs the label
# `arm64` under qemu-user. The vehicle's code whose results could depend on the CPU
# (char signedness, alignment, FMA contraction, which GCC does by default on
# aarch64): the DroneCAN codec and the CAN transport's pure parts, the
# configuration, the IMU driver and its FIFO parsing, the estimator and the
# collision detector, the controller and the allocation, the loop core, the
# guard-table loader with the shipped table and the command protocol; and that the
# estimator allocates nothing there either. Left to amd64: the long closed-loop
# simulations (paper experiments, Monte Carlo, falsification: minutes under
# emulation, and the plant is a bench tool), the reachability solver (offline, on
# the development machine: its table ships as data), the ring's stress test (under
# qemu-user the host's x86 memory order applies, so it proves nothing about arm64's
# weaker one, and its spinning threads take minutes), the tests that start other
# programs of the build (no binfmt_misc for arm64 here), the other allocation
# tests (a property of the code paths, not of the CPU), and the telemetry tests
# (their in-process DDS publisher tests did not finish in 10 minutes under
# qemu-user; not yet understood), and the flight-state file's tests (their FIFO test spun at
# 100 % CPU for over 10 minutes under qemu-user, in a thread blocked on the FIFO's open; natively
# it returns at once; not yet understood: the state file's parser is fuzzed instead).
set(QRECOVER_ARM64_TESTS
  dronecan_test can_transport_test config_test icm42688_test estimation_test
  estimation_alloc_test collision_detector_test control_test loop_core_test recovery_guard_test
  command_protocol_test)
add_custom_target(arm64_tests)

# qrecover_add_gtest(NAME SOURCES a.cpp ... LIBS lib ... [LABELS l ...])
# Builds one GoogleTest binary and registers each of its test cases with
# ctest. Tests labelled `vcan` need SocketCAN and run inside the test VM
# (tools/vm-run); a GTEST_SKIP in them is reported by ctest as skipped, which
# tools/test counts as a failure there.
function(qrecover_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  qrecover_target_defaults(${name})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  if("tsan" IN_LIST ARG_LABELS)
    add_dependencies(tsan_tests ${name})
  endif()
  if(name IN_LIST QRECOVER_ARM64_TESTS)
    list(APPEND ARG_LABELS arm64)
    add_dependencies(arm64_tests ${name})
  endif()
  # gtest_discover_tests (CMake 3.25) splits a list-valued PROPERTIES entry,
  # so it gets the first label only; a file that ctest reads after the
  # discovered tests gives every test of the binary all its labels.
  list(GET ARG_LABELS 0 first_label)
  gtest_discover_tests(${name}
    DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${first_label}" SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
  list(LENGTH ARG_LABELS label_count)
  if(label_count GREATER 1)
    set(labels_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
    file(WRITE ${labels_file} "foreach(test IN LISTS ${name}_TESTS)\n"
      "  set_tests_properties(\"\${test}\" PROPERTIES LABELS \"${ARG_LABELS}\")\n"
      "endforeach()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_file})
  endif()
endfunction()

# qrecover_test_uses_hooks(TARGET): TARGET runs qrecoverd-test-hooks where a test needs one of the
# --test-only-* options (tests/support/DaemonBinary.hpp). Without QRECOVER_TEST_HOOKS those tests
# skip, which tools/test (which sets the option) would count as failures.
function(qrecover_test_uses_hooks target)
  if(QRECOVER_TEST_HOOKS)
    target_compile_definitions(${target} PRIVATE
      QRECOVERD_TEST_HOOKS_PATH="$<TARGET_FILE:qrecoverd-test-hooks>")
    add_dependencies(${target} qrecoverd-test-hooks)
  endif()
endfunction()
