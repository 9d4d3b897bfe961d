#include "daemon/core/ImuPipeline.hpp"

#include <algorithm>

#include "config/Config.hpp"

namespace qrecover::daemon {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

// The Reason of each slot of FaultCounts, in order.
constexpr std::array<Reason, 8> kFaultReasons{
    Reason::kImuTransferError, Reason::kImuWrongWhoAmI, Reason::kImuConfigMismatch,
    Reason::kImuFifoOverflow,  Reason::kImuBadData,     Reason::kImuFrozen,
    Reason::kImuClipping,      Reason::kImuReset,
};

Eigen::Vector3d vectorOf(const std::array<double, 3>& values) noexcept {
  return {values[0], values[1], values[2]};
}
Eigen::Vector3d vectorOf(const std::array<float, 3>& values) noexcept {
  return {static_cast<double>(values[0]), static_cast<double>(values[1]),
          static_cast<double>(values[2])};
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
  pipeline.detector.threshold_m_s2 =
      config.recovery.collision_threshold_g * estimation::kGravity_m_s2;
  pipeline.detector.hold_s = config.recovery.detector_hold_s;
  pipeline.detector.strong_delta_v_m_s = config.recovery.strong_delta_v_m_s;
  pipeline.detector.mass_kg = config.airframe.mass_kg;
  pipeline.detector.imu_position_m = vectorOf(config.imu.lever_arm_m);
  return pipeline;
}

ImuPipeline::ImuPipeline(spi::SpiBus& bus, const ImuPipelineConfig& config) noexcept
    : driver_(bus, config.driver),
      mounting_(config.mounting),
      calibrator_(config.calibration),
      estimator_(config.estimator),
      detector_(config.detector) {}

void ImuPipeline::update(std::int64_t now_ns, OutputSink& sink) noexcept {
  collision_detected_ = false;
  const std::size_t count = driver_.poll(now_ns, samples_);
  markStage(observer_, LoopStage::kImuDriver);
  for (std::size_t i = 0; i < count; ++i) {
    take(samples_[i]);
  }
  ImuStatus status = ImuStatus::kStarting;
  if (!driver_.running()) {
    const bool was_delivering = view_.status == ImuStatus::kReady ||
                                view_.status == ImuStatus::kCalibrating ||
                                view_.status == ImuStatus::kLost;
    status = was_delivering ? ImuStatus::kLost : ImuStatus::kStarting;
  } else if (calibrated_) {
    status = ImuStatus::kReady;
  } else if (view_.samples_total + count > 0) {
    status = ImuStatus::kCalibrating;
  }
  setStatus(status, now_ns, sink);
  const FaultCounts counts = faultCounts();
  reportFaults(counts, now_ns, sink);
  refreshView(counts, count);
  markStage(observer_, LoopStage::kImuDriver);
}

void ImuPipeline::take(const spi::Icm42688Sample& raw) noexcept {
  const estimation::ImuSample sample =
      mounting_.toBodySample(raw.time_ns, vectorOf(raw.accel_m_s2), vectorOf(raw.gyro_rad_s),
                             raw.accel_clipped, raw.gyro_clipped);
  if (calibrated_) {
    const estimation::AttitudeEstimate& estimate =
        estimator_.update(sample, accelerometer_untrusted_ || detector_.active());
    markStage(observer_, LoopStage::kEstimator);
    collision_detected_ =
        detector_.update(sample, estimate, expected_thrust_n_).detected || collision_detected_;
    markStage(observer_, LoopStage::kDetector);
    return;
  }
  if (seeded_) {
    estimator_.reset(seed_attitude_, seed_bias_rad_s_);
    estimator_.update(sample, true);  // in flight: the accelerometer reads more than gravity
    calibrated_ = true;
    markStage(observer_, LoopStage::kEstimator);
    return;
  }
  calibrator_.addSample(sample);
  if (calibrator_.done()) {
    estimator_.reset(calibrator_.levelAttitude(), calibrator_.bias());
    estimator_.update(sample, false);  // sets the estimator's time reference
    calibrated_ = true;
  }
  markStage(observer_, LoopStage::kEstimator);  // the bias window counts as the estimator's
}

void ImuPipeline::setStatus(ImuStatus status, std::int64_t now_ns, OutputSink& sink) noexcept {
  if (status == view_.status) {
    return;
  }
  view_.status = status;
  sink.publish(Record::of(EventRecord{.time_ns = now_ns,
                                      .kind = EventKind::kImuStatusChanged,
                                      .value = static_cast<std::uint64_t>(status)}));
}

ImuPipeline::FaultCounts ImuPipeline::faultCounts() const noexcept {
  const spi::Icm42688Counters& c = driver_.counters();
  // The first soft reset is the bring-up, not a fault.
  const std::uint64_t fault_resets = c.resets > 0 ? c.resets - 1 : 0;
  return {c.transfer_errors,
          c.wrong_who_am_i,
          c.config_mismatches + c.reset_timeouts,
          c.fifo_overflows,
          c.bad_headers + c.bad_counts + c.invalid_samples,
          c.frozen,
          c.accel_clipped_samples + c.gyro_clipped_samples,
          fault_resets};
}

void ImuPipeline::reportFaults(const FaultCounts& counts, std::int64_t now_ns,
                               OutputSink& sink) noexcept {
  for (std::size_t kind = 0; kind < kFaultKinds; ++kind) {
    const bool due =
        reported_at_ns_[kind] == 0 || now_ns - reported_at_ns_[kind] >= kFaultReportPeriodNs;
    if (counts[kind] > reported_[kind] && due) {
      sink.publish(Record::of(EventRecord{.time_ns = now_ns,
                                          .kind = EventKind::kImuFault,
                                          .reason = kFaultReasons[kind],
                                          .value = counts[kind] - reported_[kind]}));
      reported_[kind] = counts[kind];
      reported_at_ns_[kind] = now_ns;
    }
  }
}

void ImuPipeline::refreshView(const FaultCounts& counts, std::size_t samples) noexcept {
  std::uint64_t errors = 0;
  for (std::size_t kind = 0; kind < kFaultKinds; ++kind) {
    const Reason reason = kFaultReasons[kind];
    if (reason != Reason::kImuFifoOverflow && reason != Reason::kImuClipping &&
        reason != Reason::kImuReset) {
      errors += counts[kind];
    }
  }
  view_.samples_this_cycle = static_cast<std::uint8_t>(std::min<std::size_t>(samples, 255));
  if (samples > 0) {
    view_.sample_time_ns = samples_[samples - 1].time_ns;
  }
  view_.samples_total += samples;
  view_.fifo_overflows = static_cast<std::uint32_t>(counts[3]);
  view_.samples_lost = driver_.counters().overflow_samples_discarded;
  view_.errors = static_cast<std::uint32_t>(std::min<std::uint64_t>(errors, UINT32_MAX));
  const estimation::AttitudeEstimate& estimate = estimator_.estimate();
  view_.attitude = estimate.q_world_from_body;
  view_.rate_rad_s = estimate.rate_rad_s;
  view_.accel_world_m_s2 = estimate.accel_world_m_s2;
  view_.gyro_bias_rad_s = estimate.gyro_bias_rad_s;
  const estimation::CollisionState& collision = detector_.state();
  view_.collision_detected = collision_detected_;
  view_.collision_active = collision.active;
  view_.collision_in_contact = collision.in_contact;
  view_.collision_strong = collision.event.strong;
  view_.horizontal_residual_m_s2 = collision.horizontal_residual_m_s2;
  view_.collision_peak_m_s2 = collision.event.peak_m_s2;
  view_.collision_delta_v_m_s = collision.event.delta_v_m_s;
  view_.collisions = collision.events;
}

}  // namespace qrecover::daemon
