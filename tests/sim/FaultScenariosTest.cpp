// Every fault script of tools/emulator/scenarios/faults/ flown in process: the loop core hovering
// the plant while the emulated ESCs or IMU misbehave as the scenario says, through the same
// FaultInjector qrecover-emu plays on the bench. Each test asserts the reaction the fault matrix
// (docs/FAULTS.md) promises: the event, its motor or reason, and the vehicle state after.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "config/Config.hpp"
#include "daemon/core/Records.hpp"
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
    if (arm_sent && k % 20 == 0) {
      sim.command(setpoint);
    }
    sim.step();
  }
  flight.final_state = sim.core().state();
  flight.final_altitude_m = -sim.quadrotor().state().position_m.z();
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

}  // namespace
}  // namespace qrecover::sim
