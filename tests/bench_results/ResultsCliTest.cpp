// The qrecover-results command line, run as a child process.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/bench_results/TempDir.hpp"

#ifndef QRECOVER_RESULTS_CLI
#error "QRECOVER_RESULTS_CLI must name the qrecover-results binary"
#endif

namespace qrecover::bench {
namespace {

using testing::readText;
using testing::TempDir;
using testing::writeText;

struct CliRun {
  int exitCode;
  std::string output;  // stdout and stderr
};

CliRun cli(const std::string& args) {
  const std::string command = std::string("'") + QRECOVER_RESULTS_CLI + "' " + args + " 2>&1";
  CliRun run{-1, {}};
  if (FILE* pipe = popen(command.c_str(), "r")) {
    char buffer[512];
    while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) {
      run.output += buffer;
    }
    const int status = pclose(pipe);
    run.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  return run;
}

TEST(ResultsCli, RecordsAndShows) {
  TempDir dir;
  const std::string file = (dir / "results.json").string();
  const CliRun recorded = cli("record --file '" + file +
                              "' --benchmark cyclictest --figure max_latency --unit us --value 57");
  ASSERT_EQ(recorded.exitCode, 0) << recorded.output;
  ASSERT_EQ(cli("record --file='" + file + "' --benchmark=cyclictest --figure=avg_latency " +
                "--unit=us --value=3.25")
                .exitCode,
            0);

  const auto json = nlohmann::json::parse(readText(file));
  ASSERT_EQ(json.at("results").size(), 2U);
  EXPECT_EQ(json.at("results")[1].at("figure"), "max_latency");
  EXPECT_EQ(json.at("results")[1].at("value"), 57.0);
  EXPECT_FALSE(json.at("results")[1].at("machine").get<std::string>().empty());

  const CliRun shown = cli("show --file '" + file + "'");
  ASSERT_EQ(shown.exitCode, 0) << shown.output;
  EXPECT_NE(shown.output.find("BENCHMARK"), std::string::npos) << shown.output;
  EXPECT_NE(shown.output.find("max_latency"), std::string::npos) << shown.output;
  EXPECT_NE(shown.output.find("3.25"), std::string::npos) << shown.output;
}

TEST(ResultsCli, ShowOfAMissingFileSaysSo) {
  TempDir dir;
  const CliRun shown = cli("show --file '" + (dir / "none.json").string() + "'");
  EXPECT_EQ(shown.exitCode, 0);
  EXPECT_NE(shown.output.find("no results"), std::string::npos) << shown.output;
}

TEST(ResultsCli, UsageErrorsExitWith2AndWriteNothing) {
  TempDir dir;
  const std::string file = "--file '" + (dir / "results.json").string() + "' ";
  for (const std::string& args : {
           std::string(""),
           std::string("frobnicate"),
           "record " + file + "--benchmark b --figure f --unit ns",
           "record " + file + "--benchmark b --figure f --unit ns --value abc",
           "record " + file + "--benchmark b --figure f --unit ns --value nan",
           "record " + file + "--benchmark b --figure f --unit ns --value 1 --value 2",
           "record " + file + "--benchmark b --figure f --unit ns --value 1 --colour red",
       }) {
    const CliRun run = cli(args);
    EXPECT_EQ(run.exitCode, 2) << args << "\n" << run.output;
    EXPECT_NE(run.output.find("usage"), std::string::npos) << args;
  }
  EXPECT_TRUE(dir.entries().empty());
}

TEST(ResultsCli, ABadOrMissingValueIsNamedWithItsOption) {
  TempDir dir;
  const std::string file = "--file '" + (dir / "results.json").string() + "' ";
  const CliRun bad = cli("record " + file + "--benchmark b --figure f --unit ns --value abc");
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_NE(bad.output.find("--value: abc is not a finite number"), std::string::npos)
      << bad.output;
  const CliRun missing = cli("import-gbench " + file);
  EXPECT_EQ(missing.exitCode, 2);
  EXPECT_NE(missing.output.find("--json is required"), std::string::npos) << missing.output;
  EXPECT_TRUE(dir.entries().empty());
}

/// The result (benchmark, figure) of a results file, or null.
nlohmann::json findResult(const nlohmann::json& json, const std::string& benchmark,
                          const std::string& figure) {
  for (const auto& r : json.at("results")) {
    if (r.at("benchmark") == benchmark && r.at("figure") == figure) {
      return r;
    }
  }
  return nullptr;
}

TEST(ResultsCli, ImportsGoogleBenchmarkJsonAsOneFigurePerBenchmark) {
  TempDir dir;
  const std::string file = (dir / "results.json").string();
  const CliRun run = cli("import-gbench --file '" + file + "' --json '" + QRECOVER_BENCH_SAMPLES +
                         "/gbench.json'");
  ASSERT_EQ(run.exitCode, 0) << run.output;
  const auto json = nlohmann::json::parse(readText(file));
  ASSERT_EQ(json.at("results").size(), 6U);  // three benchmarks, wall and CPU time each
  const auto estimator = findResult(json, "gbench_pure_steps", "estimatorStep_ns");
  ASSERT_FALSE(estimator.is_null()) << json.dump(2);
  EXPECT_EQ(estimator.at("unit"), "ns");
  EXPECT_DOUBLE_EQ(estimator.at("value").get<double>(), 36.7);
  const auto cpu = findResult(json, "gbench_pure_steps", "detectorStep_cpu_ns");
  ASSERT_FALSE(cpu.is_null());
  EXPECT_DOUBLE_EQ(cpu.at("value").get<double>(), 53.2);
  // Every result carries its context, as every other figure of the file.
  for (const char* key : {"machine", "date", "git_revision"}) {
    EXPECT_TRUE(estimator.contains(key)) << key << "\n" << estimator.dump(2);
  }
}

TEST(ResultsCli, ImportsDdsperfPingUnderItsPrefix) {
  TempDir dir;
  const std::string file = (dir / "results.json").string();
  const CliRun run = cli("import-ddsperf --file '" + file + "' --output '" +
                         QRECOVER_BENCH_SAMPLES + "/ddsperf_ping.txt'");
  ASSERT_EQ(run.exitCode, 0) << run.output;
  const auto json = nlohmann::json::parse(readText(file));
  const auto median = findResult(json, "dds_latency", "ddsperf_ping_median_us");
  ASSERT_FALSE(median.is_null()) << json.dump(2);
  EXPECT_DOUBLE_EQ(median.at("value").get<double>(), 18.0);
  EXPECT_EQ(median.at("unit"), "us");
  const auto trips = findResult(json, "dds_latency", "ddsperf_ping_roundtrips");
  ASSERT_FALSE(trips.is_null());
  EXPECT_DOUBLE_EQ(trips.at("value").get<double>(), 20136.0 + 20970.0 + 35588.0);
}

TEST(ResultsCli, AnImportOfBadOutputFailsNamingItAndWritesNothing) {
  TempDir dir;
  const auto bad = dir / "ping.txt";
  writeText(bad, "[1] participant vm:1: new (self)\n");
  const std::string file = (dir / "results.json").string();
  const CliRun run = cli("import-ddsperf --file '" + file + "' --output '" + bad.string() + "'");
  EXPECT_EQ(run.exitCode, 1) << run.output;
  EXPECT_NE(run.output.find(bad.string() + ": no ddsperf latency line"), std::string::npos)
      << run.output;
  const CliRun missing =
      cli("import-gbench --file '" + file + "' --json '" + (dir / "none.json").string() + "'");
  EXPECT_EQ(missing.exitCode, 1) << missing.output;
  EXPECT_NE(missing.output.find("cannot read"), std::string::npos) << missing.output;
  EXPECT_EQ(dir.entries().size(), 1U);  // only ping.txt: no results file was written
}

TEST(ResultsCli, MalformedFileFailsNamingItAndIsKept) {
  TempDir dir;
  const auto path = dir / "results.json";
  writeText(path, "not json\n");
  const CliRun run =
      cli("record --file '" + path.string() + "' --benchmark b --figure f --unit ns --value 1");
  EXPECT_EQ(run.exitCode, 1) << run.output;
  EXPECT_NE(run.output.find(path.string()), std::string::npos) << run.output;
  EXPECT_EQ(readText(path), "not json\n");
}

}  // namespace
}  // namespace qrecover::bench
