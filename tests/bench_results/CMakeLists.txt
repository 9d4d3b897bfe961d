# Tests of the results file writer and its CLI (tools/bench_results/).

# The tests read back the JSON they wrote (imported targets are per directory).
find_package(nlohmann_json 3 REQUIRED)

qrecover_add_gtest(bench_results_test
  SOURCES
    ExternalBenchOutputTest.cpp
    GitRevisionTest.cpp
    MachineInfoTest.cpp
    ResultsCliTest.cpp
    ResultsFileTest.cpp
    ResultsTableTest.cpp
  LIBS qrecover_bench_results nlohmann_json::nlohmann_json
  LABELS unit)
# The CLI test runs the real binary.
target_compile_definitions(bench_results_test PRIVATE
  QRECOVER_RESULTS_CLI="$<TARGET_FILE:qrecover-results>"
  QRECOVER_BENCH_SAMPLES="${CMAKE_CURRENT_SOURCE_DIR}/samples")
add_dependencies(bench_results_test qrecover-results)

# qrecover-loop-bench (tools/bench_results/LoopBench.*): a one-second run of the real binary.
qrecover_add_gtest(loop_bench_test
  SOURCES LoopBenchTest.cpp
  LIBS qrecover_loop_bench
  LABELS unit)
target_compile_definitions(loop_bench_test PRIVATE
  QRECOVER_LOOP_BENCH="$<TARGET_FILE:qrecover-loop-bench>")
add_dependencies(loop_bench_test qrecover-loop-bench)

# The benchmark programs' command lines: a bad value refused with exit 2 and the option named,
# before anything is measured; --help is the usage.
set(expect ${CMAKE_SOURCE_DIR}/tests/support/expect-run)
add_test(NAME estimator_bench_refuses_zero_samples
  COMMAND ${expect} 2 "--samples: 0 is not a number >= 1"
          $<TARGET_FILE:qrecover-estimator-bench> --no-record --samples 0)
add_test(NAME ring_bench_refuses_a_count_that_is_no_number
  COMMAND ${expect} 2 "--pairs: many is not a number >= 1"
          $<TARGET_FILE:qrecover-ring-bench> --no-record --pairs many)
add_test(NAME control_bench_refuses_zero_runs
  COMMAND ${expect} 2 "--runs: 0 is not a number >= 1"
          $<TARGET_FILE:qrecover-control-bench> --no-record --runs 0)
add_test(NAME loop_bench_refuses_a_priority_out_of_range
  COMMAND ${expect} 2 "--priority: 100 is not a number in \\[1, 99\\]"
          $<TARGET_FILE:qrecover-loop-bench> --no-record --priority 100)
add_test(NAME loop_bench_refuses_a_configuration_it_cannot_load
  COMMAND ${expect} 2 "cannot load the configuration /nonexistent.toml"
          $<TARGET_FILE:qrecover-loop-bench> --no-record --config /nonexistent.toml)
add_test(NAME dds_latency_needs_a_duration
  COMMAND ${expect} 2 "--duration is required" $<TARGET_FILE:qrecover-dds-latency>)
add_test(NAME reach_bench_refuses_threads_out_of_range
  COMMAND ${expect} 2 "--threads: 300 is not a number in \\[1, 256\\]"
          $<TARGET_FILE:qrecover-reach-bench> --no-record --threads 300)
add_test(NAME estimator_bench_help
  COMMAND ${expect} 0 "usage: qrecover-estimator-bench" $<TARGET_FILE:qrecover-estimator-bench> --help)
set_tests_properties(estimator_bench_refuses_zero_samples ring_bench_refuses_a_count_that_is_no_number
  control_bench_refuses_zero_runs loop_bench_refuses_a_priority_out_of_range
  loop_bench_refuses_a_configuration_it_cannot_load dds_latency_needs_a_duration
  reach_bench_refuses_threads_out_of_range estimator_bench_help PROPERTIES LABELS unit)
