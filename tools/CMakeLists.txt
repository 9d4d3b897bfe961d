# tools/: bench tools, the plant emulator, benchmarks and their results file.
add_subdirectory(bench_results)
add_subdirectory(qrecoverctl)
add_subdirectory(plant)
add_subdirectory(emulator)
add_subdirectory(reach)
add_subdirectory(sim)
add_subdirectory(esc_bench)
add_subdirectory(montecarlo)
