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

# Its own binary: it replaces the global operator new/delete and malloc/free.
qrecover_add_gtest(closed_loop_alloc_test
  SOURCES closed_loop_alloc_test.cpp
  LIBS qrecover_sim qrecover_alloc_counter
  LABELS unit)
target_compile_definitions(closed_loop_alloc_test PRIVATE
  QRECOVER_SCENARIOS="${CMAKE_SOURCE_DIR}/tools/emulator/scenarios")

# States inside the shipped recovery capture set, flown by the loop core (ClosedLoopSim) on the
# nonlinear plant, all reach the target within the horizon (issue 6).
qrecover_add_gtest(guard_falsification_test
  SOURCES GuardFalsificationTest.cpp
  LIBS qrecover_sim
  LABELS unit)

# Every fault script of tools/emulator/scenarios/faults/ flown in process, each with the reaction
# docs/FAULTS.md promises (issue 8).
qrecover_add_gtest(fault_scenarios_test
  SOURCES FaultScenariosTest.cpp
  LIBS qrecover_sim
  LABELS unit)
target_compile_definitions(fault_scenarios_test PRIVATE
  QRECOVER_SCENARIOS="${CMAKE_SOURCE_DIR}/tools/emulator/scenarios")

# The learnt hover thrust: the 2.0 m/s wall hit with the plant's mass +-20 % of the config's and a
# sagging battery holds its height after the recovery.
qrecover_add_gtest(hover_thrust_sim_test
  SOURCES HoverThrustTest.cpp
  LIBS qrecover_sim
  LABELS unit)
target_compile_definitions(hover_thrust_sim_test PRIVATE
  QRECOVER_SCENARIOS="${CMAKE_SOURCE_DIR}/tools/emulator/scenarios")
