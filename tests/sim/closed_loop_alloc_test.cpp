// The loop core allocates nothing through a whole collision recovery: the 2.0 m/s wall hit flown
// in process (every mode: NORMAL, COLLISION, IDLING, RECOVERY, NORMAL again; the detector, the
// automaton, the controller, the allocation), with the plant, the ESCs and the register model
// around it. A binary of its own: it replaces the global allocation functions.
#include <gtest/gtest.h>

#include "config/Config.hpp"
#include "tests/support/AllocationCounter.hpp"
#include "tools/sim/ClosedLoopSim.hpp"

namespace qrecover::sim {
namespace {

TEST(ClosedLoopAlloc, AWallHitAndItsRecoveryAllocateNothing) {
  const config::Config config = config::defaults();
  const plant::Scenario scenario =
      plant::loadScenario(QRECOVER_SCENARIOS "/wall_2p0.toml");  // loads (allocates) here
  ClosedLoopSim sim(config, scenario, {}, 1.5);
  daemon::Command setpoint{.kind = daemon::CommandKind::kSetpoint};
  const Eigen::Quaterniond level(
      Eigen::AngleAxisd(scenario.attitude_rad.z(), Eigen::Vector3d::UnitZ()));
  setpoint.attitude_wxyz = {static_cast<float>(level.w()), static_cast<float>(level.x()),
                            static_cast<float>(level.y()), static_cast<float>(level.z())};
  setpoint.collective_thrust = 0.0775F;
  // Up to just before the release: the IMU up, armed, the stream running.
  bool armed = false;
  for (int k = 0; k < 1490; ++k) {
    if (!armed && sim.core().imu().status == daemon::ImuStatus::kReady && k > 1200) {
      sim.command({.kind = daemon::CommandKind::kArm});
      armed = true;
    }
    if (armed && k % 20 == 0) {
      sim.command(setpoint);
    }
    sim.step();
  }
  ASSERT_EQ(sim.core().state(), daemon::VehicleState::kArmed);

  const auto before = qrecover::testing::threadAllocationCounts();
  unsigned modes_seen = 0;
  for (int k = 1490; k < 4500; ++k) {
    if (k % 20 == 0) {
      sim.command(setpoint);
    }
    sim.step();
    modes_seen |= 1U << static_cast<unsigned>(sim.core().mode());
  }
  const auto during = qrecover::testing::allocationsSince(before);
  EXPECT_EQ(during.allocations, 0U);
  EXPECT_EQ(during.deallocations, 0U);
  EXPECT_EQ(modes_seen, 0b1111U) << "every mode must have run in the measured window";
}

}  // namespace
}  // namespace qrecover::sim
