// The state file a daemon leaves for the one systemd restarts (daemon/shell/FlightStateFile.hpp)
// and the service thread's pure parts (daemon/shell/ServiceSupervisor.hpp): when the loop counts
// as healthy for the watchdog, when the daemon is ready, what STATUS= says.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "daemon/shell/FlightStateFile.hpp"
#include "daemon/shell/ServiceSupervisor.hpp"

namespace qrecover::daemon {
namespace {

CycleRecord flyingCycle() {
  CycleRecord cycle;
  cycle.state = VehicleState::kArmed;
  cycle.setpoint_from_stream = true;
  cycle.mode = control::FlightMode::kRecovery;
  cycle.imu_status = ImuStatus::kReady;
  cycle.attitude_wxyz = {0.9F, 0.1F, -0.2F, 0.3F};
  cycle.gyro_bias_rad_s = {0.01F, -0.02F, 0.003F};
  return cycle;
}

TEST(FlightState, ArmedInFlightOnlyWhenArmedAndFlying) {
  CycleRecord cycle;
  cycle.state = VehicleState::kArmed;
  EXPECT_FALSE(armedInFlight(cycle)) << "armed on the ground at idle";
  cycle.setpoint_from_stream = true;
  EXPECT_TRUE(armedInFlight(cycle));
  cycle.setpoint_from_stream = false;
  cycle.mode = control::FlightMode::kIdling;
  EXPECT_TRUE(armedInFlight(cycle));
  cycle.mode = control::FlightMode::kNormal;
  cycle.state = VehicleState::kFailsafe;
  cycle.collective_setpoint_n = 4.0F;  // FAILSAFE's descent
  EXPECT_TRUE(armedInFlight(cycle));
  cycle.state = VehicleState::kDisarmed;
  EXPECT_FALSE(armedInFlight(cycle));
  cycle.state = VehicleState::kKilled;
  cycle.setpoint_from_stream = true;
  EXPECT_FALSE(armedInFlight(cycle));
}

TEST(FlightState, RoundTripsThroughTheFile) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("qrecover-flight-state-" + std::to_string(getpid()));
  const FlightState written = flightStateOf(flyingCycle(), 123'456'789'000);
  std::string error;
  ASSERT_TRUE(writeFlightState(path.string(), written, error)) << error;
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".new"));
  const auto read = readFlightState(path.string());
  std::filesystem::remove(path);
  ASSERT_TRUE(read);
  EXPECT_EQ(read->written_ns, 123'456'789'000);
  EXPECT_EQ(read->state, VehicleState::kArmed);
  EXPECT_EQ(read->mode, control::FlightMode::kRecovery);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(read->attitude_wxyz[i], written.attitude_wxyz[i], 1e-7) << i;
  }
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(read->gyro_bias_rad_s[i], written.gyro_bias_rad_s[i], 1e-9) << i;
  }
  EXPECT_FALSE(readFlightState(path.string())) << "no file, no state";
}

TEST(FlightState, ATornOrForeignFileDoesNotParse) {
  const std::string text = formatFlightState(flightStateOf(flyingCycle(), 1));
  ASSERT_TRUE(parseFlightState(text));
  for (std::size_t cut = 0; cut + 2 < text.size(); cut += 7) {
    EXPECT_FALSE(parseFlightState(text.substr(0, cut))) << cut;
  }
  std::string other = text;
  other.replace(other.find("ARMED"), 5, "FLYING");
  EXPECT_FALSE(parseFlightState(other));
  EXPECT_FALSE(parseFlightState("qrecover-flight-state 2\n" + text.substr(text.find('\n') + 1)));
}

TEST(FlightState, ResumesOnlyWithinOneSecondAndArmed) {
  constexpr std::int64_t kWritten = 50'000'000'000;
  FlightState state = flightStateOf(flyingCycle(), kWritten);
  EXPECT_TRUE(resumesInFlight(state, kWritten));
  EXPECT_TRUE(resumesInFlight(state, kWritten + kFlightStateMaxAgeNs));
  EXPECT_FALSE(resumesInFlight(state, kWritten + kFlightStateMaxAgeNs + 1));
  EXPECT_FALSE(resumesInFlight(state, kWritten - 1)) << "from the future: another boot's";
  EXPECT_FALSE(resumesInFlight(std::nullopt, kWritten));
  EXPECT_TRUE(resumesInFlight(state, kWritten + 5'000'000'000, 5'000'000'000)) << "test-only";
  state.state = VehicleState::kFailsafe;
  EXPECT_TRUE(resumesInFlight(state, kWritten + 1));
  state.state = VehicleState::kDisarmed;
  EXPECT_FALSE(resumesInFlight(state, kWritten + 1));
  state.state = VehicleState::kKilled;
  EXPECT_FALSE(resumesInFlight(state, kWritten + 1));
}

TEST(LoopHealth, HealthyOnlyWhileCyclesAdvanceWithBoundedMisses) {
  LoopHealthCheck check;
  EXPECT_FALSE(check.update({.cycles = 0})) << "not started";
  EXPECT_TRUE(check.update({.cycles = 250, .missed_periods = 0}));
  EXPECT_FALSE(check.update({.cycles = 250, .missed_periods = 0})) << "stalled";
  // The test VM: a third of the cycles run, two periods missed per cycle.
  EXPECT_TRUE(check.update({.cycles = 330, .missed_periods = 160}));
  static_assert(LoopHealthCheck::kMaxMissedPerCycle == 99, "at 1 kHz: at least 10 cycles a second");
  const std::uint64_t limit = LoopHealthCheck::kMaxMissedPerCycle;
  EXPECT_TRUE(check.update({.cycles = 331, .missed_periods = 160 + limit}));
  EXPECT_FALSE(check.update({.cycles = 332, .missed_periods = 160 + 2 * limit + 1}));
  EXPECT_TRUE(check.update({.cycles = 600, .missed_periods = 160 + 2 * limit + 1}));
}

TEST(ServiceStatus, ReadyOnlyWithTheImuReadyAndEveryEscReporting) {
  CycleRecord cycle;
  cycle.imu_status = ImuStatus::kCalibrating;
  cycle.esc_stale_mask = 0b1001;
  EXPECT_EQ(waitingFor(cycle), "the IMU (calibrating) and ESC 1,4");
  cycle.imu_status = ImuStatus::kReady;
  EXPECT_EQ(waitingFor(cycle), "ESC 1,4");
  cycle.esc_stale_mask = 0;
  EXPECT_EQ(waitingFor(cycle), "");
}

TEST(ServiceStatus, TheStatusLineSaysStateModeImuEscsAndLoop) {
  CycleRecord cycle = flyingCycle();
  cycle.esc_stale_mask = 0b0010;
  EXPECT_EQ(statusLine(cycle, {.cycles = 12345, .late_wakeups = 3, .missed_periods = 7}, 998.4),
            "ARMED, mode RECOVERY, IMU ready, ESC 2 not reporting; loop 998 Hz, 12345 cycles, "
            "3 late, 7 missed");
}

}  // namespace
}  // namespace qrecover::daemon
