// The qrecover-esc command line and its status text.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tools/esc_bench/EscBenchOptions.hpp"
#include "tools/esc_bench/EscReportText.hpp"

namespace qrecover::escbench {
namespace {

ParsedBenchOptions parse(std::vector<std::string> args) {
  return parseEscBenchOptions(args);
}

TEST(EscBenchOptions, RawTakesFourInt14sNegativeOnesToo) {
  const ParsedBenchOptions parsed =
      parse({"--interface", "vcan3", "raw", "1000", "-1000", "8191", "-8192", "--duration", "2"});
  ASSERT_TRUE(parsed.options) << parsed.error;
  EXPECT_EQ(parsed.options->mode, BenchMode::kRaw);
  EXPECT_EQ(parsed.options->commands, (std::array<std::int16_t, 4>{1000, -1000, 8191, -8192}));
  EXPECT_EQ(parsed.options->interface, "vcan3");
  EXPECT_DOUBLE_EQ(parsed.options->duration_s, 2.0);
  EXPECT_EQ(parsed.options->node_id, 126);
}

TEST(EscBenchOptions, RawRejectsValuesOutsideInt14AndWrongCounts) {
  EXPECT_FALSE(parse({"raw", "8192", "0", "0", "0"}).options);
  EXPECT_FALSE(parse({"raw", "-8193", "0", "0", "0"}).options);
  EXPECT_FALSE(parse({"raw", "1", "2", "3"}).options);
  EXPECT_FALSE(parse({"raw", "1", "2", "3", "4", "5"}).options);
  EXPECT_FALSE(parse({"raw", "1", "2", "x", "4"}).options);
}

TEST(EscBenchOptions, MotorPercentBecomesOneCommand) {
  const ParsedBenchOptions parsed = parse({"motor", "3", "50"});
  ASSERT_TRUE(parsed.options) << parsed.error;
  EXPECT_EQ(parsed.options->mode, BenchMode::kMotor);
  EXPECT_EQ(parsed.options->commands, (std::array<std::int16_t, 4>{0, 0, 4096, 0}));
  EXPECT_EQ(parse({"motor", "1", "100"}).options->commands[0], 8191);
  EXPECT_FALSE(parse({"motor", "0", "50"}).options);
  EXPECT_FALSE(parse({"motor", "5", "50"}).options);
  EXPECT_FALSE(parse({"motor", "2", "101"}).options);
  EXPECT_FALSE(parse({"motor", "2", "-1"}).options);
}

TEST(EscBenchOptions, DurationDefaultsTo5sAndIsAtMost60s) {
  EXPECT_DOUBLE_EQ(parse({"status"}).options->duration_s, 5.0);
  EXPECT_TRUE(parse({"status", "--duration", "60"}).options);
  EXPECT_FALSE(parse({"status", "--duration", "60.5"}).options);
  EXPECT_FALSE(parse({"status", "--duration", "0"}).options);
  EXPECT_FALSE(parse({"status", "--duration"}).options);
}

TEST(EscBenchOptions, RejectsUnknownCommandsAndOptions) {
  EXPECT_FALSE(parse({}).options);
  EXPECT_FALSE(parse({"spin"}).options);
  EXPECT_FALSE(parse({"status", "--frobnicate", "1"}).options);
  EXPECT_FALSE(parse({"status", "--node-id", "0"}).options);
  EXPECT_EQ(parse({"status", "--node-id", "127"}).options->node_id, 127);
  EXPECT_TRUE(parse({"--help"}).options->help);
}

TEST(EscBenchOptions, ABadValueIsRefusedNamingTheOption) {
  EXPECT_NE(parse({"status", "--node-id", "128"}).error.find("--node-id: 128 is not a number"),
            std::string::npos);
  EXPECT_NE(parse({"status", "--duration", "soon"}).error.find("--duration: soon"),
            std::string::npos);
  EXPECT_NE(parse({"status", "--duration"}).error.find("--duration"), std::string::npos);
  EXPECT_NE(parse({"status", "--frobnicate", "1"}).error.find("--frobnicate"), std::string::npos);
}

TEST(EscReportText, SaysWhatAnEscReported) {
  can::EscLinkConfig config;
  can::EscReport report;
  EXPECT_EQ(describeEsc(1, config, report, 0),
            "motor 2 node 21 slot 1: no esc.Status; no NodeStatus");
  report.status_seen = true;
  report.status_time_ns = 10'000'000;
  report.rpm = 14650;
  report.voltage_v = 16.0F;
  report.current_a = 3.5F;
  report.temperature_k = 301.65F;
  report.power_rating_pct = 49;
  report.esc_index = 1;
  report.node_status_seen = true;
  report.node_status_time_ns = 0;
  report.uptime_s = 12;
  EXPECT_EQ(describeEsc(1, config, report, 30'000'000),
            "motor 2 node 21 slot 1: esc.Status 20 ms ago: rpm 14650, 16.00 V, 3.50 A, 301.6 K, "
            "power 49 %, errors 0, index 1; NodeStatus 30 ms ago: uptime 12 s, health OK, mode "
            "OPERATIONAL, reboots 0");
}

}  // namespace
}  // namespace qrecover::escbench
