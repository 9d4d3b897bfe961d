#include "daemon/core/ImuPipeline.hpp"

#include <algorithm>

#include "config/Config.hpp"

namespace qrecover::daemon {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

Eigen::Vector3d vectorOf(const std::array<double, 3>& values) noexcept {
  return {values[0], values[1], values[2]};
}

}  // namespace

ImuPipelineConfig imuPipelineConfigFrom(const config::Config& config) noexcept {
  ImuPipelineConfig pipeline;
  pipeline.driver.odr_hz = config.imu.odr_hz;
  pipeline.driver.poll_period_ns = kNsPerS / std::max(config.loop.rate_hz, 1);
  pipeline.mounting.roll_deg = config.imu.rotation_deg[0];
  pipeline.mounting.pitch_deg = config.imu.rotation_deg[1];
  pipeline.mounting.yaw_deg = config.imu.rotation_deg[2];
  pipeline.mounting.accel_offset_m_s2 = vectorOf(config.imu.accel_offset_m_s2);
  pipeline.mounting.accel_scale = vectorOf(config.imu.accel_scale);
  pipeline.calibration.duration_s = config.imu.gyro_calibration_s;
  pipeline.estimator.kp = config.estimator.kp;
  pipeline.estimator.ki = config.estimator.ki;
  pipeline.estimator.accel_gate_g = config.estimator.accel_gate_g;
  pipeline.estimator.accel_max_rate_rad_s =
      config.estimator.accel_max_rate_deg_s * 3.14159265358979323846 / 180.0;
  pipeline.estimator.boost_kp = config.estimator.boost_kp;
  pipeline.estimator.boost_duration_s = config.estimator.boost_duration_s;
  pipeline.estimator.drag.drag_per_s = config.estimator.drag_linear;
  pipeline.estimator.drag.quadratic_drag_per_m = config.estimator.drag_quadratic;
  pipeline.estimator.drag.bandwidth_rad_s = config.estimator.drag_bandwidth;
  pipeline.estimator.drag_min_thrust_n = 0.5 * config.airframe.mass_kg * estimation::kGravity_m_s2;
  pipeline.detector.threshold_m_s2 =
      config.recovery.collision_threshold_g * estimation::kGravity_m_s2;
  pipeline.detector.hold_s = config.recovery.detector_hold_s;
  pipeline.detector.strong_delta_v_m_s = config.recovery.strong_delta_v_m_s;
  pipeline.detector.mass_kg = config.airframe.mass_kg;
  pipeline.detector.imu_position_m = vectorOf(config.imu.lever_arm_m);
  return pipeline;
}

ImuPipeline::ImuPipeline(spi::SpiBus& bus, const ImuPipelineConfig& config) noexcept
    : driver_(bus, config.driver), stage_(config) {}

void ImuPipeline::update(std::int64_t now_ns, OutputSink& sink) noexcept {
  const std::size_t count = driver_.poll(now_ns, samples_);
  markStage(observer_, LoopStage::kImuDriver);
  stage_.process(now_ns, std::span<const spi::Icm42688Sample>(samples_.data(), count),
                 reportOf(driver_), sink);
  markStage(observer_, LoopStage::kImuDriver);  // status, fault events and the view
}

}  // namespace qrecover::daemon
