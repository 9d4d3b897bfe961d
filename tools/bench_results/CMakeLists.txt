# The results file bench/results.json and the tools that write it: the
# library every benchmark records through, the qrecover-results CLI for
# shell-driven benchmarks, and the SPSC ring benchmark.

find_package(nlohmann_json 3 REQUIRED)

add_library(qrecover_bench_results STATIC
  BuildPaths.cpp
  ExternalBenchOutput.cpp
  GitRevision.cpp
  MachineInfo.cpp
  OtherWorkMeter.cpp
  ResultsFile.cpp
  ResultsJson.cpp
  ResultsTable.cpp
  RunContext.cpp)
qrecover_target_defaults(qrecover_bench_results)
# JSON stays an implementation detail: no public header includes it.
target_link_libraries(qrecover_bench_results PRIVATE nlohmann_json::nlohmann_json)
# The default results file and the tree whose git revision is recorded.
set_source_files_properties(BuildPaths.cpp PROPERTIES COMPILE_DEFINITIONS
  "QRECOVER_DEFAULT_RESULTS_FILE=\"${CMAKE_SOURCE_DIR}/bench/results.json\";QRECOVER_SOURCE_DIR=\"${CMAKE_SOURCE_DIR}\"")

add_executable(qrecover-results qrecover_results_main.cpp)
qrecover_target_defaults(qrecover-results)
target_link_libraries(qrecover-results PRIVATE qrecover_bench_results qrecover_cli)

add_executable(qrecover-ring-bench ring_bench.cpp)
qrecover_target_defaults(qrecover-ring-bench)
target_link_libraries(qrecover-ring-bench PRIVATE qrecover_bench_results Threads::Threads qrecover_cli)

add_executable(qrecover-estimator-bench estimator_bench.cpp)
qrecover_target_defaults(qrecover-estimator-bench)
target_link_libraries(qrecover-estimator-bench PRIVATE qrecover_bench_results qrecover_estimation qrecover_cli)

add_executable(qrecover-control-bench control_bench.cpp)
qrecover_target_defaults(qrecover-control-bench)
target_link_libraries(qrecover-control-bench PRIVATE qrecover_cli
  qrecover_bench_results qrecover_control qrecover_estimation qrecover_loop_core
  qrecover_shipped_config_file)

# qrecoverd's real-time loop on the emulated vehicle in process: wake-up lateness, cycle and stage
# times (tools/qrecover-bench sets it beside cyclictest).
add_library(qrecover_loop_bench STATIC LoopBench.cpp)
qrecover_target_defaults(qrecover_loop_bench)
target_link_libraries(qrecover_loop_bench PUBLIC qrecover_realtime qrecover_telemetry qrecover_sim Threads::Threads)

add_executable(qrecover-loop-bench loop_latency_bench.cpp)
qrecover_target_defaults(qrecover-loop-bench)
target_link_libraries(qrecover-loop-bench PRIVATE qrecover_loop_bench qrecover_bench_results qrecover_cli)

# A plain Cyclone DDS subscriber of rt/qrecover/state in its own process: the delivery latency
# beside qrecover-loop-bench --dds (tools/qrecover-bench).
add_executable(qrecover-dds-latency dds_latency_main.cpp)
qrecover_target_defaults(qrecover-dds-latency)
target_link_libraries(qrecover-dds-latency PRIVATE qrecover_loop_bench qrecover_telemetry qrecover_cli)

# The pure steps under Google Benchmark (Debian libbenchmark-dev), built whenever it is installed
# (tools/test installs it, so the benchmarks build there and do not rot).
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(qrecover-gbench gbench/pure_steps_gbench.cpp)
  qrecover_target_defaults(qrecover-gbench)
  target_link_libraries(qrecover-gbench PRIVATE benchmark::benchmark
    qrecover_control qrecover_estimation qrecover_loop_core qrecover_dronecan qrecover_spi
    qrecover_shipped_config_file)
else()
  message(STATUS "Google Benchmark not found (libbenchmark-dev): qrecover-gbench not built")
endif()
