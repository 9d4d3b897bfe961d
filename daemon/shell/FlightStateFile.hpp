#pragma once
// The state file a running daemon leaves for its successor: while the vehicle is armed in flight,
// the service thread (daemon/shell/ServiceSupervisor.hpp) writes the latest cycle's state, mode,
// attitude and gyro bias to $RUNTIME_DIRECTORY/flight-state at 20 Hz, and removes it when the
// vehicle is no longer in flight or the daemon stops cleanly. A daemon that systemd restarted
// after a crash (kill -9, a fault) finds it: written within the last second and armed in flight,
// it resumes in the state it finds (docs/OPERATIONS.md, docs/FAULTS.md): FAILSAFE in FAILSAFE,
// ARMED in RECOVERY; otherwise it never arms by itself. At most once per service run: the first
// resume leaves a marker (`resumed`) beside the file, which systemd keeps across restarts
// (RuntimeDirectoryPreserve=restart) and removes at a clean stop, so a crash loop re-arms once.
//
// /run is a tmpfs, so the file never survives a reboot, and CLOCK_MONOTONIC, which stamps it, is
// the same clock in every process of one boot.
//
// The format is text, one "key value..." per line, so that a person can read it on the vehicle;
// the checksum is FNV-1a (64 bit) over every byte before the "checksum" line:
//   qrecover-flight-state 2
//   written_ns 123456789000
//   state ARMED
//   mode RECOVERY
//   attitude_wxyz 0.99 0.01 -0.02 0.1
//   gyro_bias_rad_s 0.001 -0.002 0.0005
//   checksum 0123456789abcdef
//   end
// A file is taken only if it is a regular file of the daemon's own user, at most
// kFlightStateMaxBytes long, opened without following a symbolic link or blocking on a FIFO, with
// the checksum right and every value plausible (a unit quaternion, a bias under
// kMaxGyroBiasRadS, a positive time); anything else is ignored with the reason.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "records/Command.hpp"
#include "records/Records.hpp"

namespace qrecover::daemon {

struct FlightState {
  std::int64_t written_ns = 0;  ///< CLOCK_MONOTONIC when the writer took it
  VehicleState state = VehicleState::kDisarmed;
  control::FlightMode mode = control::FlightMode::kNormal;
  std::array<double, 4> attitude_wxyz{1.0, 0.0, 0.0, 0.0};  ///< world (NED) from body (FRD)
  std::array<double, 3> gyro_bias_rad_s{};
};

/// A successor resumes only from a file written at most this long before it looked [ns].
inline constexpr std::int64_t kFlightStateMaxAgeNs = 1'000'000'000;
/// A longer file is not ours (ours is about 200 bytes) [bytes].
inline constexpr std::size_t kFlightStateMaxBytes = 1024;
/// The attitude's norm may differ from 1 by this much (the writer's float rounding is 1e-7) [1].
inline constexpr double kUnitQuaternionTolerance = 1e-3;
/// A gyro bias beyond this per axis is not a bias the calibration could have measured: the
/// ICM-42688-P's zero-rate offset is +-0.5 dps typical, 20 dps is a broken sensor [rad/s].
inline constexpr double kMaxGyroBiasRadS = 0.35;

/// Evidence from the vehicle itself that it flies. A setpoint stream is not (a bench test with
/// props on streams too, the vehicle at rest on the ground). The vehicle counts as in flight
/// while ARMED or FAILSAFE and either
///  - a collision, idling or recovery is in progress (mode not NORMAL), or
///  - since it was armed, one cycle showed it airborne: the controller's collective at least
///    kAirborneThrustFraction of the hover thrust, and the vehicle moving: a body rate of at least
///    kMovingRateRadS or a world acceleration of at least kMovingAccelMS2 (more than the rotors'
///    vibration on a frame the ground holds still). That evidence holds until the vehicle leaves
///    ARMED and FAILSAFE, or flies ARMED in NORMAL below that collective (landed, thrust cut).
/// A vehicle on the ground, whatever it streams, never moved like that; a vehicle that took off
/// did (its climb), and keeps the evidence while it hovers still. What it cannot see: a hover
/// entered without ever moving by that much (the test VM's prescribed hover), which is therefore
/// not resumed.
class FlightEvidence {
 public:
  static constexpr double kAirborneThrustFraction = 0.5;
  static constexpr double kMovingRateRadS = 0.3;  ///< 17 deg/s
  static constexpr double kMovingAccelMS2 = 2.0;  ///< 0.2 g

  /// `hover_thrust_n`: the collective that holds the vehicle up, m g [N].
  explicit FlightEvidence(double hover_thrust_n) noexcept : hover_thrust_n_(hover_thrust_n) {}

  /// Takes one cycle (any rate: the service thread samples them at 20 Hz); whether the vehicle is
  /// in flight after it.
  bool update(const CycleRecord& cycle) noexcept;
  [[nodiscard]] bool inFlight() const noexcept { return in_flight_; }

 private:
  double hover_thrust_n_;
  bool in_flight_ = false;
};

/// The state to write for `cycle`, stamped `now_ns`.
[[nodiscard]] FlightState flightStateOf(const CycleRecord& cycle, std::int64_t now_ns) noexcept;

[[nodiscard]] std::string formatFlightState(const FlightState& state);
/// Nothing if `text` is not a complete, intact and plausible file of this format (a torn, foreign
/// or forged one); then `why`, if given, says what is wrong with it.
[[nodiscard]] std::optional<FlightState> parseFlightState(std::string_view text,
                                                          std::string* why = nullptr);

/// Writes `state` to `path` atomically: a new temporary file (never through a symbolic link or
/// into an existing file), renamed over it. False and `error` if it could not.
bool writeFlightState(const std::string& path, const FlightState& state, std::string& error);

struct FlightStateRead {
  std::optional<FlightState> state;
  /// Why a file that is there was not taken ("" when it was, or when there is none).
  std::string ignored_because;
};
/// The file at `path`, checked as the header says; never blocks.
[[nodiscard]] FlightStateRead readFlightState(const std::string& path);

/// Whether a successor that read `state` at `now_ns` resumes in flight: a complete file, written
/// at most `max_age_ns` before (and not in the future), with the vehicle armed.
[[nodiscard]] bool resumesInFlight(const std::optional<FlightState>& state, std::int64_t now_ns,
                                   std::int64_t max_age_ns = kFlightStateMaxAgeNs) noexcept;

/// What a starting daemon does with its predecessor's file: resume (`state`, then `command`:
/// kResumeInFailsafe for a FAILSAFE predecessor, kResumeInFlight for an ARMED one), or not; either
/// way `message` is the journal line at `priority` (syslog) that says why, "" when there was no
/// file.
struct ResumeDecision {
  std::optional<FlightState> state;
  CommandKind command = CommandKind::kResumeInFlight;
  int priority = 0;
  std::string message;
};
/// Reads the file at `path` and removes it (it is used once), checks its age at `now_ns`, and
/// claims the one resume of this service run at `marker_path`. No file, or a file not taken, and
/// the daemon starts DISARMED like any other start.
[[nodiscard]] ResumeDecision takePredecessorFlightState(const std::string& path,
                                                        const std::string& marker_path,
                                                        std::int64_t now_ns,
                                                        std::int64_t max_age_ns);

/// Records that this service run resumed once, by creating the marker at `marker_path` (never
/// through a symbolic link). False if it is there already (a resume happened since the service
/// started) or cannot be made; `why` says which. A resume that cannot be recorded is not taken:
/// nothing would stop the next crash from re-arming again.
bool claimResume(const std::string& marker_path, std::string& why);

}  // namespace qrecover::daemon
