# The loop core flying the plant in process (tools/sim): deterministic, on the host.
qrecover_add_gtest(closed_loop_sim_test
  SOURCES ClosedLoopSimTest.cpp FalseAlarmTest.cpp
  LIBS qrecover_sim
  LABELS unit)

# The paper's four experiments on the loop core and the plant (figures printed).
qrecover_add_gtest(paper_experiments_test
  SOURCES PaperExperimentsTest.cpp
  LIBS qrecover_sim
  LABELS unit)
target_compile_definitions(paper_experiments_test PRIVATE
  QRECOVER_SCENARIOS="${CMAKE_SOURCE_DIR}/tools/emulator/scenarios")
