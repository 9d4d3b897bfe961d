# The Monte Carlo envelope tool (tools/montecarlo): sampling, statistics, and a small sweep on the
# loop core and the plant asserting the envelope claims.
qrecover_add_gtest(montecarlo_test
  SOURCES EnvelopeTest.cpp SummaryTest.cpp SmallSweepTest.cpp
  LIBS qrecover_montecarlo
  LABELS unit)
