# The Monte Carlo envelope of the collision-recovery strategy: sampled wall hits and
# free-air flights on the loop core and the plant (tools/sim), the strategy against the baseline.
add_library(qrecover_montecarlo STATIC Envelope.cpp FreeAirFlight.cpp Sweep.cpp Summary.cpp)
qrecover_target_defaults(qrecover_montecarlo)
target_link_libraries(qrecover_montecarlo PUBLIC qrecover_sim Threads::Threads)

add_executable(qrecover-montecarlo qrecover_montecarlo_main.cpp)
qrecover_target_defaults(qrecover-montecarlo)
target_link_libraries(qrecover-montecarlo PRIVATE qrecover_montecarlo qrecover_bench_results qrecover_cli)
