// The loop core flying the plant in process (tools/sim/ClosedLoopSim): the vehicle on the ground
// comes up (IMU bring-up, gyro bias at rest), arms through its command ring, the four emulated
// ESCs spin the plant's motors to idle and report them back, and two runs are bit-identical.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "config/Config.hpp"
#include "tools/sim/ClosedLoopSim.hpp"

namespace qrecover::sim {
namespace {

using daemon::CommandKind;
using daemon::ImuStatus;
using daemon::Record;
using daemon::VehicleState;

plant::Scenario onTheGround() {
  plant::Scenario s;
  s.mode = plant::RunMode::kHover;  // pinned: level and still
  s.position_m = Eigen::Vector3d::Zero();
  s.hover_command = false;
  s.command = 0.0;
  return s;
}

struct Flight {
  std::vector<daemon::CycleRecord> cycles;
  std::vector<daemon::EventRecord> events;
};

Flight armOnTheGround() {
  Flight run;
  const config::Config config = config::defaults();
  ClosedLoopSim sim(config, onTheGround(), [&run](const Record& r) {
    if (r.kind == Record::Kind::kCycle) {
      run.cycles.push_back(r.cycle);
    } else {
      run.events.push_back(r.event);
    }
  });
  EXPECT_TRUE(sim.runUntil([&] { return sim.core().imu().status == ImuStatus::kReady; }, 3.0));
  EXPECT_GT(sim.elapsedS(), config.imu.gyro_calibration_s);
  sim.steps(200);  // the ESCs' first esc.Status
  sim.command({.kind = CommandKind::kArm, .request_id = 1});
  sim.steps(1000);
  EXPECT_EQ(sim.core().state(), VehicleState::kArmed);
  // The idle command (6 % of full scale) spins the plant's motors, and the ESCs report them.
  const std::array<double, 4> rpm = sim.quadrotor().motorSpeedsRpm();
  const double volts = sim.quadrotor().batteryVoltageV();
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(rpm[i], 491.0 / 8191.0 * 30000.0 * volts / 16.0, 20.0) << "motor " << i + 1;
    EXPECT_NEAR(run.cycles.back().esc_rpm[i], rpm[i], 60.0) << "motor " << i + 1;
  }
  EXPECT_NEAR(run.cycles.back().attitude_wxyz[0], 1.0F, 1e-3F);
  return run;
}

TEST(ClosedLoopSim, ArmsOnTheGroundAndSpinsThePlantsMotorsToIdle) {
  const Flight run = armOnTheGround();
  ASSERT_FALSE(run.cycles.empty());
  EXPECT_EQ(run.cycles.back().imu_errors, 0U);
  EXPECT_EQ(run.cycles.back().imu_fifo_overflows, 0U);
  // At 1 kHz the loop reads every sample the sensor takes.
  EXPECT_NEAR(static_cast<double>(run.cycles.back().imu_samples_total),
              static_cast<double>(run.cycles.size()),
              0.06 * static_cast<double>(run.cycles.size()));
}

TEST(ClosedLoopSim, TwoRunsAreBitIdentical) {
  const Flight a = armOnTheGround();
  const Flight b = armOnTheGround();
  ASSERT_EQ(a.cycles.size(), b.cycles.size());
  ASSERT_EQ(a.events.size(), b.events.size());
  EXPECT_EQ(
      std::memcmp(a.cycles.data(), b.cycles.data(), a.cycles.size() * sizeof(daemon::CycleRecord)),
      0);
}

}  // namespace
}  // namespace qrecover::sim
