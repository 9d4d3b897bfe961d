# The Monte Carlo envelope tool (tools/montecarlo): sampling, statistics, and a small sweep on the
# loop core and the plant asserting the envelope claims.
qrecover_add_gtest(montecarlo_test
  SOURCES EnvelopeTest.cpp SummaryTest.cpp SmallSweepTest.cpp AfterTheHitTest.cpp
  PinnedToTheWallTest.cpp
  LIBS qrecover_montecarlo
  LABELS unit)

# qrecover-montecarlo's command line: a bad count refused with exit 2 and the option named, before
# any run is flown.
set(expect ${CMAKE_SOURCE_DIR}/tests/support/expect-run)
add_test(NAME qrecover_montecarlo_refuses_zero_runs
  COMMAND ${expect} 2 "--runs: 0 is not a number >= 1" $<TARGET_FILE:qrecover-montecarlo> --runs 0)
add_test(NAME qrecover_montecarlo_refuses_a_count_that_is_no_integer
  COMMAND ${expect} 2 "--threads" $<TARGET_FILE:qrecover-montecarlo> --threads 1.5)
add_test(NAME qrecover_montecarlo_help
  COMMAND ${expect} 0 "usage: qrecover-montecarlo" $<TARGET_FILE:qrecover-montecarlo> --help)
set_tests_properties(qrecover_montecarlo_refuses_zero_runs
  qrecover_montecarlo_refuses_a_count_that_is_no_integer qrecover_montecarlo_help
  PROPERTIES LABELS unit)
