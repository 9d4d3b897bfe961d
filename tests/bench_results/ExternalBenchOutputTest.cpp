// Reading other tools' benchmark output (tools/bench_results/ExternalBenchOutput.hpp): Google
// Benchmark's JSON and ddsperf ping's latency lines, from samples captured on this project's
// machines (tests/bench_results/samples/), and the errors bad input gets.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "tools/bench_results/ExternalBenchOutput.hpp"

#ifndef QRECOVER_BENCH_SAMPLES
#error "QRECOVER_BENCH_SAMPLES must name tests/bench_results/samples"
#endif

namespace qrecover::bench {
namespace {

std::string sample(const std::string& name) {
  std::ifstream in(std::string(QRECOVER_BENCH_SAMPLES) + "/" + name);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The message of the ExternalOutputError `parse` throws, or "" if it does not throw.
template <class Parse>
std::string errorOf(Parse parse) {
  try {
    parse();
  } catch (const ExternalOutputError& error) {
    return error.what();
  }
  return "";
}

TEST(GbenchJson, ReadsEveryBenchmarkOfACapturedRun) {
  const auto figures = parseGbenchJson(sample("gbench.json"), "gbench.json");
  ASSERT_EQ(figures.size(), 3U);
  EXPECT_EQ(figures[0].name, "estimatorStep");
  EXPECT_DOUBLE_EQ(figures[0].real_ns, 36.6506030273186);
  EXPECT_DOUBLE_EQ(figures[0].cpu_ns, 16.22044663833259);
  EXPECT_EQ(figures[0].iterations, 18080938);
  EXPECT_EQ(figures[1].name, "detectorStep");
  EXPECT_EQ(figures[2].name, "modeLogicStep");
}

TEST(GbenchJson, ConvertsTheTimeUnitToNanoseconds) {
  const auto figures = parseGbenchJson(R"({"benchmarks": [
      {"name": "a", "run_type": "iteration", "iterations": 10, "real_time": 1.5,
       "cpu_time": 1.25, "time_unit": "us"},
      {"name": "b", "run_type": "iteration", "iterations": 10, "real_time": 2,
       "cpu_time": 2, "time_unit": "ms"}]})",
                                       "inline");
  ASSERT_EQ(figures.size(), 2U);
  EXPECT_DOUBLE_EQ(figures[0].real_ns, 1500.0);
  EXPECT_DOUBLE_EQ(figures[0].cpu_ns, 1250.0);
  EXPECT_DOUBLE_EQ(figures[1].real_ns, 2e6);
}

TEST(GbenchJson, WithRepetitionsKeepsTheMedianAggregate) {
  const auto figures = parseGbenchJson(R"({"benchmarks": [
      {"name": "a", "run_name": "a", "run_type": "iteration", "iterations": 5, "real_time": 9,
       "cpu_time": 9, "time_unit": "ns"},
      {"name": "a", "run_name": "a", "run_type": "iteration", "iterations": 5, "real_time": 3,
       "cpu_time": 3, "time_unit": "ns"},
      {"name": "a_mean", "run_name": "a", "run_type": "aggregate", "aggregate_name": "mean",
       "iterations": 2, "real_time": 6, "cpu_time": 6, "time_unit": "ns"},
      {"name": "a_median", "run_name": "a", "run_type": "aggregate", "aggregate_name": "median",
       "iterations": 2, "real_time": 4, "cpu_time": 4, "time_unit": "ns"}]})",
                                       "inline");
  ASSERT_EQ(figures.size(), 1U);
  EXPECT_EQ(figures[0].name, "a");
  EXPECT_DOUBLE_EQ(figures[0].real_ns, 4.0);
}

TEST(GbenchJson, BadInputNamesTheSourceAndTheProblem) {
  EXPECT_NE(errorOf([] { (void)parseGbenchJson("{", "x.json"); }).find("x.json: not JSON"),
            std::string::npos);
  EXPECT_NE(errorOf([] {
              (void)parseGbenchJson(R"({"context": {}})", "x.json");
            }).find("no \"benchmarks\" array"),
            std::string::npos);
  EXPECT_NE(errorOf([] {
              (void)parseGbenchJson(R"({"benchmarks": []})", "x.json");
            }).find("no benchmark"),
            std::string::npos);
  EXPECT_NE(errorOf([] {
              (void)parseGbenchJson(R"({"benchmarks": [{"name": "a", "iterations": 1,
                  "real_time": 1, "cpu_time": 1}]})",
                                    "x.json");
            }).find("x.json: benchmarks[0]: key \"time_unit\" missing"),
            std::string::npos);
  EXPECT_NE(errorOf([] {
              (void)parseGbenchJson(R"({"benchmarks": [{"name": "a", "iterations": 1,
                  "real_time": 1, "cpu_time": 1, "time_unit": "ks"}]})",
                                    "x.json");
            }).find("time_unit 'ks'"),
            std::string::npos);
  EXPECT_NE(errorOf([] {
              (void)parseGbenchJson(R"({"benchmarks": [{"name": "a", "error_occurred": true,
                  "error_message": "no frame accepted"}]})",
                                    "x.json");
            }).find("the benchmark failed: no frame accepted"),
            std::string::npos);
}

TEST(DdsperfPing, SummarisesTheLatencyLinesOfACapturedRun) {
  const DdsperfLatency p = parseDdsperfPing(sample("ddsperf_ping.txt"), "ping.txt");
  EXPECT_EQ(p.seconds, 3U);
  EXPECT_EQ(p.count, 20136U + 20970U + 35588U);
  EXPECT_EQ(p.size_bytes, 12U);
  EXPECT_DOUBLE_EQ(p.min_us, 10.635);
  EXPECT_DOUBLE_EQ(p.median_us, 17.994);  // of 17.994, 18.500, 12.008
  EXPECT_DOUBLE_EQ(p.p99_us, 46.544);
  EXPECT_DOUBLE_EQ(p.max_us, 18053.788);
  const double mean = (24.409 * 20136 + 23.641 * 20970 + 14.369 * 35588) / (20136 + 20970 + 35588);
  EXPECT_NEAR(p.mean_us, mean, 1e-9);
}

TEST(DdsperfPing, NoLatencyLineIsAnError) {
  const std::string no_pong =
      "[1] participant vm:1: new (self)\n[1] 1.000  rss:7.2MB vcsw:5 ivcsw:2 recvUC:0%+0%\n";
  EXPECT_NE(errorOf([&] {
              (void)parseDdsperfPing(no_pong, "ping.txt");
            }).find("ping.txt: no ddsperf latency line"),
            std::string::npos);
}

TEST(DdsperfPing, AMalformedLatencyLineNamesItsLine) {
  const std::string bad =
      "[1] participant vm:1: new (self)\n"
      "[1] 2.002  vm:2 size 12 mean 24.4us min 10.6us 50% 18.0xs 90% 23.3us 99% 46.5us max 59.5us "
      "cnt 20\n";
  EXPECT_NE(errorOf([&] {
              (void)parseDdsperfPing(bad, "ping.txt");
            }).find("ping.txt:2: '18.0xs' is not a time in us"),
            std::string::npos);
  const std::string no_count =
      "[1] 2.002  vm:2 size 12 mean 24.4us min 10.6us 50% 18.0us 90% 23.3us 99% 46.5us max 59.5us "
      "cnt many\n";
  EXPECT_NE(errorOf([&] {
              (void)parseDdsperfPing(no_count, "ping.txt");
            }).find("ping.txt:1: cnt or size is not a whole number"),
            std::string::npos);
}

}  // namespace
}  // namespace qrecover::bench
