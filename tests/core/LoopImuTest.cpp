// The loop core with its real IMU stage (ImuPipeline over the ICM-42688-P register model): arming
// waits for the IMU, an IMU lost while armed is a FAILSAFE, faults are events at a bounded rate,
// and every CycleRecord carries the IMU's counts and the attitude.
#include <gtest/gtest.h>

#include <cstdint>

#include "tests/core/CollectingSink.hpp"
#include "tests/core/LoopHarness.hpp"
#include "tests/core/ModelImu.hpp"

namespace qrecover::daemon::test {
namespace {

using Harness = LoopHarness<CollectingSink, ModelImu>;

config::Config imuBenchConfig() {
  config::Config config = benchConfig();
  config.imu.gyro_calibration_s = 0.5;
  return config;
}

/// Steps until the IMU stage reports kReady; the cycles it took.
int stepUntilImuReady(Harness& h, int limit = 3000) {
  for (int i = 0; i < limit; ++i) {
    if (h.core().imu().status == ImuStatus::kReady) {
      return i;
    }
    h.step();
  }
  return -1;
}

TEST(LoopImu, ArmingIsRefusedUntilTheImuIsReady) {
  Harness h(imuBenchConfig());
  h.steps(50);  // ESCs fresh; the driver still bringing the sensor up
  ASSERT_NE(h.core().imu().status, ImuStatus::kReady);
  h.send(CommandKind::kArm, 7);
  h.step();
  auto refused = h.sink().events(EventKind::kCommandRefused);
  ASSERT_EQ(refused.size(), 1U);
  EXPECT_EQ(refused[0].reason, Reason::kImuNotReady);
  EXPECT_EQ(refused[0].request_id, 7U);
  EXPECT_EQ(h.core().state(), VehicleState::kDisarmed);

  // Bring-up (reset, 30 ms power-up, configure) and the 0.5 s gyro window at rest.
  const int cycles = stepUntilImuReady(h);
  ASSERT_GT(cycles, 0);
  EXPECT_GE(h.clock().nowNs() - Harness::kStartNs, 500'000'000);
  EXPECT_LT(h.clock().nowNs() - Harness::kStartNs, 700'000'000);
  const auto status = h.sink().events(EventKind::kImuStatusChanged);
  ASSERT_EQ(status.size(), 2U);
  EXPECT_EQ(static_cast<ImuStatus>(status[0].value), ImuStatus::kCalibrating);
  EXPECT_EQ(static_cast<ImuStatus>(status[1].value), ImuStatus::kReady);

  h.send(CommandKind::kArm, 8);
  h.step();
  EXPECT_EQ(h.core().state(), VehicleState::kArmed);
  // The record carries the IMU: samples at the ODR, the level attitude, no faults.
  const CycleRecord last = h.sink().lastCycle();
  EXPECT_EQ(last.imu_status, ImuStatus::kReady);
  EXPECT_GT(last.imu_samples_total, 500U);
  EXPECT_EQ(last.imu_errors, 0U);
  EXPECT_EQ(last.imu_fifo_overflows, 0U);
  EXPECT_NEAR(last.attitude_wxyz[0], 1.0F, 1e-4F);
  EXPECT_GT(last.imu_sample_time_ns, last.time_ns - 2'000'000);
  EXPECT_LE(last.imu_sample_time_ns, last.time_ns);
}

TEST(LoopImu, AFrozenSensorWhileArmedIsAFailsafe) {
  Harness h(imuBenchConfig());
  ASSERT_GT(stepUntilImuReady(h), 0);
  h.send(CommandKind::kArm, 1);
  h.step();
  ASSERT_EQ(h.core().state(), VehicleState::kArmed);
  h.sink().clear();

  h.imu().model().setFrozen(true);  // the sensor repeats its last sample: stuck
  h.steps(100);
  EXPECT_EQ(h.core().state(), VehicleState::kFailsafe);
  const auto changes = h.sink().events(EventKind::kStateChanged);
  ASSERT_EQ(changes.size(), 1U);
  EXPECT_EQ(changes[0].reason, Reason::kImuLost);
  const auto lost = h.sink().events(EventKind::kImuStatusChanged);
  ASSERT_FALSE(lost.empty());
  EXPECT_EQ(static_cast<ImuStatus>(lost[0].value), ImuStatus::kLost);
  bool frozen_reported = false;
  for (const EventRecord& e : h.sink().events(EventKind::kImuFault)) {
    frozen_reported = frozen_reported || e.reason == Reason::kImuFrozen;
  }
  EXPECT_TRUE(frozen_reported);
  // At idle, not stopped: FAILSAFE keeps the motors armed.
  EXPECT_GT(h.core().lastCommand()[0], 0);

  // The sensor recovers: the driver brings it back, no new calibration, still FAILSAFE (only
  // the operator leaves it).
  h.imu().model().setFrozen(false);
  h.steps(200);
  EXPECT_EQ(h.core().imu().status, ImuStatus::kReady);
  EXPECT_EQ(h.core().state(), VehicleState::kFailsafe);
}

TEST(LoopImu, FaultEventsComeAtMostOncePerSecondAndCarryEveryCount) {
  Harness h(imuBenchConfig());
  ASSERT_GT(stepUntilImuReady(h), 0);
  h.sink().clear();
  // Every other transfer fails for 3 s: never 11 failures in a row, so no reset, but thousands of
  // errors.
  std::uint64_t errors_before = h.imu().pipeline().driver().counters().transfer_errors;
  for (int i = 0; i < 3000; ++i) {
    if (i % 2 == 0) {
      h.imu().model().failNextTransfers(1);
    }
    h.step();
  }
  const std::uint64_t errors =
      h.imu().pipeline().driver().counters().transfer_errors - errors_before;
  EXPECT_GE(errors, 1000U);
  std::uint64_t reported = 0;
  int events = 0;
  for (const EventRecord& e : h.sink().events(EventKind::kImuFault)) {
    if (e.reason == Reason::kImuTransferError) {
      reported += e.value;
      ++events;
    }
  }
  EXPECT_GE(events, 3);
  EXPECT_LE(events, 4);  // one a second over 3 s, the first at once
  EXPECT_LE(reported, errors);
  EXPECT_GE(reported, errors - 1100U);  // all but the last second's are reported
  EXPECT_EQ(h.sink().lastCycle().imu_errors,
            h.imu().pipeline().driver().counters().transfer_errors);
}

}  // namespace
}  // namespace qrecover::daemon::test
