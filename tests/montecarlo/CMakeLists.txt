# The Monte Carlo envelope tool (tools/montecarlo): sampling, statistics, and a small sweep on the
# loop core and the plant asserting the envelope claims.
qrecover_add_gtest(montecarlo_test
  SOURCES EnvelopeTest.cpp SummaryTest.cpp AfterTheHitTest.cpp PinnedToTheWallTest.cpp
  LIBS qrecover_montecarlo
  LABELS unit)

# The suites that fly a sweep in their fixture (SetUpTestSuite), each as one ctest test: ctest
# would otherwise run every test of a suite in a process of its own, each flying the sweep again.
add_executable(montecarlo_sweep_test SmallSweepTest.cpp ShardTest.cpp)
qrecover_target_defaults(montecarlo_sweep_test)
target_link_libraries(montecarlo_sweep_test PRIVATE qrecover_montecarlo GTest::gtest
  GTest::gtest_main)
foreach(suite SmallSweep Shards)
  add_test(NAME montecarlo_${suite} COMMAND montecarlo_sweep_test --gtest_filter=${suite}.*)
  set_tests_properties(montecarlo_${suite} PROPERTIES LABELS unit
    SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" FAIL_REGULAR_EXPRESSION "\\[  FAILED  \\]")
endforeach()
add_test(NAME montecarlo_ShardSpec COMMAND montecarlo_sweep_test --gtest_filter=ShardSpec.*)
set_tests_properties(montecarlo_ShardSpec PROPERTIES LABELS unit)

# A campaign on a real single-node Slurm cluster started by the test (munged, slurmctld, slurmd;
# root): 4 shards as a job array, the merge compared byte for byte with the unsharded run, and
# the resumption. About 2 minutes.
add_test(NAME slurm_campaign
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm-campaign-test $<TARGET_FILE:qrecover-montecarlo>)
set_tests_properties(slurm_campaign PROPERTIES LABELS slurm TIMEOUT 1500)

# qrecover-envelope-plot (success over speed x incidence) on five hits of a sweep's CSV.
add_test(NAME envelope_plot
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/envelope_plot_test.py)
set_tests_properties(envelope_plot PROPERTIES LABELS unit
  ENVIRONMENT "QRECOVER_ENVELOPE_PLOT=${CMAKE_SOURCE_DIR}/tools/montecarlo/qrecover-envelope-plot")

# qrecover-montecarlo's command line: a bad count refused with exit 2 and the option named, before
# any run is flown.
set(expect ${CMAKE_SOURCE_DIR}/tests/support/expect-run)
add_test(NAME qrecover_montecarlo_refuses_zero_runs
  COMMAND ${expect} 2 "--runs: 0 is not a number >= 1" $<TARGET_FILE:qrecover-montecarlo> --runs 0)
add_test(NAME qrecover_montecarlo_refuses_a_count_that_is_no_integer
  COMMAND ${expect} 2 "--threads" $<TARGET_FILE:qrecover-montecarlo> --threads 1.5)
add_test(NAME qrecover_montecarlo_refuses_a_shard_beyond_its_count
  COMMAND ${expect} 2 "--shard: 4/4 is not K/N with 0 <= K < N" $<TARGET_FILE:qrecover-montecarlo>
          --shard 4/4 --shard-file unused)
add_test(NAME qrecover_montecarlo_merge_takes_the_campaign_from_its_shards
  COMMAND ${expect} 2 "--runs excludes --merge" $<TARGET_FILE:qrecover-montecarlo>
          --merge unused --runs 5)
add_test(NAME qrecover_montecarlo_help
  COMMAND ${expect} 0 "usage: qrecover-montecarlo" $<TARGET_FILE:qrecover-montecarlo> --help)
set_tests_properties(qrecover_montecarlo_refuses_zero_runs
  qrecover_montecarlo_refuses_a_count_that_is_no_integer qrecover_montecarlo_help
  qrecover_montecarlo_refuses_a_shard_beyond_its_count
  qrecover_montecarlo_merge_takes_the_campaign_from_its_shards
  PROPERTIES LABELS unit)
