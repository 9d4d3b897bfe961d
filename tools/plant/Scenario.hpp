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
