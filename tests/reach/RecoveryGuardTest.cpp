// The loader qrecoverd calls at start (daemon::loadRecoveryGuard): the shipped table loads with
// the shipped config; a corrupted table, or the shipped one under a config with other gains or
// another airframe, is refused with a message naming the file and both values.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "config/ConfigLoader.hpp"
#include "control/from_config/ControllerFromConfig.hpp"
#include "daemon/core/RecoveryGuard.hpp"

namespace qrecover::daemon {
namespace {

config::Config shipped() {
  const config::LoadResult r = config::loadFile(QRECOVER_SHIPPED_CONFIG);
  EXPECT_TRUE(r.ok());
  return *r.config;
}

TEST(RecoveryGuard, TheShippedTableLoadsWithTheShippedConfig) {
  const config::Config config = shipped();
  EXPECT_EQ(config, config::defaults());
  const RecoveryGuardLoad load = loadRecoveryGuard(config, QRECOVER_SHIPPED_CONFIG);
  ASSERT_TRUE(load.table) << load.error;
  // Level and at rest is inside; upside down and turning away at 900 deg/s is not.
  control::GuardState level;
  EXPECT_TRUE(load.table->inside(level));
  control::GuardState away;
  away.tilt_rad = {2.6, 0.0};
  away.rate_rad_s = {15.7, 0.0};
  EXPECT_FALSE(load.table->inside(away));
  // The paper's idling target set (110 +- 20 deg, 180 +- 85 deg/s toward level) lies inside
  // the capture set (paper §2.2).
  const control::IdlingTargetBox box;
  for (double tilt_deg = 90.5; tilt_deg < 130.0; tilt_deg += 2.0) {
    for (double rate_deg_s = -264.5; rate_deg_s < -95.0; rate_deg_s += 5.0) {
      control::GuardState s;
      s.tilt_rad = {tilt_deg * 3.14159265358979323846 / 180.0, 0.0};
      s.rate_rad_s = {rate_deg_s * 3.14159265358979323846 / 180.0, 0.0};
      ASSERT_TRUE(box.inside(s));
      EXPECT_TRUE(load.table->inside(s)) << tilt_deg << " deg, " << rate_deg_s << " deg/s";
    }
  }
}

TEST(RecoveryGuard, RefusesATableForOtherGainsOrAnotherAirframe) {
  config::Config config = shipped();
  config.recovery.attitude_gain = 9.0;
  RecoveryGuardLoad load = loadRecoveryGuard(config, QRECOVER_SHIPPED_CONFIG);
  EXPECT_FALSE(load.table);
  EXPECT_NE(load.error.find("guard_recovery.qrt"), std::string::npos) << load.error;
  EXPECT_NE(load.error.find("recovery.attitude_gain = 16"), std::string::npos) << load.error;
  EXPECT_NE(load.error.find("recovery.attitude_gain = 9"), std::string::npos) << load.error;

  config = shipped();
  config.airframe.inertia_kg_m2[1] = 2.6e-3;
  load = loadRecoveryGuard(config, QRECOVER_SHIPPED_CONFIG);
  EXPECT_FALSE(load.table);
  EXPECT_NE(load.error.find("airframe.inertia_kg_m2[1] = 0.0024"), std::string::npos) << load.error;
  EXPECT_NE(load.error.find("airframe.inertia_kg_m2[1] = 0.0026"), std::string::npos) << load.error;

  // The recovery rate gain enters the set; normal flight's does not.
  config = shipped();
  config.recovery.rate_gain = 30.0;
  load = loadRecoveryGuard(config, QRECOVER_SHIPPED_CONFIG);
  EXPECT_FALSE(load.table);
  EXPECT_NE(load.error.find("recovery.rate_gain = 40"), std::string::npos) << load.error;
  config = shipped();
  config.control.rate_gain[0] = 25.0;
  load = loadRecoveryGuard(config, QRECOVER_SHIPPED_CONFIG);
  EXPECT_TRUE(load.table) << load.error;
}

TEST(RecoveryGuard, RefusesACorruptedOrMissingTable) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("qrecover_guard_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path shipped_table = guardTablePath(shipped(), QRECOVER_SHIPPED_CONFIG);
  std::ifstream in(shipped_table, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 4000U);
  bytes[3000] = static_cast<char>(bytes[3000] ^ 0x20);
  const std::filesystem::path broken = dir / "guard_recovery.qrt";
  std::ofstream(broken, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));

  // Relative path: the table next to the config file, and nowhere else.
  const std::filesystem::path config_file = dir / "qrecoverd.toml";
  EXPECT_EQ(guardTablePath(shipped(), config_file), broken);
  RecoveryGuardLoad load = loadRecoveryGuard(shipped(), config_file);
  EXPECT_FALSE(load.table);
  EXPECT_NE(load.error.find(broken.string()), std::string::npos) << load.error;
  EXPECT_NE(load.error.find("checksum mismatch"), std::string::npos) << load.error;

  config::Config config = shipped();
  config.reachability.guard_table = (dir / "absent.qrt").string();
  load = loadRecoveryGuard(config, config_file);
  EXPECT_FALSE(load.table);
  EXPECT_NE(load.error.find("cannot open"), std::string::npos) << load.error;
  std::filesystem::remove_all(dir);
}

// A relative table never falls back to another folder (the source tree's, as it once did, which
// put a path of the build machine into the flight binary): beside the config or not at all.
TEST(RecoveryGuard, ARelativeTableIsLookedUpBesideTheConfigOnly) {
  const std::filesystem::path elsewhere = std::filesystem::temp_directory_path() / "qrecover-none";
  EXPECT_EQ(guardTablePath(shipped(), elsewhere / "qrecoverd.toml"),
            elsewhere / "guard_recovery.qrt");
  const RecoveryGuardLoad load = loadRecoveryGuard(shipped(), elsewhere / "qrecoverd.toml");
  EXPECT_FALSE(load.table);
  EXPECT_NE(load.error.find("cannot open"), std::string::npos) << load.error;
}

// What the daemon and --check-config load at start: the table with recovery on, none for the
// baseline (whose table may be missing), and an error naming the config file and the key.
TEST(RecoveryGuard, TheStartLoadNamesTheConfigAndTheKeyAndSkipsTheBaseline) {
  const StartGuardLoad loaded = loadStartGuard(shipped(), QRECOVER_SHIPPED_CONFIG);
  EXPECT_TRUE(loaded.table);
  EXPECT_TRUE(loaded.error.empty()) << loaded.error;

  config::Config config = shipped();
  config.reachability.guard_table = "absent.qrt";
  const StartGuardLoad missing = loadStartGuard(config, "/nowhere/qrecoverd.toml");
  EXPECT_FALSE(missing.table);
  EXPECT_EQ(
      missing.error.rfind("/nowhere/qrecoverd.toml: reachability.guard_table = \"absent.qrt\": "
                          "guard table /nowhere/absent.qrt: cannot open",
                          0),
      0U)
      << missing.error;

  config.recovery.enabled = false;
  const StartGuardLoad baseline = loadStartGuard(config, "/nowhere/qrecoverd.toml");
  EXPECT_FALSE(baseline.table);
  EXPECT_TRUE(baseline.error.empty()) << baseline.error;
}

// docs/CONFIG.md names every config key a table records, so that a person knows which edits
// call for a new table.
TEST(RecoveryGuard, TheConfigDocNamesEveryKeyTheTableRecords) {
  std::ifstream in(QRECOVER_CONFIG_DOC);
  std::ostringstream contents;
  contents << in.rdbuf();
  const std::string doc = contents.str();
  const std::size_t section = doc.find("## The guard table and the keys it depends on");
  ASSERT_NE(section, std::string::npos);
  const std::string text = doc.substr(section, doc.find("\n## ", section + 1) - section);
  for (const control::GuardParameter& parameter : control::recoveryGuardParameters(shipped())) {
    EXPECT_NE(text.find("`" + parameter.name + "`"), std::string::npos)
        << parameter.name << " is missing from docs/CONFIG.md's guard table section";
  }
}

}  // namespace
}  // namespace qrecover::daemon
