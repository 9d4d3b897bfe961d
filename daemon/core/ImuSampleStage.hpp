#pragma once
// The pure half of the IMU stage: everything after the ICM-42688-P driver. Each sample the driver
// delivered this cycle goes through the mounting calibration, then the gyro bias window at rest
// (until it is done) or the attitude estimator and the collision detector; the driver's state and
// fault counters become the IMU status and its events. No I/O, no clock, no allocation.
//
// Two owners run it: ImuPipeline (the daemon's ImuSource: the driver over an SpiBus in front) and
// qrecover-replay's ReplayImu (the recorded raw samples in front), so a recording replays through
// exactly the code that flew.
#include <array>
#include <cstdint>
#include <span>

#include "daemon/core/ImuSource.hpp"
#include "daemon/core/StageObserver.hpp"
#include "estimation/AttitudeEstimator.hpp"
#include "estimation/CollisionDetector.hpp"
#include "estimation/GyroBiasCalibrator.hpp"
#include "estimation/ImuMounting.hpp"
#include "spi/icm42688/Icm42688Driver.hpp"

namespace qrecover::daemon {

struct ImuStageConfig {
  estimation::ImuMountingConfig mounting{};
  estimation::GyroBiasCalibratorConfig calibration{};
  estimation::AttitudeEstimatorConfig estimator{};
  estimation::CollisionDetectorConfig detector{};
};

/// The driver's counters, one slot per Reason of an IMU fault (kImuFaultReasons, in order).
inline constexpr std::size_t kImuFaultKinds = 8;
using ImuFaultCounts = std::array<std::uint64_t, kImuFaultKinds>;
inline constexpr std::array<Reason, kImuFaultKinds> kImuFaultReasons{
    Reason::kImuTransferError, Reason::kImuWrongWhoAmI, Reason::kImuConfigMismatch,
    Reason::kImuFifoOverflow,  Reason::kImuBadData,     Reason::kImuFrozen,
    Reason::kImuClipping,      Reason::kImuReset,
};
/// The slots of kImuFaultReasons that count as CycleRecord::imu_errors.
[[nodiscard]] bool countsAsImuError(Reason reason) noexcept;

/// The driver's side of a cycle, as the stage needs it.
struct ImuDriverReport {
  bool running = false;            ///< reading the FIFO (not resetting or bringing the sensor up)
  ImuFaultCounts fault_counts{};   ///< cumulative
  std::uint64_t samples_lost = 0;  ///< flushed with an overflowed FIFO, cumulative
};

/// The driver's report of an Icm42688Driver.
[[nodiscard]] ImuDriverReport reportOf(const spi::Icm42688Driver& driver) noexcept;

class ImuSampleStage {
 public:
  explicit ImuSampleStage(const ImuStageConfig& config) noexcept;

  /// One cycle at now_ns: `samples` (oldest first, the driver's this cycle), then the status and
  /// the fault events from `driver` into `sink`, then the view.
  void process(std::int64_t now_ns, std::span<const spi::Icm42688Sample> samples,
               const ImuDriverReport& driver, OutputSink& sink) noexcept;

  void setFlightContext(double expected_thrust_n, bool accelerometer_untrusted) noexcept {
    expected_thrust_n_ = expected_thrust_n;
    accelerometer_untrusted_ = accelerometer_untrusted;
    estimator_.setExpectedThrust(expected_thrust_n);
  }
  /// ImuPipeline::seed.
  void seed(const Eigen::Quaterniond& attitude, const Eigen::Vector3d& gyro_bias_rad_s) noexcept {
    seed_attitude_ = attitude.normalized();
    seed_bias_rad_s_ = gyro_bias_rad_s;
    seeded_ = true;
  }
  /// ImuPipeline::setStageObserver: told the end of the estimator and detector stages.
  void setStageObserver(StageObserver* observer) noexcept { observer_ = observer; }
  [[nodiscard]] const ImuView& view() const noexcept { return view_; }
  [[nodiscard]] const estimation::AttitudeEstimator& estimator() const noexcept {
    return estimator_;
  }
  [[nodiscard]] const estimation::GyroBiasCalibrator& calibrator() const noexcept {
    return calibrator_;
  }
  [[nodiscard]] const estimation::CollisionDetector& detector() const noexcept { return detector_; }

 private:
  void take(const spi::Icm42688Sample& raw) noexcept;
  void setStatus(ImuStatus status, std::int64_t now_ns, OutputSink& sink) noexcept;
  void reportFaults(const ImuFaultCounts& counts, std::int64_t now_ns, OutputSink& sink) noexcept;
  void refreshView(const ImuDriverReport& driver,
                   std::span<const spi::Icm42688Sample> samples) noexcept;

  estimation::ImuMounting mounting_;
  estimation::GyroBiasCalibrator calibrator_;
  estimation::AttitudeEstimator estimator_;
  estimation::CollisionDetector detector_;
  StageObserver* observer_ = nullptr;
  double expected_thrust_n_ = 0.0;
  bool accelerometer_untrusted_ = false;
  bool collision_detected_ = false;  // an onset among this cycle's samples
  bool calibrated_ = false;
  bool seeded_ = false;
  Eigen::Quaterniond seed_attitude_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d seed_bias_rad_s_ = Eigen::Vector3d::Zero();
  ImuView view_{};

  ImuFaultCounts reported_{};
  std::array<std::int64_t, kImuFaultKinds> reported_at_ns_{};
  static constexpr std::int64_t kFaultReportPeriodNs = 1'000'000'000;
};

}  // namespace qrecover::daemon
