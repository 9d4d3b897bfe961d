# qrecover-replay on a collision run flown in process (tools/sim), and its mutations.
qrecover_add_gtest(replay_test
  SOURCES ReplayTest.cpp
  LIBS qrecover_replay qrecover_sim
  LABELS unit)
target_compile_definitions(replay_test PRIVATE
  QRECOVER_SCENARIOS="${CMAKE_SOURCE_DIR}/tools/emulator/scenarios")
