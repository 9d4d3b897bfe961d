// The loader as a whole: unknown keys, syntax errors, missing files, several errors at once,
// the error format, and a hand-checked file that sets every member.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "config/BoundedFile.hpp"
#include "config/ConfigLoader.hpp"

namespace qrecover::config {
namespace {

const std::filesystem::path kData = QRECOVER_CONFIG_TEST_DATA;

std::vector<std::pair<int, std::string>> linesAndKeys(const LoadResult& result) {
  std::vector<std::pair<int, std::string>> found;
  for (const auto& error : result.errors) {
    found.emplace_back(error.line, error.key);
  }
  return found;
}

TEST(ConfigLoaderTest, EmptyFileGivesTheDefaults) {
  const auto result = loadString("", "empty.toml");
  ASSERT_TRUE(result.ok());
  EXPECT_TRUE(result.errors.empty());
  EXPECT_EQ(*result.config, defaults());
}

TEST(ConfigLoaderTest, EmptySectionsGiveTheDefaults) {
  const auto result =
      loadString("[airframe]\n[can]\n[esc]\n[loop]\n[imu]\n[command]\n", "sections.toml");
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(*result.config, defaults());
}

TEST(ConfigLoaderTest, ReadsEveryMemberOfAFileThatSetsThemAll) {
  const auto result = loadFile(kData / "all_non_default.toml");
  ASSERT_TRUE(result.ok()) << (result.errors.empty() ? "" : result.errors.front().toString());
  const Config& c = *result.config;
  EXPECT_DOUBLE_EQ(c.airframe.mass_kg, 1.25);
  EXPECT_EQ(c.airframe.inertia_kg_m2, (std::array<double, 3>{0.011, 0.012, 0.021}));
  EXPECT_DOUBLE_EQ(c.airframe.arm_length_m, 0.25);
  EXPECT_DOUBLE_EQ(c.airframe.max_thrust_per_motor_n, 30.5);
  EXPECT_DOUBLE_EQ(c.airframe.motor_time_constant_up_s, 0.02);
  EXPECT_DOUBLE_EQ(c.airframe.motor_time_constant_down_s, 0.04);
  EXPECT_DOUBLE_EQ(c.airframe.yaw_torque_per_thrust_m, 0.0025);
  EXPECT_EQ(c.can.interface, "vcan0");
  EXPECT_EQ(c.can.node_id, 100);
  EXPECT_EQ(c.can.raw_command_priority, 7);
  EXPECT_EQ(c.can.arming_status_rate_hz, 5);
  EXPECT_EQ(c.can.node_status_rate_hz, 2);
  EXPECT_EQ(c.esc.node_ids, (std::array<int, 4>{31, 32, 33, 34}));
  EXPECT_EQ(c.esc.esc_index, (std::array<int, 4>{2, 3, 0, 1}));
  EXPECT_DOUBLE_EQ(c.esc.idle_throttle, 0.1);
  EXPECT_EQ(c.esc.status_timeout_ms, 250);
  EXPECT_EQ(c.loop.rate_hz, 400);
  EXPECT_EQ(c.loop.priority, 90);
  EXPECT_EQ(c.loop.cpu, -1);
  EXPECT_EQ(c.loop.telemetry_cpu, 3);
  EXPECT_TRUE(c.loop.allow_non_realtime);
  EXPECT_EQ(c.loop.ring_capacity, 65536U);
  EXPECT_EQ(c.imu.spi_device, "/dev/spidev1.2");
  EXPECT_EQ(c.imu.spi_speed_hz, 24000000);
  EXPECT_EQ(c.imu.spi_mode, 3);
  EXPECT_EQ(c.imu.odr_hz, 8000);
  EXPECT_EQ(c.command.socket_path, "/tmp/qrecoverd.sock");
  EXPECT_EQ(c.command.group, "wheel");
  EXPECT_EQ(c.command.setpoint_timeout_ms, 1000);
}

TEST(ConfigLoaderTest, ErrorTextNamesFileLineColumnKeyAndRange) {
  const auto result = loadString("[loop]\npriority = 120\n", "qrecoverd.toml");
  ASSERT_EQ(result.errors.size(), 1U);
  EXPECT_EQ(result.errors[0].toString(),
            "qrecoverd.toml:2:12: loop.priority = 120 is out of range: allowed 1..99 (integer)");
  EXPECT_EQ(result.errors[0].key, "loop.priority");
  EXPECT_EQ(result.errors[0].line, 2);
  EXPECT_EQ(result.errors[0].column, 12);
}

TEST(ConfigLoaderTest, RangeMessagesCarryTheUnit) {
  const auto result = loadString("[airframe]\nmass_kg = 30.0\n", "unit.toml");
  ASSERT_EQ(result.errors.size(), 1U);
  EXPECT_EQ(result.errors[0].message,
            "airframe.mass_kg = 30.0 is out of range: allowed 0.05..20 kg (float)");
}

TEST(ConfigLoaderTest, AnIntegerIsAcceptedForAFloatKey) {
  const auto result = loadString("[airframe]\nmass_kg = 2\ninertia_kg_m2 = [1, 0.5, 1]\n", "t");
  ASSERT_TRUE(result.ok());
  EXPECT_DOUBLE_EQ(result.config->airframe.mass_kg, 2.0);
  EXPECT_EQ(result.config->airframe.inertia_kg_m2, (std::array<double, 3>{1.0, 0.5, 1.0}));
}

TEST(ConfigLoaderTest, AFloatIsRejectedForAnIntegerKeyEvenIfWhole) {
  const auto result = loadString("[loop]\nrate_hz = 1000.0\n", "t.toml");
  ASSERT_EQ(result.errors.size(), 1U);
  EXPECT_EQ(result.errors[0].message,
            "loop.rate_hz = 1000.0 has the wrong type (float): allowed 100..8000 Hz (integer)");
}

TEST(ConfigLoaderTest, ANumberIsRejectedForABooleanKey) {
  const auto result = loadString("[loop]\nallow_non_realtime = 1\n", "t.toml");
  ASSERT_EQ(result.errors.size(), 1U);
  EXPECT_EQ(result.errors[0].message,
            "loop.allow_non_realtime = 1 has the wrong type (integer): allowed true or false "
            "(boolean)");
}

TEST(ConfigLoaderTest, AnArrayOfTheWrongLengthIsRejected) {
  const auto result = loadString("[esc]\nnode_ids = [20, 21, 22]\n", "t.toml");
  ASSERT_EQ(result.errors.size(), 1U);
  EXPECT_EQ(result.errors[0].key, "esc.node_ids");
  EXPECT_EQ(result.errors[0].message.rfind("esc.node_ids = [", 0), 0U) << result.errors[0].message;
  EXPECT_NE(
      result.errors[0].message.find("has 3 elements: allowed an array of 4, each 1..125 (integer)"),
      std::string::npos)
      << result.errors[0].message;
}

TEST(ConfigLoaderTest, DottedKeysAtTopLevelAreTheSameKeys) {
  const auto result = loadString("loop.priority = 42\nimu.odr_hz = 2000\n", "dotted.toml");
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result.config->loop.priority, 42);
  EXPECT_EQ(result.config->imu.odr_hz, 2000);
}

TEST(ConfigLoaderTest, UnknownTopLevelKeyIsAnError) {
  const auto result = loadString("verbose = true\n", "t.toml");
  ASSERT_FALSE(result.ok());
  ASSERT_EQ(result.errors.size(), 1U);
  EXPECT_EQ(result.errors[0].key, "verbose");
  EXPECT_EQ(result.errors[0].line, 1);
  EXPECT_EQ(result.errors[0].column, 1);
  EXPECT_EQ(result.errors[0].message,
            "verbose is an unknown top-level key: allowed sections airframe, can, esc, loop, imu, "
            "estimator, control, recovery, reachability, command, dds");
}

TEST(ConfigLoaderTest, UnknownKeyInASectionIsAnError) {
  const auto result = loadString("[loop]\nrate_hz = 500\nprio = 3\n", "t.toml");
  ASSERT_FALSE(result.ok());
  ASSERT_EQ(result.errors.size(), 1U);
  EXPECT_EQ(result.errors[0].key, "loop.prio");
  EXPECT_EQ(result.errors[0].line, 3);
  EXPECT_EQ(result.errors[0].column, 1);
  EXPECT_EQ(result.errors[0].message,
            "loop.prio is an unknown key in [loop]: allowed keys rate_hz, priority, cpu, "
            "telemetry_cpu, allow_non_realtime, ring_capacity");
}

TEST(ConfigLoaderTest, UnknownSubtableInASectionIsAnError) {
  const auto result = loadString("[loop.extra]\nx = 1\n", "t.toml");
  ASSERT_EQ(result.errors.size(), 1U);
  EXPECT_EQ(result.errors[0].key, "loop.extra");
  EXPECT_EQ(result.errors[0].line, 1);
}

TEST(ConfigLoaderTest, UnknownSectionIsOneError) {
  const auto result = loadString("[loop]\n\n[motors]\ncount = 4\n", "t.toml");
  ASSERT_FALSE(result.ok());
  ASSERT_EQ(result.errors.size(), 1U) << "its keys are not reported one by one";
  EXPECT_EQ(result.errors[0].key, "motors");
  EXPECT_EQ(result.errors[0].line, 3);
  EXPECT_NE(result.errors[0].message.find("[motors] is an unknown section"), std::string::npos);
}

TEST(ConfigLoaderTest, ASectionThatIsNotATableIsAnError) {
  const auto result = loadString("loop = 5\n", "t.toml");
  ASSERT_EQ(result.errors.size(), 1U);
  EXPECT_EQ(result.errors[0].key, "loop");
  EXPECT_EQ(result.errors[0].message, "loop has the wrong type (integer): allowed a table [loop]");
}

TEST(ConfigLoaderTest, SyntaxErrorReportsTheParsersPositionAndText) {
  const auto result = loadFile(kData / "syntax_error.toml");
  ASSERT_FALSE(result.ok());
  ASSERT_EQ(result.errors.size(), 1U);
  const auto& error = result.errors[0];
  EXPECT_EQ(error.file, (kData / "syntax_error.toml").string());
  EXPECT_EQ(error.line, 3);
  EXPECT_GT(error.column, 0);
  EXPECT_EQ(error.key, "");
  EXPECT_EQ(error.message.rfind("syntax error: ", 0), 0U) << error.message;
  EXPECT_GT(error.message.size(), std::string("syntax error: ").size());
}

TEST(ConfigLoaderTest, DuplicateKeyIsASyntaxError) {
  const auto result = loadString("[loop]\npriority = 10\npriority = 20\n", "t.toml");
  ASSERT_EQ(result.errors.size(), 1U);
  EXPECT_EQ(result.errors[0].line, 3);
  EXPECT_EQ(result.errors[0].message.rfind("syntax error: ", 0), 0U);
}

TEST(ConfigLoaderTest, MissingFileIsOneErrorNamingTheFile) {
  const std::filesystem::path path = kData / "no_such_file.toml";
  const auto result = loadFile(path);
  ASSERT_FALSE(result.ok());
  ASSERT_EQ(result.errors.size(), 1U);
  EXPECT_EQ(result.errors[0].file, path.string());
  EXPECT_EQ(result.errors[0].line, 0);
  EXPECT_EQ(result.errors[0].toString(),
            path.string() + ": cannot open: No such file or directory");
}

TEST(ConfigLoaderTest, ADirectoryIsOneErrorNamingIt) {
  const auto result = loadFile(kData);
  ASSERT_EQ(result.errors.size(), 1U);
  EXPECT_EQ(result.errors[0].toString(),
            kData.string() + ": cannot read: is a directory, not a regular file");
}

// Only a regular file is read: a FIFO with no writer would block the reader forever (the test's
// timeout is the failure), a device like /dev/zero would never end.
TEST(ConfigLoaderTest, AFifoOrADeviceIsOneErrorAndNeverBlocks) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("config_fifo_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path fifo = dir / "fifo.toml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto from_fifo = loadFile(fifo);
  std::filesystem::remove_all(dir);
  ASSERT_EQ(from_fifo.errors.size(), 1U);
  EXPECT_EQ(from_fifo.errors[0].toString(),
            fifo.string() + ": cannot read: is a FIFO, not a regular file");

  const auto from_device = loadFile("/dev/zero");
  ASSERT_EQ(from_device.errors.size(), 1U);
  EXPECT_EQ(from_device.errors[0].toString(),
            "/dev/zero: cannot read: is a character device, not a regular file");
}

TEST(ConfigLoaderTest, AFileLargerThanTheLimitIsRefusedUnread) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("config_big_" + std::to_string(::getpid()));
  {
    std::ofstream out(path);
    out << std::string(kMaxConfigBytes, '#') << "\n";  // one comment line, one byte too many
  }
  const auto result = loadFile(path);
  std::filesystem::remove(path);
  ASSERT_EQ(result.errors.size(), 1U);
  EXPECT_EQ(result.errors[0].line, 0);
  EXPECT_NE(result.errors[0].message.find("larger than the 1048576 allowed"), std::string::npos)
      << result.errors[0].message;
}

// A NUL cuts a path short where it reaches the C library: refused as a raw byte (with its line
// and column) and as TOML's escape \u0000 inside a string (naming the key and the rule).
TEST(ConfigLoaderTest, ANulByteOrAControlCharacterInAStringIsAnError) {
  const std::string raw = std::string("[can]\ninterface = \"vc") + '\0' + "an0\"\n";
  const auto from_raw = loadString(raw, "nul.toml");
  ASSERT_EQ(from_raw.errors.size(), 1U);
  EXPECT_EQ(from_raw.errors[0].toString(),
            "nul.toml:2:16: a NUL byte: not allowed anywhere in a TOML file");

  const auto escaped = loadString("[can]\ninterface = \"vc\\u0000an0\"\n", "escaped.toml");
  ASSERT_EQ(escaped.errors.size(), 1U);
  EXPECT_EQ(escaped.errors[0].line, 2);
  EXPECT_EQ(escaped.errors[0].key, "can.interface");
  EXPECT_NE(escaped.errors[0].message.find("contains a control character: allowed 1..15 "
                                           "printable characters"),
            std::string::npos)
      << escaped.errors[0].message;

  const auto newline = loadString("[command]\ngroup = \"qre\\ncover\"\n", "newline.toml");
  ASSERT_EQ(newline.errors.size(), 1U);
  EXPECT_EQ(newline.errors[0].key, "command.group");
}

TEST(ConfigLoaderTest, ReportsEveryErrorOfAFileInFileOrder) {
  const auto result = loadFile(kData / "many_errors.toml");
  ASSERT_FALSE(result.ok());
  const std::vector<std::pair<int, std::string>> expected = {
      {3, "airframe.mass_kg"}, {4, "airframe.arm_length_m"}, {7, "loop.priority"}, {8, "loop.prio"},
      {11, "esc.node_ids"},    {12, "esc.esc_index[2]"},     {14, "motors"},
  };
  EXPECT_EQ(linesAndKeys(result), expected);
  for (const auto& error : result.errors) {
    EXPECT_EQ(error.file, (kData / "many_errors.toml").string());
    EXPECT_NE(error.message.find(error.key), std::string::npos) << error.message;
  }
}

TEST(ConfigLoaderTest, LoadingHasNoStateBetweenCalls) {
  const Config before = defaults();
  ASSERT_FALSE(loadString("[loop]\npriority = 5\nrate_hz = 1\n", "bad.toml").ok());
  const auto good = loadString("[loop]\nrate_hz = 500\n", "good.toml");
  ASSERT_TRUE(good.ok());
  Config expected = before;
  expected.loop.rate_hz = 500;
  EXPECT_EQ(*good.config, expected) << "the valid priority of the rejected file leaked";
  EXPECT_EQ(defaults(), before);
}

TEST(ConfigLoaderTest, AnInvalidFileGivesNoConfigAtAll) {
  // One bad key among good ones: the good ones are not handed out either.
  const auto result = loadString("[loop]\npriority = 90\nrate_hz = 50\n", "t.toml");
  EXPECT_FALSE(result.config.has_value());
  EXPECT_FALSE(result.ok());
  EXPECT_EQ(result.errors.size(), 1U);
}

}  // namespace
}  // namespace qrecover::config
