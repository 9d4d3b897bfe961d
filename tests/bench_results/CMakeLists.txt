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
