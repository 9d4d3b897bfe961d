// The core's optional stage observer (daemon/core/StageObserver.hpp), the loop benchmark's way to
// time the stages without a clock in the core: every stage of step() is reported once a cycle, in
// the order they run, the IMU's estimator and detector once per sample; with no observer nothing
// is called.
#include <gtest/gtest.h>

#include <vector>

#include "daemon/core/StageObserver.hpp"
#include "tests/core/CollectingSink.hpp"
#include "tests/core/LoopHarness.hpp"
#include "tests/core/ModelImu.hpp"

namespace qrecover::daemon::test {
namespace {

using Harness = LoopHarness<CollectingSink, ModelImu>;

class StageLog final : public StageObserver {
 public:
  void stageEnded(LoopStage stage) noexcept override { stages.push_back(stage); }
  std::vector<LoopStage> stages;
};

config::Config observedConfig() {
  config::Config config = benchConfig();
  config.imu.gyro_calibration_s = 0.1;
  return config;
}

/// Steps until the IMU is ready; false if it never gets there.
bool stepUntilReady(Harness& h) {
  for (int i = 0; i < 2000 && h.core().imu().status != ImuStatus::kReady; ++i) {
    h.step();
  }
  return h.core().imu().status == ImuStatus::kReady;
}

TEST(LoopStageObserver, ReportsEveryStageOnceACycleInOrder) {
  Harness h(observedConfig());
  ASSERT_TRUE(stepUntilReady(h));
  StageLog log;
  h.core().setStageObserver(&log);
  h.imu().pipeline().setStageObserver(&log);
  h.step();

  // The IMU stage: the driver's poll, then estimator and detector per sample, then the driver's
  // status and fault bookkeeping.
  std::size_t samples = h.core().imu().samples_this_cycle;
  ASSERT_GE(samples, 1U);
  std::vector<LoopStage> expected{LoopStage::kShellReport, LoopStage::kImuDriver};
  for (std::size_t i = 0; i < samples; ++i) {
    expected.push_back(LoopStage::kEstimator);
    expected.push_back(LoopStage::kDetector);
  }
  for (LoopStage stage :
       {LoopStage::kImuDriver, LoopStage::kCommands, LoopStage::kEscReceive, LoopStage::kVehicle,
        LoopStage::kModes, LoopStage::kController, LoopStage::kCanSend, LoopStage::kRecord}) {
    expected.push_back(stage);
  }
  EXPECT_EQ(log.stages, expected);

  log.stages.clear();
  h.core().setStageObserver(nullptr);
  h.imu().pipeline().setStageObserver(nullptr);
  h.steps(10);
  EXPECT_TRUE(log.stages.empty());
}

TEST(LoopStageObserver, TheGyroWindowCountsAsTheEstimatorsStage) {
  Harness h(observedConfig());
  StageLog log;
  h.imu().pipeline().setStageObserver(&log);
  // While calibrating the samples go to the bias window: each still ends as an estimator stage.
  for (int i = 0; i < 2000 && h.core().imu().status != ImuStatus::kCalibrating; ++i) {
    log.stages.clear();
    h.step();
  }
  ASSERT_EQ(h.core().imu().status, ImuStatus::kCalibrating);
  log.stages.clear();
  h.step();
  ASSERT_GE(h.core().imu().samples_this_cycle, 1U);
  std::size_t estimator = 0;
  for (LoopStage stage : log.stages) {
    estimator += stage == LoopStage::kEstimator ? 1U : 0U;
    EXPECT_NE(stage, LoopStage::kDetector);  // no detector before the estimator runs
  }
  EXPECT_EQ(estimator, h.core().imu().samples_this_cycle);
  EXPECT_EQ(log.stages.front(), LoopStage::kImuDriver);
  EXPECT_EQ(log.stages.back(), LoopStage::kImuDriver);
}

}  // namespace
}  // namespace qrecover::daemon::test
