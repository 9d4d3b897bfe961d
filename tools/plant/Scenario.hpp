#pragma once
// A run of the plant described by a TOML file (tools/emulator/scenarios/*.toml; every key, unit,
// range and default in tools/emulator/scenarios/README.md). Missing keys take the defaults of
// the structs below; unknown keys and out-of-range values are errors that name the file, line,
// column, key and allowed range:
//   wall_2p0.toml:3:12: physics.e = 1.4 is out of range: allowed 0.05..0.95
// Reads the file (the only I/O of the library); everything else is plain data.
#include <Eigen/Core>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "tools/plant/ImuModel.hpp"
#include "tools/plant/PrescribedMotion.hpp"
#include "tools/plant/Quadrotor.hpp"
#include "tools/plant/Scene.hpp"

namespace qrecover::plant {

enum class RunMode { kHover, kTiltSweep, kFree };

/// A fault the emulator injects at a scripted time ([[faults.event]]): what the vehicle's parts do
/// wrong, for the daemon's detection and reaction to be tested (docs/FAULTS.md).
enum class FaultKind : std::uint8_t {
  kEscSilent,          ///< motor's ESC stops transmitting (still obeys commands)
  kEscResume,          ///< ... and transmits again
  kEscErrors,          ///< motor's ESC reports `count` more errors
  kEscReboot,          ///< motor's ESC restarts (uptime from 0, needs its zero command again)
  kImuWhoAmI,          ///< WHO_AM_I reads `value` from now on (0x47 is healthy)
  kImuFrozen,          ///< the sensor repeats its last sample
  kImuUnfrozen,        ///< ... and samples again
  kImuBadHeaders,      ///< the next `count` FIFO records have a corrupted header
  kImuTransferErrors,  ///< the next `count` SPI transfers fail (EIO through spidev)
  kImuOverflow,        ///< the FIFO reports an overflow
  kImuClipping,        ///< the next `count` samples read full scale, alternating sign (a storm)
  kImuInvalidSamples,  ///< the next `count` samples read -32768 (the sensor's invalid marker)
  kCanErrorFrames,     ///< `count` error frames (bus errors) on the CAN bus
  kCanLinkDown,        ///< the CAN interface goes down ...
  kCanLinkUp,          ///< ... and comes back up
  kCanFlood,           ///< high-priority frames saturate the bus for `count` ms
  kSetpointStop,       ///< the operator's setpoint stream stops (in-process only)
  kLoopStall,          ///< the daemon's loop stalls for `count` ms (in-process only)
  kMotorThrust,        ///< motor's thrust is `scale` of nominal from now on (a chipped prop)
};

/// A motor's thrust scale: [physics] motor_thrust_scale from a badly weak motor (0.3) to one 20 %
/// stronger than the config says; the "motor_thrust" fault's scale may also be 0 (the prop lost).
inline constexpr double kMinMotorThrustScale = 0.3;
inline constexpr double kMaxMotorThrustScale = 1.2;

struct FaultEvent {
  /// After the release [s]; negative: during the hold, that long before the release (the
  /// injector applies anything earlier than the start at the start).
  double at_s = 0.0;
  FaultKind kind = FaultKind::kEscSilent;
  int motor = 1;       ///< ESC faults: 1..4
  int count = 1;       ///< kEscErrors, kImu{BadHeaders,TransferErrors,Clipping,InvalidSamples},
                       ///< kCanErrorFrames; kCanFlood, kLoopStall: milliseconds
  int value = 0;       ///< kImuWhoAmI
  double scale = 1.0;  ///< kMotorThrust: the motor's new thrust / nominal, [0, 1.2]
};

struct Scenario {
  std::string source;  ///< the file it came from (or the name given to parseScenario)
  // [run]
  double duration_s = 1.5;        ///< [s]
  RunMode mode = RunMode::kFree;  ///< "hover" | "tilt_sweep" | "free"
  bool hover_command = true;      ///< motors at hoverCommand() of the start voltage ...
  double command = 0.0;           ///< ... or at this command [0, 1] when hover_command = false
  // [scene]
  bool ground = true;
  std::vector<Plane> walls;
  // [initial]
  Eigen::Vector3d position_m{0.0, 0.0, -2.0};
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d attitude_rad = Eigen::Vector3d::Zero();  ///< roll, pitch, yaw (ZYX) [rad]
  Eigen::Vector3d rate_rad_s = Eigen::Vector3d::Zero();    ///< body [rad/s]
  // [impact]
  /// If >= 0: the start position is moved along the first wall's normal so that the vehicle's
  /// nearest feature is this far from the wall [m]. < 0: the position is used as given.
  double impact_gap_m = -1.0;
  // [tilt_sweep]
  TiltSweepParams tilt_sweep;
  // [physics]
  QuadrotorParams physics;
  // [imu]
  ImuParams imu;
  double imu_odr_error_ppm = 0.0;  ///< sample clock error against the host [ppm]
  std::uint64_t imu_seed = 1;
  // [[faults.event]], in time order
  std::vector<FaultEvent> faults;
};

class ScenarioError : public std::runtime_error {
 public:
  explicit ScenarioError(std::vector<std::string> messages);
  /// One line per error, "file:line:column: message".
  [[nodiscard]] const std::vector<std::string>& messages() const { return messages_; }

 private:
  std::vector<std::string> messages_;
};

/// Loads and validates a scenario file; throws ScenarioError listing every error found.
Scenario loadScenario(const std::string& path);
/// The same from text; `source_name` stands for the file in messages.
Scenario parseScenario(std::string_view text, const std::string& source_name);

}  // namespace qrecover::plant
