#include "daemon/core/ImuSampleStage.hpp"

#include <algorithm>
#include <limits>

namespace qrecover::daemon {
namespace {

Eigen::Vector3d vectorOf(const std::array<float, 3>& values) noexcept {
  return {static_cast<double>(values[0]), static_cast<double>(values[1]),
          static_cast<double>(values[2])};
}

std::int32_t offsetOf(std::int64_t time_ns, std::int64_t now_ns) noexcept {
  return static_cast<std::int32_t>(
      std::clamp<std::int64_t>(time_ns - now_ns, std::numeric_limits<std::int32_t>::min(), 0));
}

}  // namespace

bool countsAsImuError(Reason reason) noexcept {
  return reason != Reason::kImuFifoOverflow && reason != Reason::kImuClipping &&
         reason != Reason::kImuReset;
}

ImuDriverReport reportOf(const spi::Icm42688Driver& driver) noexcept {
  const spi::Icm42688Counters& c = driver.counters();
  // The first soft reset is the bring-up, not a fault.
  const std::uint64_t fault_resets = c.resets > 0 ? c.resets - 1 : 0;
  return {
      .running = driver.running(),
      .fault_counts = {c.transfer_errors, c.wrong_who_am_i, c.config_mismatches + c.reset_timeouts,
                       c.fifo_overflows, c.bad_headers + c.bad_counts + c.invalid_samples, c.frozen,
                       c.accel_clipped_samples + c.gyro_clipped_samples, fault_resets},
      .samples_lost = c.overflow_samples_discarded};
}

ImuSampleStage::ImuSampleStage(const ImuStageConfig& config) noexcept
    : mounting_(config.mounting),
      calibrator_(config.calibration),
      estimator_(config.estimator),
      detector_(config.detector) {}

void ImuSampleStage::process(std::int64_t now_ns, std::span<const spi::Icm42688Sample> samples,
                             const ImuDriverReport& driver, OutputSink& sink) noexcept {
  collision_detected_ = false;
  for (const spi::Icm42688Sample& sample : samples) {
    take(sample);
  }
  ImuStatus status = ImuStatus::kStarting;
  if (!driver.running) {
    const bool was_delivering = view_.status == ImuStatus::kReady ||
                                view_.status == ImuStatus::kCalibrating ||
                                view_.status == ImuStatus::kLost;
    status = was_delivering ? ImuStatus::kLost : ImuStatus::kStarting;
  } else if (calibrated_) {
    status = ImuStatus::kReady;
  } else if (view_.samples_total + samples.size() > 0) {
    status = ImuStatus::kCalibrating;
  }
  setStatus(status, now_ns, sink);
  reportFaults(driver.fault_counts, now_ns, sink);
  refreshView(driver, samples);
  view_.driver_running = driver.running;
  const std::size_t kept = std::min(samples.size(), view_.raw.size());
  for (std::size_t i = 0; i < kept; ++i) {
    view_.raw[i] = RawImuSample{.time_offset_ns = offsetOf(samples[i].time_ns, now_ns),
                                .accel = samples[i].accel_raw,
                                .gyro = samples[i].gyro_raw};
  }
}

void ImuSampleStage::take(const spi::Icm42688Sample& raw) noexcept {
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

void ImuSampleStage::setStatus(ImuStatus status, std::int64_t now_ns, OutputSink& sink) noexcept {
  if (status == view_.status) {
    return;
  }
  view_.status = status;
  sink.publish(Record::of(EventRecord{.time_ns = now_ns,
                                      .kind = EventKind::kImuStatusChanged,
                                      .value = static_cast<std::uint64_t>(status)}));
}

void ImuSampleStage::reportFaults(const ImuFaultCounts& counts, std::int64_t now_ns,
                                  OutputSink& sink) noexcept {
  for (std::size_t kind = 0; kind < kImuFaultKinds; ++kind) {
    const bool due =
        reported_at_ns_[kind] == 0 || now_ns - reported_at_ns_[kind] >= kFaultReportPeriodNs;
    if (counts[kind] > reported_[kind] && due) {
      sink.publish(Record::of(EventRecord{.time_ns = now_ns,
                                          .kind = EventKind::kImuFault,
                                          .reason = kImuFaultReasons[kind],
                                          .value = counts[kind] - reported_[kind]}));
      reported_[kind] = counts[kind];
      reported_at_ns_[kind] = now_ns;
    }
  }
}

void ImuSampleStage::refreshView(const ImuDriverReport& driver,
                                 std::span<const spi::Icm42688Sample> samples) noexcept {
  std::uint64_t errors = 0;
  for (std::size_t kind = 0; kind < kImuFaultKinds; ++kind) {
    if (countsAsImuError(kImuFaultReasons[kind])) {
      errors += driver.fault_counts[kind];
    }
  }
  view_.samples_this_cycle = static_cast<std::uint8_t>(std::min<std::size_t>(samples.size(), 255));
  if (!samples.empty()) {
    view_.sample_time_ns = samples.back().time_ns;
  }
  view_.samples_total += samples.size();
  view_.fifo_overflows = static_cast<std::uint32_t>(driver.fault_counts[3]);
  view_.samples_lost = driver.samples_lost;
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
  view_.residual_xy_m_s2 = collision.residual_world_m_s2.head<2>();
  view_.collision_peak_m_s2 = collision.event.peak_m_s2;
  view_.collision_delta_v_m_s = collision.event.delta_v_m_s;
  view_.collisions = collision.events;
}

}  // namespace qrecover::daemon
