// Every fault script of tools/emulator/scenarios/faults/ flown in process: the loop core hovering
// the plant while the emulated ESCs or IMU misbehave as the scenario says, through the same
// FaultInjector qrecover-emu plays on the bench. Each test asserts the reaction the fault matrix
// (docs/FAULTS.md) promises: the event, its motor or reason, and the vehicle state after.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "config/Config.hpp"
#include "records/Records.hpp"
#include "tools/sim/ClosedLoopSim.hpp"
#include "tools/sim/Experiment.hpp"

namespace qrecover::sim {
namespace {

using daemon::EventKind;
using daemon::Reason;
using daemon::VehicleState;

constexpr double kHoldS = 1.5;

struct FaultFlight {
  std::vector<daemon::EventRecord> events;
  std::vector<daemon::CycleRecord> cycles;
  VehicleState final_state = VehicleState::kDisarmed;
  double release_ns = 0.0;
  double final_altitude_m = 0.0;
  double final_tilt_deg = 0.0;       ///< the plant's, at the end
  double final_climb_m_s = 0.0;      ///< the plant's vertical speed at the end, up positive
  std::uint64_t esc_timeouts = 0;    ///< the emulated ESCs' command timeouts, all four
  daemon::PeriodCounters periods{};  ///< the shell's accounting of the loop's periods

  [[nodiscard]] std::vector<daemon::EventRecord> of(EventKind kind) const {
    std::vector<daemon::EventRecord> out;
    std::copy_if(events.begin(), events.end(), std::back_inserter(out),
                 [kind](const daemon::EventRecord& e) { return e.kind == kind; });
    return out;
  }
  [[nodiscard]] bool imuFault(Reason reason) const {
    const auto faults = of(EventKind::kImuFault);
    return std::any_of(faults.begin(), faults.end(),
                       [reason](const daemon::EventRecord& e) { return e.reason == reason; });
  }
  [[nodiscard]] std::uint64_t sumOf(EventKind kind) const {
    std::uint64_t sum = 0;
    for (const daemon::EventRecord& e : of(kind)) {
      sum += e.value;
    }
    return sum;
  }
  [[nodiscard]] bool modeReached(control::FlightMode mode) const {
    const auto changes = of(EventKind::kModeChanged);
    return std::any_of(changes.begin(), changes.end(),
                       [mode](const daemon::EventRecord& e) { return e.mode_to == mode; });
  }
  /// Seconds after the release of the first event of `kind`, or -1.
  [[nodiscard]] double firstS(EventKind kind) const {
    const auto found = of(kind);
    return found.empty() ? -1.0 : (static_cast<double>(found[0].time_ns) - release_ns) * 1e-9;
  }
};

/// Held still 1.5 s while the loop calibrates and arms, then a level hover streamed at 50 Hz for
/// the scenario's run time, with its fault script playing.
FaultFlight fly(const std::string& name) {
  const plant::Scenario scenario =
      plant::loadScenario(std::string(QRECOVER_SCENARIOS) + "/faults/" + name + ".toml");
  const config::Config config = calibratedFor(config::defaults(), scenario);
  FaultFlight flight;
  ClosedLoopSim sim(
      config, scenario,
      [&flight](const daemon::Record& r) {
        if (r.kind == daemon::Record::Kind::kEvent) {
          flight.events.push_back(r.event);
        } else {
          flight.cycles.push_back(r.cycle);
        }
      },
      kHoldS);
  flight.release_ns = static_cast<double>(sim.nowNs()) + kHoldS * 1e9;
  const daemon::Command setpoint = levelHoverSetpoint(config, 0.0);
  bool arm_sent = false;
  const auto steps = static_cast<int>((kHoldS + scenario.duration_s) * 1000.0);
  for (int k = 0; k < steps; ++k) {
    if (!arm_sent && sim.elapsedS() > kHoldS - 0.3) {
      sim.command({.kind = daemon::CommandKind::kArm, .request_id = 1});
      arm_sent = true;
    }
    if (arm_sent && k % 20 == 0 && !sim.setpointsStopped()) {
      sim.command(setpoint);
    }
    sim.step();
  }
  flight.final_state = sim.core().state();
  const plant::RigidBodyState& body = sim.quadrotor().state();
  flight.final_altitude_m = -body.position_m.z();
  flight.final_climb_m_s = -body.velocity_m_s.z();
  const Eigen::Vector3d body_down = body.q_world_from_body * Eigen::Vector3d::UnitZ();
  flight.final_tilt_deg =
      std::acos(std::clamp(body_down.z(), -1.0, 1.0)) * 180.0 / 3.14159265358979;
  for (std::size_t i = 0; i < emu::EscBank::kEscCount; ++i) {
    flight.esc_timeouts += sim.escs().esc(i).counters().timeouts;
  }
  flight.periods = sim.periods();
  return flight;
}

TEST(FaultScenarios, AnEscThatStopsAnsweringIsStaleAndTheVehicleFailsSafe) {
  const FaultFlight f = fly("esc_silent");
  const auto stale = f.of(EventKind::kEscStale);
  ASSERT_EQ(stale.size(), 1U);
  EXPECT_EQ(stale[0].motor, 2U);
  // esc.status_timeout_ms after the fault at 1.0 s (100 ms by default, plus one status period).
  EXPECT_GT(f.firstS(EventKind::kEscStale), 1.0);
  EXPECT_LT(f.firstS(EventKind::kEscStale), 1.2);
  EXPECT_EQ(f.final_state, VehicleState::kFailsafe);
  const auto changes = f.of(EventKind::kStateChanged);
  ASSERT_FALSE(changes.empty());
  EXPECT_EQ(changes.back().to, VehicleState::kFailsafe);
  EXPECT_EQ(changes.back().reason, Reason::kEscStale);
}

TEST(FaultScenarios, EscErrorsAreReportedAndTheVehicleFliesOn) {
  const FaultFlight f = fly("esc_errors");
  const auto errors = f.of(EventKind::kEscErrors);
  ASSERT_EQ(errors.size(), 1U);
  EXPECT_EQ(errors[0].motor, 3U);
  EXPECT_EQ(errors[0].value, 4U);
  EXPECT_EQ(f.final_state, VehicleState::kArmed);
  EXPECT_EQ(f.cycles.back().esc_error_mask, 0) << "a second after the last rise, it clears";
}

TEST(FaultScenarios, ARebootedEscGetsItsZeroCommandBeforeItSpinsAgain) {
  const FaultFlight f = fly("esc_reboot");
  const auto rebooted = f.of(EventKind::kEscRebooted);
  ASSERT_EQ(rebooted.size(), 1U);
  EXPECT_EQ(rebooted[0].motor, 4U);
  EXPECT_EQ(f.final_state, VehicleState::kArmed);
  // The cycles after the reboot's report: motor 4 commanded zero first, then back to flying.
  bool zero_seen = false;
  bool spinning_after_zero = false;
  for (const daemon::CycleRecord& c : f.cycles) {
    if (c.time_ns < rebooted[0].time_ns) {
      continue;
    }
    zero_seen = zero_seen || c.command[3] == 0;
    spinning_after_zero =
        spinning_after_zero || (zero_seen && c.command[3] > 0 && c.esc_rpm[3] > 0);
  }
  EXPECT_TRUE(zero_seen);
  EXPECT_TRUE(spinning_after_zero);
  EXPECT_GT(f.final_altitude_m, 0.5) << "a lost motor for 0.1 s must not bring it down";
}

TEST(FaultScenarios, AFrozenImuIsLostAndTheVehicleFailsSafe) {
  const FaultFlight f = fly("imu_frozen");
  EXPECT_TRUE(f.imuFault(Reason::kImuFrozen));
  EXPECT_EQ(f.final_state, VehicleState::kFailsafe);
  const auto changes = f.of(EventKind::kStateChanged);
  ASSERT_FALSE(changes.empty());
  EXPECT_EQ(changes.back().reason, Reason::kImuLost);
}

TEST(FaultScenarios, AFewFailedTransfersAreCountedAndTheVehicleFliesOn) {
  const FaultFlight f = fly("imu_transfer_errors");
  EXPECT_TRUE(f.imuFault(Reason::kImuTransferError));
  EXPECT_FALSE(f.imuFault(Reason::kImuReset)) << "5 failures are below the reset limit of 10";
  EXPECT_EQ(f.final_state, VehicleState::kArmed);
  EXPECT_GE(f.cycles.back().imu_errors, 5U);
}

TEST(FaultScenarios, CorruptedFifoRecordsAreDroppedAndTheVehicleFliesOn) {
  const FaultFlight f = fly("imu_bad_headers");
  EXPECT_TRUE(f.imuFault(Reason::kImuBadData));
  EXPECT_EQ(f.final_state, VehicleState::kArmed);
}

TEST(FaultScenarios, AFifoOverflowIsFlushedAndCountedAndTheVehicleFliesOn) {
  const FaultFlight f = fly("imu_overflow");
  EXPECT_TRUE(f.imuFault(Reason::kImuFifoOverflow));
  EXPECT_GE(f.cycles.back().imu_fifo_overflows, 1U);
  EXPECT_EQ(f.final_state, VehicleState::kArmed);
}

TEST(FaultScenarios, AWrongWhoAmIIsNeverReadyAndArmingIsRefused) {
  const FaultFlight f = fly("imu_who_am_i");
  EXPECT_TRUE(f.imuFault(Reason::kImuWrongWhoAmI));
  const auto refused = f.of(EventKind::kCommandRefused);
  ASSERT_FALSE(refused.empty());
  EXPECT_EQ(refused[0].reason, Reason::kImuNotReady);
  EXPECT_EQ(f.final_state, VehicleState::kDisarmed);
}

TEST(FaultScenarios, AClippingStormIsReportedRunsTheRecoveryAndTheVehicleFliesOnLevel) {
  const FaultFlight f = fly("imu_clipping");
  EXPECT_TRUE(f.imuFault(Reason::kImuClipping));
  std::uint64_t clipped = 0;
  for (const daemon::EventRecord& e : f.of(EventKind::kImuFault)) {
    clipped += e.reason == Reason::kImuClipping ? e.value : 0U;
  }
  EXPECT_EQ(clipped, 80U) << "40 samples, each with both sensors clipped, all reported";
  // A clipped accelerometer is a collision for the detector: the automaton leaves NORMAL ...
  EXPECT_FALSE(f.of(EventKind::kCollision).empty());
  EXPECT_TRUE(f.modeReached(control::FlightMode::kCollision));
  // ... and comes back to it once the storm is over, with the vehicle level and still up.
  EXPECT_EQ(f.cycles.back().mode, control::FlightMode::kNormal);
  EXPECT_EQ(f.final_state, VehicleState::kArmed);
  EXPECT_LT(f.final_tilt_deg, 5.0);
  // The 45 ms at idle cost vertical speed that the open-loop collective (no altitude sensor)
  // never wins back: about 0.6 m over the 2.5 s that follow.
  EXPECT_GT(f.final_altitude_m, 1.0) << "started 2 m up";
  EXPECT_TRUE(f.of(EventKind::kImuStatusChanged).empty() ||
              f.of(EventKind::kImuStatusChanged).back().value ==
                  static_cast<std::uint64_t>(daemon::ImuStatus::kReady))
      << "the storm must not lose the IMU";
}

TEST(FaultScenarios, InvalidSamplesAreDroppedAndTheVehicleFliesOn) {
  const FaultFlight f = fly("imu_invalid_samples");
  EXPECT_TRUE(f.imuFault(Reason::kImuBadData));
  EXPECT_EQ(f.final_state, VehicleState::kArmed);
  EXPECT_GE(f.cycles.back().imu_errors, 5U);
}

TEST(FaultScenarios, CanErrorFramesAreReportedAndTheVehicleFliesOn) {
  const FaultFlight f = fly("can_error_frames");
  const auto reports = f.of(EventKind::kCanErrorFrames);
  ASSERT_EQ(reports.size(), 1U);
  EXPECT_EQ(reports[0].value, 20U) << "every error frame, in one report";
  EXPECT_EQ(reports[0].reason, Reason::kCanBusErrors);
  EXPECT_GT(f.firstS(EventKind::kCanErrorFrames), 0.49);
  EXPECT_TRUE(f.of(EventKind::kEscStale).empty());
  EXPECT_EQ(f.final_state, VehicleState::kArmed);
}

TEST(FaultScenarios, ALinkDownFailsSafeAndWhenItReturnsEveryEscGetsItsZeroAndFliesTheDescent) {
  const FaultFlight f = fly("can_link_down");
  const auto down = f.of(EventKind::kCanLinkDown);
  const auto up = f.of(EventKind::kCanLinkUp);
  ASSERT_EQ(down.size(), 1U);
  ASSERT_EQ(up.size(), 1U);
  EXPECT_NEAR(f.firstS(EventKind::kCanLinkDown), 0.5, 0.002);
  EXPECT_NEAR(f.firstS(EventKind::kCanLinkUp), 1.1, 0.002);
  EXPECT_EQ(f.of(EventKind::kEscStale).size(), 4U) << "no ESC is heard while the link is down";
  EXPECT_EQ(f.of(EventKind::kEscFresh).size(), 8U) << "four at the start, four after the link";
  const auto changes = f.of(EventKind::kStateChanged);
  ASSERT_FALSE(changes.empty());
  EXPECT_EQ(changes.back().to, VehicleState::kFailsafe);
  EXPECT_EQ(changes.back().reason, Reason::kEscStale);
  EXPECT_EQ(f.final_state, VehicleState::kFailsafe) << "an input that comes back does not re-arm";
  EXPECT_GE(f.esc_timeouts, 4U) << "0.6 s down: every ESC timed out to zero";
  // After the link is back: a zero to every ESC first, then all four spinning the descent.
  std::array<bool, 4> zero_seen{};
  std::array<bool, 4> spinning_after_zero{};
  for (const daemon::CycleRecord& c : f.cycles) {
    if (c.time_ns < up[0].time_ns) {
      continue;
    }
    for (std::size_t m = 0; m < 4; ++m) {
      zero_seen[m] = zero_seen[m] || c.command[m] == 0;
      spinning_after_zero[m] =
          spinning_after_zero[m] || (zero_seen[m] && c.command[m] > 0 && c.esc_rpm[m] > 0);
    }
  }
  for (std::size_t m = 0; m < 4; ++m) {
    EXPECT_TRUE(zero_seen[m]) << "motor " << m + 1;
    EXPECT_TRUE(spinning_after_zero[m]) << "motor " << m + 1;
  }
  EXPECT_LT(f.final_tilt_deg, 10.0) << "the FAILSAFE descent is level";
  EXPECT_GT(f.final_altitude_m, 3.0) << "started 10 m up; 0.45 s without thrust";
}

TEST(FaultScenarios, ASaturatedBusDropsTheLoopsFramesWhichAreCountedAndTheVehicleFliesOn) {
  const FaultFlight f = fly("can_flood");
  const auto dropped = f.of(EventKind::kCanTxDropped);
  ASSERT_FALSE(dropped.empty());
  EXPECT_EQ(dropped[0].reason, Reason::kCanQueueFull);
  EXPECT_GT(f.firstS(EventKind::kCanTxDropped), 0.49);
  // Every frame dropped is reported (the events carry the counts, at most one a second) and is
  // in the records: the 100 RawCommands of the 100 ms, and a broadcast if one fell due.
  EXPECT_EQ(f.sumOf(EventKind::kCanTxDropped), f.cycles.back().can_tx_dropped);
  EXPECT_GE(f.cycles.back().can_tx_dropped, 100U);
  EXPECT_LE(f.cycles.back().can_tx_dropped, 102U);
  EXPECT_EQ(f.esc_timeouts, 0U) << "100 ms without RawCommand is within the ESCs' 250 ms";
  EXPECT_TRUE(f.of(EventKind::kEscStale).empty());
  EXPECT_EQ(f.final_state, VehicleState::kArmed);
  EXPECT_GT(f.final_altitude_m, 1.8);
}

TEST(FaultScenarios, ALoopStallIsOneOverrunWithItsExactMissedPeriodsAndNoEscTimesOut) {
  const FaultFlight f = fly("loop_stall");
  const auto overruns = f.of(EventKind::kOverrun);
  ASSERT_EQ(overruns.size(), 1U);
  EXPECT_EQ(overruns[0].value, 50U) << "a 50 ms stall of a 1 kHz loop covers 50 periods";
  EXPECT_EQ(f.periods.missed_periods, 50U);
  EXPECT_EQ(f.cycles.back().missed_periods, 50U);
  // The cycle after the stall is the first to report it: 51 periods after the stalled one.
  const auto after = std::find_if(f.cycles.begin(), f.cycles.end(),
                                  [](const auto& c) { return c.missed_periods == 50U; });
  ASSERT_NE(after, f.cycles.begin());
  EXPECT_EQ(after->time_ns - std::prev(after)->time_ns, 51 * 1'000'000);
  EXPECT_EQ(f.esc_timeouts, 0U);
  EXPECT_TRUE(f.of(EventKind::kEscStale).empty());
  EXPECT_EQ(f.final_state, VehicleState::kArmed);
  EXPECT_GT(f.final_altitude_m, 1.8);
}

TEST(FaultScenarios, ASetpointStreamThatStopsFailsSafeIntoALevelDescent) {
  const FaultFlight f = fly("setpoint_stop");
  ASSERT_EQ(f.of(EventKind::kSetpointTimeout).size(), 1U);
  // command.setpoint_timeout_ms (200 ms) after the last sample, which came at most 20 ms before.
  EXPECT_GT(f.firstS(EventKind::kSetpointTimeout), 0.675);
  EXPECT_LT(f.firstS(EventKind::kSetpointTimeout), 0.725);
  const auto changes = f.of(EventKind::kStateChanged);
  ASSERT_FALSE(changes.empty());
  EXPECT_EQ(changes.back().to, VehicleState::kFailsafe);
  EXPECT_EQ(changes.back().reason, Reason::kSetpointTimeout);
  EXPECT_EQ(f.final_state, VehicleState::kFailsafe);
  EXPECT_LT(f.final_tilt_deg, 5.0);
  // 0.9 of the hover thrust: about 1 m/s^2 down, 1.3 s after the timeout (no free fall: 13 m/s).
  EXPECT_LT(f.final_climb_m_s, -0.3) << "it descends";
  EXPECT_GT(f.final_climb_m_s, -3.0) << "slowly";
}

}  // namespace
}  // namespace qrecover::sim
