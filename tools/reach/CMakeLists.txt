# tools/reach/: the Hamilton-Jacobi level-set solver (offline; the daemon never links it, only
# the guard table format header), its CLI qrecover-reach and its benchmark.
#
# Tables must come out bit for bit the same on every x86-64 build host: no FMA contraction
# (-ffp-contract=off, propagated to everything that instantiates the solver's row kernels, i.e.
# the systems' headers) and no -march=native. -O3 lets GCC vectorize the row loops; vectorized
# IEEE adds, multiplies, divides and square roots round exactly as scalar ones, so it does not
# change a bit.
# The row kernels (derivatives, Lax-Friedrichs stage), the hot loops, built three times: for
# the x86-64 baseline (SSE2), AVX2 and AVX-512F, picked at run time by the CPU (Kernels.cpp).
# With contraction off no build emits an FMA, so all give the same bits (tests/reach). Other
# targets (the arm64 cross build) build the baseline only, vectorized for their own SIMD.
set(reach_isas baseline)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$")
  list(APPEND reach_isas avx2 avx512)
endif()
foreach(isa IN LISTS reach_isas)
  add_library(qrecover_reach_fd_${isa} OBJECT KernelsIsa.cpp)
  qrecover_target_defaults(qrecover_reach_fd_${isa})
  target_compile_definitions(qrecover_reach_fd_${isa} PRIVATE QRECOVER_REACH_ISA=${isa})
  target_compile_options(qrecover_reach_fd_${isa} PRIVATE -ffp-contract=off -O3)
  list(APPEND reach_isa_objects $<TARGET_OBJECTS:qrecover_reach_fd_${isa}>)
endforeach()
if(TARGET qrecover_reach_fd_avx2)
  target_compile_options(qrecover_reach_fd_avx2 PRIVATE -mavx2)
  target_compile_options(qrecover_reach_fd_avx512 PRIVATE -mavx512f -mprefer-vector-width=512)
endif()

add_library(qrecover_reach STATIC
  ${reach_isa_objects}
  Kernels.cpp
  Grid.cpp
  GuardTableWriter.cpp
  SlabPool.cpp
  Solver.cpp)
qrecover_target_defaults(qrecover_reach)
target_compile_options(qrecover_reach PUBLIC -ffp-contract=off PRIVATE -O3)
target_link_libraries(qrecover_reach PUBLIC Threads::Threads)

# The quadrotor's recovery sets and the daemon's guard table from a config (the model and its
# constants: control/RecoveryAxisModel.hpp and control/from_config, which the loop core uses too).
add_library(qrecover_reach_recovery STATIC RecoverySets.cpp Png.cpp)
qrecover_target_defaults(qrecover_reach_recovery)
target_compile_options(qrecover_reach_recovery PRIVATE -O3)
target_link_libraries(qrecover_reach_recovery PUBLIC qrecover_reach qrecover_control_from_config qrecover_config
  PRIVATE PNG::PNG)

add_executable(qrecover-reach qrecover_reach_main.cpp)
qrecover_target_defaults(qrecover-reach)
target_compile_options(qrecover-reach PRIVATE -O3)
target_link_libraries(qrecover-reach PRIVATE qrecover_reach qrecover_reach_recovery qrecover_cli)

add_executable(qrecover-reach-bench reach_bench.cpp)
qrecover_target_defaults(qrecover-reach-bench)
target_compile_options(qrecover-reach-bench PRIVATE -O3)
target_link_libraries(qrecover-reach-bench PRIVATE qrecover_reach qrecover_bench_results qrecover_cli)
