#include "daemon/core/SetpointStream.hpp"

#include <cmath>

namespace qrecover::daemon {
namespace {

// A client's float quaternion normalised in single precision is within ~1e-6 of unit length;
// 1 % in the squared norm admits any honest rounding and rejects a wrong convention (Euler
// angles, a zero quaternion).
constexpr float kUnitNormSquaredTolerance = 0.01F;

}  // namespace

SetpointStream::SetpointStream(std::int64_t timeout_ns, const Setpoint& level_hover) noexcept
    : timeout_ns_(timeout_ns), level_hover_(level_hover), current_(level_hover) {}

SetpointStream::SampleResult SetpointStream::accept(const Command& sample,
                                                    std::int64_t now_ns) noexcept {
  float norm_squared = 0.0F;
  for (const float q : sample.attitude_wxyz) {
    if (!std::isfinite(q)) {
      return SampleResult::kInvalid;
    }
    norm_squared += q * q;
  }
  const float thrust = sample.collective_thrust;
  if (!std::isfinite(thrust) || thrust < 0.0F || thrust > 1.0F ||
      std::fabs(norm_squared - 1.0F) > kUnitNormSquaredTolerance) {
    return SampleResult::kInvalid;
  }
  const float norm = std::sqrt(norm_squared);
  for (std::size_t i = 0; i < current_.attitude_wxyz.size(); ++i) {
    current_.attitude_wxyz[i] = sample.attitude_wxyz[i] / norm;
  }
  current_.collective_thrust = thrust;
  last_sample_ns_ = now_ns;
  if (!streaming_) {
    streaming_ = true;
    return SampleResult::kStreamStarted;
  }
  return SampleResult::kAccepted;
}

bool SetpointStream::expire(std::int64_t now_ns) noexcept {
  if (!streaming_ || now_ns - last_sample_ns_ <= timeout_ns_) {
    return false;
  }
  streaming_ = false;
  current_ = level_hover_;
  return true;
}

void SetpointStream::resumeAt(std::int64_t now_ns) noexcept {
  streaming_ = true;
  current_ = level_hover_;
  last_sample_ns_ = now_ns;
}

}  // namespace qrecover::daemon
