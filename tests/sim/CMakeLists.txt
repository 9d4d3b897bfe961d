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
# nonlinear plant, all reach the target within the horizon.
qrecover_add_gtest(guard_falsification_test
  SOURCES GuardFalsificationTest.cpp
  LIBS qrecover_sim
  LABELS unit)

# Every fault script of tools/emulator/scenarios/faults/ flown in process, each with the reaction
# docs/FAULTS.md promises.
qrecover_add_gtest(fault_scenarios_test
  SOURCES FaultScenariosTest.cpp
  LIBS qrecover_sim
  LABELS unit)
target_compile_definitions(fault_scenarios_test PRIVATE
  QRECOVER_SCENARIOS="${CMAKE_SOURCE_DIR}/tools/emulator/scenarios")

# qrecover-sim as a user runs it: a scenario without a wall is a free release, timed from the
# release; a wall never touched is said, not reported as a hit at 0 s.
set(expect ${CMAKE_SOURCE_DIR}/tests/support/expect-run)
add_test(NAME qrecover_sim_times_a_free_release
  COMMAND ${expect} 0 "in the target set 0\\.0[0-9]+ s after the release"
          $<TARGET_FILE:qrecover-sim> --after 0.5 ${CMAKE_CURRENT_SOURCE_DIR}/data/level_release.toml)
add_test(NAME qrecover_sim_says_the_wall_was_never_touched
  COMMAND ${expect} 1 "the wall was never touched in the 0.5 s flown after the release"
          $<TARGET_FILE:qrecover-sim> --after 0.5 ${CMAKE_CURRENT_SOURCE_DIR}/data/wall_out_of_reach.toml)
# A bad command line: exit 2 and the option named; --help is the usage.
add_test(NAME qrecover_sim_refuses_an_after_out_of_range
  COMMAND ${expect} 2 "--after: 61 is not a number in \\(0, 60\\]"
          $<TARGET_FILE:qrecover-sim> --after 61 ${CMAKE_CURRENT_SOURCE_DIR}/data/level_release.toml)
add_test(NAME qrecover_sim_needs_a_scenario
  COMMAND ${expect} 2 "SCENARIO.toml is required" $<TARGET_FILE:qrecover-sim> --baseline)
add_test(NAME qrecover_sim_help
  COMMAND ${expect} 0 "usage: qrecover-sim" $<TARGET_FILE:qrecover-sim> --help)
set_tests_properties(qrecover_sim_times_a_free_release qrecover_sim_says_the_wall_was_never_touched
  qrecover_sim_refuses_an_after_out_of_range qrecover_sim_needs_a_scenario qrecover_sim_help
  PROPERTIES LABELS unit)

# The attitude estimate under a sustained tilt of the thrust (rotor drag), in closed loop.
qrecover_add_gtest(sustained_thrust_tilt_test
  SOURCES SustainedThrustTiltTest.cpp
  LIBS qrecover_sim
  LABELS unit)

# Hits beyond the paper's: at the CG's height, head-on at 4 m/s, below the CG.
qrecover_add_gtest(hard_hits_test
  SOURCES HardHitsTest.cpp
  LIBS qrecover_montecarlo
  LABELS unit)

# The measurements behind docs/REACHABILITY.md (the 4 m/s rate sweep, one hit or one flip from the
# environment): the same sources with their probes, built on request only, never run by ctest.
foreach(probe hard_hits guard_falsification)
  add_executable(${probe}_probe EXCLUDE_FROM_ALL)
  qrecover_target_defaults(${probe}_probe)
  target_compile_definitions(${probe}_probe PRIVATE QRECOVER_PROBES)
  target_link_libraries(${probe}_probe PRIVATE qrecover_montecarlo GTest::gtest GTest::gtest_main)
endforeach()
target_sources(hard_hits_probe PRIVATE HardHitsTest.cpp)
target_sources(guard_falsification_probe PRIVATE GuardFalsificationTest.cpp)
# The learnt hover thrust: the 2.0 m/s wall hit with the plant's mass +-20 % of the config's and a
# sagging battery holds its height after the recovery.
qrecover_add_gtest(hover_thrust_sim_test
  SOURCES HoverThrustTest.cpp
  LIBS qrecover_sim
  LABELS unit)
target_compile_definitions(hover_thrust_sim_test PRIVATE
  QRECOVER_SCENARIOS="${CMAKE_SOURCE_DIR}/tools/emulator/scenarios")
