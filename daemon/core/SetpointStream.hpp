#pragma once
// The attitude-and-thrust setpoint stream from qrecoverctl: the setpoint in force and whether the
// stream is alive. Without a stream the vehicle holds level hover; once a stream has started, a
// gap longer than the timeout ends it (the state machine turns that into FAILSAFE when armed).
#include <array>
#include <cstdint>

#include "records/Command.hpp"

namespace qrecover::daemon {

struct Setpoint {
  /// Unit quaternion (w, x, y, z), world from body.
  std::array<float, 4> attitude_wxyz{1.0F, 0.0F, 0.0F, 0.0F};
  /// Collective thrust as a fraction of the four motors' maximum [0, 1].
  float collective_thrust = 0.0F;
};

class SetpointStream {
 public:
  enum class SampleResult : std::uint8_t {
    kAccepted,       ///< a sample of a running stream
    kStreamStarted,  ///< the first sample of a new stream
    kInvalid,        ///< not finite, not a unit quaternion, or thrust outside [0, 1]: ignored
  };

  /// `timeout_ns` > 0: a running stream without a sample for longer ends. `level_hover` is the
  /// setpoint held while no stream runs.
  SetpointStream(std::int64_t timeout_ns, const Setpoint& level_hover) noexcept;

  /// One kSetpoint command received at `now_ns`.
  SampleResult accept(const Command& sample, std::int64_t now_ns) noexcept;

  /// True exactly once when the running stream times out at `now_ns`; the setpoint returns to
  /// level hover.
  bool expire(std::int64_t now_ns) noexcept;

  /// A restarted daemon took over a vehicle in flight at `now_ns`: the predecessor's stream is
  /// taken to have sent its last sample then, holding level hover, so that without a new stream
  /// it times out (FAILSAFE) as a stream that stopped would.
  void resumeAt(std::int64_t now_ns) noexcept;

  [[nodiscard]] const Setpoint& current() const noexcept { return current_; }
  [[nodiscard]] bool streaming() const noexcept { return streaming_; }

 private:
  std::int64_t timeout_ns_;
  Setpoint level_hover_;
  Setpoint current_;
  bool streaming_ = false;
  std::int64_t last_sample_ns_ = 0;
};

}  // namespace qrecover::daemon
