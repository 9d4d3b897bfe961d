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
