// qrecover-top's command line as a script meets it: --help, a value out of range named with
// its option, --once that finds nobody publishing, and a live run without a terminal.
#include <gtest/gtest.h>
#include <unistd.h>

#include <string>

#include "tests/support/Subprocess.hpp"

namespace {

using namespace std::chrono_literals;
using qrecover::testing::runProgram;

// Nobody publishes here: the domains the other tests use are 100..199 and 200..229.
const std::string kQuietDomain = "231";

TEST(TopCli, HelpPrintsTheUsageAndSucceeds) {
  const auto run = runProgram({QRECOVER_TOP_PATH, "--help"}, 10s);
  EXPECT_EQ(run.status, 0);
  EXPECT_NE(run.output.find("usage: qrecover-top"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("--once"), std::string::npos) << run.output;
}

TEST(TopCli, AValueOutOfRangeIsNamedWithItsOption) {
  const auto run = runProgram({QRECOVER_TOP_PATH, "--domain", "999"}, 10s);
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.output.find("--domain: 999 is not a number in [0, 232]"), std::string::npos)
      << run.output;
  const auto unknown = runProgram({QRECOVER_TOP_PATH, "--colour"}, 10s);
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.output.find("--colour"), std::string::npos) << unknown.output;
  EXPECT_NE(unknown.output.find("usage: qrecover-top"), std::string::npos) << unknown.output;
  const auto not_a_number = runProgram({QRECOVER_TOP_PATH, "--width", "wide"}, 10s);
  EXPECT_EQ(not_a_number.status, 2);
  EXPECT_NE(not_a_number.output.find("--width: wide is not a number in [20, 1000]"),
            std::string::npos)
      << not_a_number.output;
}

TEST(TopCli, OnceWithNobodyPublishingFailsAndSaysWhere) {
  const auto run = runProgram({QRECOVER_TOP_PATH, "--once", "--domain", kQuietDomain, "--interface",
                               "lo", "--timeout", "0.5"},
                              20s);
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.output.find("no data on rt/qrecover/state_lite (domain 231 on lo)"),
            std::string::npos)
      << run.output;
}

TEST(TopCli, TheLiveDashboardNeedsATerminal) {
  // runProgram gives it no terminal (stdout is a file).
  const auto run =
      runProgram({QRECOVER_TOP_PATH, "--domain", kQuietDomain, "--interface", "lo"}, 20s);
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.output.find("must be a terminal (or use --once)"), std::string::npos) << run.output;
}

}  // namespace
