#pragma once
// The IMU stage as the loop core sees it: once per cycle it reads what the sensor delivered since
// the last cycle and brings the attitude estimate up to date. The daemon's implementation is
// ImuPipeline (the ICM-42688-P driver over an SpiBus, the mounting calibration, the gyro bias
// measured at rest, the attitude estimator); tests of other stages give the core a fake that is
// simply ready.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>

#include "daemon/core/Ports.hpp"
#include "records/Records.hpp"

namespace qrecover::daemon {

/// The IMU stage's state after this cycle's update().
struct ImuView {
  ImuStatus status = ImuStatus::kStarting;
  std::uint8_t samples_this_cycle = 0;
  std::int64_t sample_time_ns = 0;  ///< the newest sample's time, 0 before the first [ns]
  std::uint64_t samples_total = 0;
  std::uint32_t fifo_overflows = 0;  ///< cumulative
  std::uint64_t samples_lost = 0;    ///< flushed with an overflowed FIFO, cumulative
  std::uint32_t errors = 0;          ///< every other counted IMU fault, cumulative
  /// world (NED) from body (FRD); valid once status is kReady.
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();
  Eigen::Vector3d rate_rad_s = Eigen::Vector3d::Zero();        ///< bias-corrected, body
  Eigen::Vector3d accel_world_m_s2 = Eigen::Vector3d::Zero();  ///< eq. 11, NED
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();

  // The collision detector (paper eq. 11-12 on the thrust-free residual), run on every sample.
  bool collision_detected = false;        ///< a new impact began in this cycle's samples
  bool collision_active = false;          ///< an impact's event is open (until the hold re-arms)
  bool collision_in_contact = false;      ///< the residual is still above the integration threshold
  bool collision_strong = false;          ///< the open (or last) event's strength says IDLING
  double horizontal_residual_m_s2 = 0.0;  ///< |[r_x, r_y]| in world, the newest sample
  double collision_peak_m_s2 = 0.0;       ///< the open (or last) event's peak
  double collision_delta_v_m_s = 0.0;     ///< the open (or last) event's velocity change
  std::uint64_t collisions = 0;           ///< events since start
  /// The residual's [r_x, r_y] itself: the contact's push, away from the obstacle [m/s^2].
  Eigen::Vector2d residual_xy_m_s2 = Eigen::Vector2d::Zero();

  // This cycle's inputs as the recording keeps them (qrecover-replay).
  bool driver_running = false;  ///< the driver read the FIFO (not resetting the sensor)
  /// The first min(samples_this_cycle, kRecordedImuSamples) raw samples.
  std::array<RawImuSample, kRecordedImuSamples> raw{};
};

class ImuSource {
 public:
  virtual ~ImuSource() = default;
  /// One cycle at now_ns: read, estimate, and publish the IMU's events (status changes, faults)
  /// to `sink`. Must not block, allocate or make a system call beyond its SPI transfers.
  virtual void update(std::int64_t now_ns, OutputSink& sink) noexcept = 0;
  /// What the controller side knows for this cycle's samples: the thrust the motors make [N]
  /// (what the detector subtracts) and whether the accelerometer reads anything but gravity (from
  /// a collision until the vehicle is level again). Called before update().
  virtual void setFlightContext(double expected_thrust_n,
                                bool accelerometer_untrusted) noexcept = 0;
  [[nodiscard]] virtual const ImuView& view() const noexcept = 0;

 protected:
  ImuSource() = default;
  ImuSource(const ImuSource&) = default;
  ImuSource& operator=(const ImuSource&) = default;
};

}  // namespace qrecover::daemon
