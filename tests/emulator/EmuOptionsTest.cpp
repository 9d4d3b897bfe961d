// The qrecover-emu command line: what it sets, and that a bad one is refused naming the option.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tools/emulator/EmuOptions.hpp"

namespace qrecover::emu {
namespace {

TEST(EmuOptions, SetsEveryOption) {
  const ParsedOptions parsed =
      parseEmuOptions({"--config", "q.toml", "--interface", "vcan3", "--duration", "2.5",
                       "--log-status", "--trace", "t.csv", "--resume-after-timeout", "--scenario",
                       "s.toml", "--truth", "g.csv", "--no-imu", "--open-loop", "--hold", "0.5"});
  ASSERT_TRUE(parsed.options) << parsed.error;
  const EmuOptions& o = *parsed.options;
  EXPECT_EQ(o.config_path, "q.toml");
  EXPECT_EQ(o.interface, "vcan3");
  EXPECT_DOUBLE_EQ(o.duration_s, 2.5);
  EXPECT_TRUE(o.log_status);
  EXPECT_EQ(o.trace_path, "t.csv");
  EXPECT_TRUE(o.resume_after_timeout);
  EXPECT_EQ(o.scenario_path, "s.toml");
  EXPECT_EQ(o.truth_path, "g.csv");
  EXPECT_FALSE(o.imu);
  EXPECT_TRUE(o.open_loop);
  EXPECT_DOUBLE_EQ(o.hold_s, 0.5);
  EXPECT_FALSE(o.help);
}

TEST(EmuOptions, DefaultsKeepTheImuAndRunUntilASignal) {
  const ParsedOptions parsed = parseEmuOptions({"--config", "q.toml"});
  ASSERT_TRUE(parsed.options) << parsed.error;
  EXPECT_TRUE(parsed.options->imu);
  EXPECT_DOUBLE_EQ(parsed.options->duration_s, 0.0);
  EXPECT_DOUBLE_EQ(parsed.options->hold_s, 0.0);
}

TEST(EmuOptions, HelpNeedsNoConfig) {
  const ParsedOptions parsed = parseEmuOptions({"--help"});
  ASSERT_TRUE(parsed.options) << parsed.error;
  EXPECT_TRUE(parsed.options->help);
}

TEST(EmuOptions, RefusesABadValueNamingTheOption) {
  for (const char* bad : {"-1", "x", "nan", "inf", ""}) {
    const ParsedOptions parsed = parseEmuOptions({"--config", "q.toml", "--hold", bad});
    EXPECT_FALSE(parsed.options) << bad;
    EXPECT_NE(parsed.error.find("--hold"), std::string::npos) << parsed.error;
  }
  const ParsedOptions duration = parseEmuOptions({"--config", "q.toml", "--duration", "soon"});
  EXPECT_FALSE(duration.options);
  EXPECT_NE(duration.error.find("--duration: soon is not a number >= 0"), std::string::npos)
      << duration.error;
}

TEST(EmuOptions, RefusesAMissingConfigOrValueAndUnknownWords) {
  EXPECT_NE(parseEmuOptions({}).error.find("--config"), std::string::npos);
  EXPECT_NE(parseEmuOptions({"--config"}).error.find("--config"), std::string::npos);
  EXPECT_NE(parseEmuOptions({"--config", "q.toml", "--frobnicate"}).error.find("--frobnicate"),
            std::string::npos);
  EXPECT_FALSE(parseEmuOptions({"--config", "q.toml", "extra"}).options);
}

}  // namespace
}  // namespace qrecover::emu
