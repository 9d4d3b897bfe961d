#pragma once
// The daemon's IMU stage (an ImuSource): the ICM-42688-P driver over an SpiBus, the mounting
// calibration, the gyro bias measured at rest before the first arming, and the attitude
// estimator, in that order, for every sample the FIFO delivered since the last cycle.
//
// Every sample is used, each with its own time: the loop and the sensor run on different clocks,
// so some cycles read 0 samples and some 2 (at 1 kHz each); the estimator integrates each sample
// over its own dt, so the beat costs nothing but a cycle of latency now and then. (The other way,
// pacing the loop from data-ready, would tie the CAN schedule to the IMU's clock error.)
//
// Once calibrated, each sample goes first to the estimator (its accelerometer ignored while the
// detector's event is open or the caller says the vehicle is not in steady flight), then to the
// collision detector with the new estimate and the thrust the motors make.
//
// Status: kStarting while the driver brings the sensor up; kCalibrating while samples arrive and
// the gyro bias window runs (restarted by any motion); kReady once the bias and the level attitude
// seed the estimator; kLost when a ready or calibrating sensor stops delivering (the driver resets
// it after a fault) — the loop core moves an armed vehicle to FAILSAFE. After kLost the sensor
// comes back to kReady without a new calibration: the bias is known, and the estimator bridges the
// gap (clamped dt, boosted gain).
//
// Faults: each driver counter that rose gives one kImuFault event (reason = which, value = how
// many since its last event), at most one per kind a second so that a fault storm cannot flood
// the journal; every count is in the CycleRecords.
#include <array>
#include <cstdint>

#include "daemon/core/ImuSampleStage.hpp"
#include "daemon/core/ImuSource.hpp"
#include "daemon/core/StageObserver.hpp"
#include "spi/SpiBus.hpp"
#include "spi/icm42688/Icm42688Driver.hpp"

namespace qrecover::config {
struct Config;
}

namespace qrecover::daemon {

/// The stage's settings (what qrecover-replay runs without a driver) and the driver's.
struct ImuPipelineConfig : ImuStageConfig {
  spi::Icm42688DriverConfig driver{};
};

/// The pipeline's settings from a validated configuration (loop rate, [imu], [estimator]).
ImuPipelineConfig imuPipelineConfigFrom(const config::Config& config) noexcept;

class ImuPipeline final : public ImuSource {
 public:
  /// Keeps a reference to `bus`; it must outlive the pipeline.
  ImuPipeline(spi::SpiBus& bus, const ImuPipelineConfig& config) noexcept;

  void update(std::int64_t now_ns, OutputSink& sink) noexcept override;
  void setFlightContext(double expected_thrust_n, bool accelerometer_untrusted) noexcept override {
    stage_.setFlightContext(expected_thrust_n, accelerometer_untrusted);
  }
  [[nodiscard]] const ImuView& view() const noexcept override { return stage_.view(); }

  /// Skips the gyro bias window at rest: the first sample starts the estimator from this attitude
  /// (world from body) and bias [rad/s], its accelerometer untrusted. For a daemon restarted in
  /// flight, with its predecessor's last estimate (daemon/shell/FlightStateFile.hpp): a vehicle in
  /// the air is never at rest, so the window would never end. Call before the first update().
  void seed(const Eigen::Quaterniond& attitude, const Eigen::Vector3d& gyro_bias_rad_s) noexcept {
    stage_.seed(attitude, gyro_bias_rad_s);
  }

  /// Told the end of the driver, estimator and detector stages (StageObserver.hpp); null (the
  /// default): nobody. The observer must outlive the pipeline or be reset first.
  void setStageObserver(StageObserver* observer) noexcept {
    observer_ = observer;
    stage_.setStageObserver(observer);
  }

  [[nodiscard]] const spi::Icm42688Driver& driver() const noexcept { return driver_; }
  [[nodiscard]] const estimation::AttitudeEstimator& estimator() const noexcept {
    return stage_.estimator();
  }
  [[nodiscard]] const estimation::GyroBiasCalibrator& calibrator() const noexcept {
    return stage_.calibrator();
  }
  [[nodiscard]] const estimation::CollisionDetector& detector() const noexcept {
    return stage_.detector();
  }

 private:
  spi::Icm42688Driver driver_;
  ImuSampleStage stage_;
  StageObserver* observer_ = nullptr;
  std::array<spi::Icm42688Sample, spi::Icm42688Driver::kMaxSamplesPerPoll> samples_{};
};

}  // namespace qrecover::daemon
