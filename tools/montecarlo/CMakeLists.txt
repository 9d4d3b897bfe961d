# The Monte Carlo envelope of the collision-recovery strategy: sampled wall hits and
# free-air flights on the loop core and the plant (tools/sim), the strategy against the baseline.
add_library(qrecover_montecarlo STATIC Envelope.cpp FreeAirFlight.cpp Sweep.cpp Summary.cpp Shard.cpp)
qrecover_target_defaults(qrecover_montecarlo)
target_link_libraries(qrecover_montecarlo PUBLIC qrecover_sim Threads::Threads)
# The campaign's version: the daemon's (telemetry/BuildInfo.hpp, generated; no DDS linked).
target_include_directories(qrecover_montecarlo PRIVATE ${PROJECT_BINARY_DIR}/telemetry)

add_executable(qrecover-montecarlo qrecover_montecarlo_main.cpp)
qrecover_target_defaults(qrecover-montecarlo)
target_link_libraries(qrecover-montecarlo PRIVATE qrecover_montecarlo qrecover_bench_results qrecover_cli)
