# Tests of the reachability solver (tools/reach): grid, kernels, analytic validation sets,
# order of convergence, determinism across thread counts, guard table format.
qrecover_add_gtest(reach_test
  SOURCES
    AnalyticSetsTest.cpp
    ConvergenceTest.cpp
    DeterminismTest.cpp
    DimensionsTest.cpp
    DynamicsTest.cpp
    GridTest.cpp
    GuardTableTest.cpp
    KernelTest.cpp
    SolverTest.cpp
  LIBS qrecover_reach
  LABELS unit)

# The loader qrecoverd calls at start: the shipped table, corrupted and mismatched tables.
qrecover_add_gtest(recovery_guard_test
  SOURCES RecoveryGuardTest.cpp
  LIBS qrecover_loop_core
  LABELS unit)
target_compile_definitions(recovery_guard_test PRIVATE
  QRECOVER_SHIPPED_CONFIG="${PROJECT_SOURCE_DIR}/config/qrecoverd.toml"
  QRECOVER_CONFIG_DOC="${PROJECT_SOURCE_DIR}/docs/CONFIG.md")

# The shipped table's coast model of the motor lag: the lag as a third state, flown from the
# table's set against the table's worst-case disturbance.
qrecover_add_gtest(lag_model_test
  SOURCES LagModelTest.cpp
  LIBS qrecover_reach_recovery qrecover_loop_core qrecover_shipped_config_file
  LABELS unit)

# qrecover-reach regenerates the shipped guard table bit for bit from the shipped config, with
# one thread and with two.
foreach(threads 1 2)
  add_test(NAME guard_table_regenerates_${threads}_threads
    COMMAND ${CMAKE_COMMAND}
      -DREACH=$<TARGET_FILE:qrecover-reach>
      -DCONFIG=${PROJECT_SOURCE_DIR}/config/qrecoverd.toml
      -DSHIPPED=${PROJECT_SOURCE_DIR}/config/guard_recovery.qrt
      -DOUT=${CMAKE_CURRENT_BINARY_DIR}/guard_recovery_${threads}.qrt
      -DTHREADS=${threads}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/RegenerateGuardTable.cmake)
  set_tests_properties(guard_table_regenerates_${threads}_threads PROPERTIES LABELS unit)
endforeach()

# The set plots' PNG files, read back through libpng.
qrecover_add_gtest(png_test
  SOURCES PngTest.cpp
  LIBS qrecover_reach_recovery PNG::PNG
  LABELS unit)

# qrecover-reach's command line: a bad value refused with exit 2 and the option named; --list and
# the scheme's names still work.
set(expect ${CMAKE_SOURCE_DIR}/tests/support/expect-run)
add_test(NAME qrecover_reach_refuses_an_unknown_scheme
  COMMAND ${expect} 2 "--scheme: weno7 not in \\{first,eno2,weno5\\}" $<TARGET_FILE:qrecover-reach> --problem x --scheme weno7)
add_test(NAME qrecover_reach_refuses_threads_out_of_range
  COMMAND ${expect} 2 "--threads: 0 is not a number in \\[1, 256\\]"
          $<TARGET_FILE:qrecover-reach> --problem x --threads 0)
add_test(NAME qrecover_reach_needs_a_problem_or_a_config
  COMMAND ${expect} 2 "one of --problem .* or --config is required" $<TARGET_FILE:qrecover-reach>)
add_test(NAME qrecover_reach_lists_the_problems
  COMMAND ${expect} 0 "[a-z]" $<TARGET_FILE:qrecover-reach> --list --scheme eno2)
set_tests_properties(qrecover_reach_refuses_an_unknown_scheme
  qrecover_reach_refuses_threads_out_of_range qrecover_reach_needs_a_problem_or_a_config
  qrecover_reach_lists_the_problems PROPERTIES LABELS unit)
