#include "tools/plant/ImuSampler.hpp"

namespace qrecover::plant {

ImuMeasurement ImuSampler::measureNow(std::int64_t time_ns) {
  const Acceleration a = plant_.meanAcceleration();
  return imu_.measure(time_ns, plant_.state(), a.accel_world_m_s2, a.angular_accel_body_rad_s2,
                      plant_.motorSpeedsRadS(), plant_.motorPhasesRad());
}

void ImuSampler::advancePlantTo(std::int64_t t_ns) {
  if (t_ns <= time_ns_) {
    return;
  }
  plant_.advance(static_cast<double>(t_ns - time_ns_) * 1e-9);
  time_ns_ = t_ns;
}

}  // namespace qrecover::plant
