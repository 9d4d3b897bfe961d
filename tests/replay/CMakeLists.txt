# qrecover-replay on a collision run flown in process (tools/sim), and its mutations.
qrecover_add_gtest(replay_test
  SOURCES ReplayTest.cpp
  LIBS qrecover_replay qrecover_sim qrecover_test_support
  LABELS unit)
target_compile_definitions(replay_test PRIVATE
  QRECOVER_SCENARIOS="${CMAKE_SOURCE_DIR}/tools/emulator/scenarios"
  QRECOVER_REPLAY_PATH="$<TARGET_FILE:qrecover-replay>")
add_dependencies(replay_test qrecover-replay)

# The command line: a missing value or an unknown option refused with exit 2, the option named.
set(expect ${CMAKE_SOURCE_DIR}/tests/support/expect-run)
add_test(NAME qrecover_replay_refuses_a_config_without_a_file
  COMMAND ${expect} 2 "--config: 1 required" $<TARGET_FILE:qrecover-replay> --config)
add_test(NAME qrecover_replay_refuses_an_unknown_option
  COMMAND ${expect} 2 "not expected: --frobnicate" $<TARGET_FILE:qrecover-replay> --frobnicate x.csv)
add_test(NAME qrecover_replay_needs_a_recording
  COMMAND ${expect} 2 "RECORDING.csv is required" $<TARGET_FILE:qrecover-replay>)
set_tests_properties(qrecover_replay_refuses_a_config_without_a_file
  qrecover_replay_refuses_an_unknown_option qrecover_replay_needs_a_recording
  PROPERTIES LABELS unit)
