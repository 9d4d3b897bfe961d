#pragma once
// Drives a Quadrotor forward to each due IMU sample time and measures there, so that samples are
// not snapped to the integration grid. The emulator calls advanceTo(now) from its 1 kHz loop and
// pushes each measurement into its ICM-42688-P register model; in-process tests push them into an
// estimator. The plant, the model and the clock are the caller's (non-owning; they must outlive
// the sampler); the plant's own time is tracked here in ns from `start_ns`. No allocation.
#include <cstdint>

#include "tools/plant/ImuModel.hpp"
#include "tools/plant/Quadrotor.hpp"
#include "tools/plant/SampleClock.hpp"

namespace qrecover::plant {

class ImuSampler {
 public:
  /// The plant is at host time `start_ns` now.
  ImuSampler(Quadrotor& plant, ImuModel& imu, SampleClock& clock, std::int64_t start_ns)
      : plant_(plant), imu_(imu), clock_(clock), time_ns_(start_ns) {}

  /// Advances the plant to host time t_ns (>= timeNs(); earlier is a no-op), stopping at every
  /// sample time <= t_ns on the way, where `on_sample(const ImuMeasurement&)` is called. Motor
  /// commands set before the call hold throughout.
  template <typename OnSample>
  void advanceTo(std::int64_t t_ns, OnSample&& on_sample) {
    while (clock_.nextSampleTimeNs() <= t_ns) {
      const std::int64_t sample_ns = clock_.nextSampleTimeNs();
      advancePlantTo(sample_ns);
      on_sample(measureNow(sample_ns));
      clock_.advance();
    }
    advancePlantTo(t_ns);
  }

  /// A measurement at the plant's present state (stamped `time_ns`), without advancing.
  ImuMeasurement measureNow(std::int64_t time_ns);

  /// Host time the plant has reached [ns].
  [[nodiscard]] std::int64_t timeNs() const { return time_ns_; }

 private:
  void advancePlantTo(std::int64_t t_ns);

  Quadrotor& plant_;
  ImuModel& imu_;
  SampleClock& clock_;
  std::int64_t time_ns_;
};

}  // namespace qrecover::plant
