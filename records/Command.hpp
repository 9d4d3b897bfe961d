#pragma once
// What reaches the loop from outside: operator commands from qrecoverctl,
// carried by an SPSC ring from the command-socket thread into the loop.
// Trivially copyable, so the ring copies it without allocation.
#include <array>
#include <cstdint>

namespace qrecover::daemon {

enum class CommandKind : std::uint8_t {
  kArm,
  kDisarm,
  kKill,      ///< immediate zero command and DISARMED; no re-arm until kDisarm
  kSetpoint,  ///< one sample of the attitude-and-thrust setpoint stream
  /// From the shell at start only, never from the socket: the predecessor of this process died
  /// while the vehicle was ARMED in flight (its state file under /run says so, written within the
  /// last second). Arms straight into RECOVERY as soon as the IMU is ready and every ESC fresh,
  /// within LoopCoreConfig::resume_window_ns; refused after that, or if any operator command
  /// comes first. The setpoint timeout runs from the resume: no stream, FAILSAFE.
  kResumeInFlight,
  /// The same for a predecessor that died in FAILSAFE in flight: FAILSAFE again (its level
  /// descent), never ARMED, since the input it lost has not been seen by the operator.
  kResumeInFailsafe,
};

struct Command {
  CommandKind kind = CommandKind::kDisarm;
  /// Chosen by the sender; the loop's reply event carries it back.
  std::uint32_t request_id = 0;
  /// kSetpoint: desired attitude, unit quaternion (w, x, y, z), world from body.
  std::array<float, 4> attitude_wxyz{1.0F, 0.0F, 0.0F, 0.0F};
  /// kSetpoint: collective thrust as a fraction of the four motors' maximum [0, 1].
  float collective_thrust = 0.0F;
};

}  // namespace qrecover::daemon
