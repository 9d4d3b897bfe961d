// qrecover-replay on a collision run: the paper's 2.0 m/s wall hit flown in process on the loop
// core (ClosedLoopSim), recorded as qrecoverd records it, then replayed through a fresh loop core
// over the replay ports. The replay must reproduce every cycle (from memory and through the CSV),
// and must report a difference, at the right cycle, when one raw sample or a threshold changes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "config/ShippedConfigFile.hpp"
#include "daemon/core/RecoveryGuard.hpp"
#include "records/CycleCsvRecorder.hpp"
#include "tests/support/Subprocess.hpp"
#include "tools/plant/Scenario.hpp"
#include "tools/replay/Recording.hpp"
#include "tools/replay/Replay.hpp"
#include "tools/sim/ClosedLoopSim.hpp"
#include "tools/sim/Experiment.hpp"

namespace qrecover::replay {
namespace {

using daemon::CycleRecord;
using namespace std::chrono_literals;

struct Flight {
  config::Config config;
  std::vector<CycleRecord> cycles;
};

// A scenario as tools/sim/Experiment flies it: held still for the gyro bias, armed, a level
// hover setpoint streamed at 50 Hz, released, `steps` cycles in all.
Flight fly(const std::string& scenario_file, int steps) {
  Flight f;
  const plant::Scenario scenario =
      plant::loadScenario(std::string(QRECOVER_SCENARIOS) + "/" + scenario_file);
  f.config = sim::calibratedFor(config::defaults(), scenario);
  const double hold_s = 1.5;
  sim::ClosedLoopSim sim(
      f.config, scenario,
      [&f](const daemon::Record& r) {
        if (r.kind == daemon::Record::Kind::kCycle) {
          f.cycles.push_back(r.cycle);
        }
      },
      hold_s);
  const daemon::Command setpoint = sim::levelHoverSetpoint(f.config, scenario.attitude_rad.z());
  bool armed = false;
  for (int k = 0; k < steps; ++k) {
    if (!armed && sim.core().imu().status == daemon::ImuStatus::kReady &&
        sim.elapsedS() > hold_s - 0.3) {
      sim.command({.kind = daemon::CommandKind::kArm, .request_id = 1});
      armed = true;
    }
    if (armed && k % 20 == 0) {
      sim.command(setpoint);
    }
    sim.step();
  }
  return f;
}

// The 2.0 m/s wall hit, 1 s after the release.
const Flight& wallHit() {
  static const Flight flight = fly("wall_2p0.toml", 2500);
  return flight;
}

std::unique_ptr<control::GuardTable> guardOf(const config::Config& config) {
  daemon::RecoveryGuardLoad load =
      daemon::loadRecoveryGuard(config, qrecover::config::shippedConfigFile());
  EXPECT_TRUE(load.table) << load.error;
  return std::move(load.table);
}

std::size_t firstCycleWhere(const std::vector<CycleRecord>& cycles,
                            bool (*predicate)(const CycleRecord&)) {
  const auto it = std::find_if(cycles.begin(), cycles.end(), predicate);
  return static_cast<std::size_t>(it - cycles.begin());
}

TEST(Replay, TheFlightIsACollisionRunThroughEveryRecoveryMode) {
  const Flight& f = wallHit();
  ASSERT_EQ(f.cycles.size(), 2500U);
  for (const control::FlightMode mode :
       {control::FlightMode::kCollision, control::FlightMode::kIdling,
        control::FlightMode::kRecovery}) {
    EXPECT_TRUE(std::any_of(f.cycles.begin(), f.cycles.end(), [mode](const CycleRecord& r) {
      return r.mode == mode;
    })) << control::toString(mode);
  }
  // The record carries the inputs: samples every cycle once the IMU runs, the arm command.
  EXPECT_TRUE(std::any_of(f.cycles.begin(), f.cycles.end(), [](const CycleRecord& r) {
    return r.commands_taken > 0 && r.commands[0].kind == daemon::CommandKind::kArm;
  }));
  EXPECT_TRUE(std::all_of(f.cycles.begin() + 100, f.cycles.end(), [](const CycleRecord& r) {
    return r.imu_samples <= daemon::kRecordedImuSamples;
  }));
}

TEST(Replay, ACollisionRunReplaysWithNoDifference) {
  const Flight& f = wallHit();
  const auto guard = guardOf(f.config);
  const ReplayResult result = replay(f.config, guard.get(), f.cycles);
  EXPECT_TRUE(result.identical()) << describe(result);
  EXPECT_EQ(result.cycles_replayed, f.cycles.size());
  EXPECT_TRUE(result.started_at_daemon_start);
}

TEST(Replay, AnEscRebootReplaysWithNoDifference) {
  // Motor 4's emulated ESC reboots 1.5 s into the hover: the link saw its esc.Status restart and
  // its uptime fall; the replay must show the link the same.
  const Flight f = fly("faults/esc_reboot.toml", 4'500);
  ASSERT_EQ(f.cycles.back().esc[3].reboots, 1U);
  const auto guard = guardOf(f.config);
  const ReplayResult result = replay(f.config, guard.get(), f.cycles);
  EXPECT_TRUE(result.identical()) << describe(result);
  EXPECT_EQ(result.cycles_replayed, f.cycles.size());
}

TEST(Replay, ThroughTheCsvFileToo) {
  const Flight& f = wallHit();
  const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                     ("replay_test_" + std::to_string(::getpid()) + ".csv");
  {
    std::ofstream out(file);
    out << "# qrecover recording\n" << daemon::kCycleCsvHeader << "\n";
    for (const CycleRecord& r : f.cycles) {
      out << daemon::cycleCsvLine(r) << "\n";
    }
  }
  std::printf("recording: %zu cycles, %ju bytes (%ju per cycle line)\n", f.cycles.size(),
              static_cast<std::uintmax_t>(std::filesystem::file_size(file)),
              static_cast<std::uintmax_t>(std::filesystem::file_size(file) / f.cycles.size()));
  Recording recording;
  std::string error;
  ASSERT_TRUE(readRecordingFile(file, recording, error)) << error;
  std::filesystem::remove(file);
  ASSERT_EQ(recording.cycles.size(), f.cycles.size());
  ASSERT_EQ(recording.header.size(), 1U);
  const auto guard = guardOf(f.config);
  const ReplayResult result = replay(f.config, guard.get(), recording.cycles);
  EXPECT_TRUE(result.identical()) << describe(result);
}

TEST(Replay, OneAlteredRawSampleIsReportedAtItsCycle) {
  const Flight& f = wallHit();
  std::vector<CycleRecord> cycles = f.cycles;
  // Mid-flight, after the arming: one gyro sample 300 LSB (18 deg/s) off on every axis.
  std::size_t k = 1800;
  while (cycles[k].imu_samples == 0) {
    ++k;
  }
  for (std::int16_t& g : cycles[k].imu_raw[cycles[k].imu_samples - 1U].gyro) {
    g = static_cast<std::int16_t>(g + 300);
  }
  const auto guard = guardOf(f.config);
  const ReplayResult result = replay(f.config, guard.get(), cycles);
  ASSERT_FALSE(result.identical());
  ASSERT_FALSE(result.differences.empty());
  EXPECT_EQ(result.differences.front().first_cycle, cycles[k].cycle) << describe(result);
  EXPECT_TRUE(result.stopped.empty());
}

TEST(Replay, AChangedCollisionThresholdIsReportedAtTheImpact) {
  const Flight& f = wallHit();
  config::Config changed = f.config;
  changed.recovery.collision_threshold_g = 20.0;  // the hit stays below it: no collision
  const auto guard = guardOf(f.config);
  const ReplayResult result = replay(changed, guard.get(), f.cycles);
  ASSERT_FALSE(result.differences.empty());
  const std::size_t impact =
      firstCycleWhere(f.cycles, [](const CycleRecord& r) { return r.collision_active; });
  ASSERT_LT(impact, f.cycles.size());
  // Within the impact's collision event: its first samples clip the accelerometer, which is a
  // collision at any threshold, so the threshold shows once the detector would have let go.
  std::size_t event_end = impact;
  while (event_end + 1 < f.cycles.size() && f.cycles[event_end + 1].collision_active) {
    ++event_end;
  }
  const std::uint64_t first = result.differences.front().first_cycle;
  EXPECT_GE(first, f.cycles[impact].cycle) << describe(result);
  EXPECT_LE(first, f.cycles[event_end].cycle) << describe(result);
}

TEST(Replay, AGapStopsTheReplayAndSaysWhere) {
  const Flight& f = wallHit();
  std::vector<CycleRecord> cycles(f.cycles.begin(), f.cycles.begin() + 300);
  cycles.erase(cycles.begin() + 200);
  const auto guard = guardOf(f.config);
  const ReplayResult result = replay(f.config, guard.get(), cycles);
  EXPECT_FALSE(result.identical());
  EXPECT_NE(result.stopped.find("gap after cycle 199"), std::string::npos) << result.stopped;
  EXPECT_EQ(result.cycles_replayed, 200U);
}

// The program as a user runs it, on the recording file and the config the flight ran with.
TEST(Replay, TheProgramExitsZeroOnTheRecordingAndOneOnAnAlteredOne) {
  const Flight& f = wallHit();
  const auto dir =
      std::filesystem::temp_directory_path() / ("replay_cli_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto config = dir / "qrecoverd.toml";
  // As on the vehicle: the guard table beside the config.
  std::filesystem::copy_file(config::shippedConfigFile().parent_path() / "guard_recovery.qrt",
                             dir / "guard_recovery.qrt",
                             std::filesystem::copy_options::overwrite_existing);
  {
    std::ofstream out(config);
    char line[256];
    const auto& o = f.config.imu.accel_offset_m_s2;
    const auto& k = f.config.imu.accel_scale;
    std::snprintf(line, sizeof line,
                  "[imu]\naccel_offset_m_s2 = [%.17g, %.17g, %.17g]\n"
                  "accel_scale = [%.17g, %.17g, %.17g]\n",
                  o[0], o[1], o[2], k[0], k[1], k[2]);
    out << line;
  }
  const auto write = [&](const std::filesystem::path& file,
                         const std::vector<CycleRecord>& cycles) {
    std::ofstream out(file);
    out << daemon::kCycleCsvHeader << "\n";
    for (const CycleRecord& r : cycles) {
      out << daemon::cycleCsvLine(r) << "\n";
    }
  };
  write(dir / "flown.csv", f.cycles);
  std::vector<CycleRecord> altered = f.cycles;
  std::size_t k = 2000;
  while (altered[k].imu_samples == 0) {
    ++k;
  }
  altered[k].imu_raw[0].accel[0] = static_cast<std::int16_t>(altered[k].imu_raw[0].accel[0] + 900);
  write(dir / "altered.csv", altered);

  const auto same = qrecover::testing::runProgram(
      {QRECOVER_REPLAY_PATH, "--config", config.string(), (dir / "flown.csv").string()}, 60'000ms);
  EXPECT_EQ(same.status, 0) << same.output;
  EXPECT_NE(same.output.find("replayed 2500 cycles: 0 differ"), std::string::npos) << same.output;
  EXPECT_NE(same.output.find("no difference"), std::string::npos) << same.output;

  const auto differs = qrecover::testing::runProgram(
      {QRECOVER_REPLAY_PATH, "--config", config.string(), (dir / "altered.csv").string()},
      60'000ms);
  EXPECT_EQ(differs.status, 1) << differs.output;
  EXPECT_NE(differs.output.find("first difference: cycle " + std::to_string(altered[k].cycle)),
            std::string::npos)
      << differs.output;

  const auto missing =
      qrecover::testing::runProgram({QRECOVER_REPLAY_PATH, (dir / "none.csv").string()}, 60'000ms);
  EXPECT_EQ(missing.status, 2) << missing.output;
  EXPECT_NE(missing.output.find("none.csv: cannot open"), std::string::npos) << missing.output;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace qrecover::replay
