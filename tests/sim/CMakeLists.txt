# The loop core flying the plant in process (tools/sim): deterministic, on the host.
qrecover_add_gtest(closed_loop_sim_test
  SOURCES ClosedLoopSimTest.cpp
  LIBS qrecover_sim
  LABELS unit)
