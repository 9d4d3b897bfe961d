# qrecover-replay on a collision run flown in process (tools/sim), and its mutations.
qrecover_add_gtest(replay_test
  SOURCES ReplayTest.cpp
  LIBS qrecover_replay qrecover_sim qrecover_test_support
  LABELS unit)
target_compile_definitions(replay_test PRIVATE
  QRECOVER_SCENARIOS="${CMAKE_SOURCE_DIR}/tools/emulator/scenarios"
  QRECOVER_REPLAY_PATH="$<TARGET_FILE:qrecover-replay>")
add_dependencies(replay_test qrecover-replay)
