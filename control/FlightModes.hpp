#pragma once
// The paper's hybrid collision-recovery automaton (§2.1, §3.3, Fig. 4) as explicit tables: four
// flight modes while the vehicle is armed, one step per loop cycle, every transition an event
// with its cause. The vehicle's own automaton (DISARMED, ARMED, FAILSAFE, KILLED; daemon/core)
// sits above it: these modes exist only while ARMED. "levering" is a part of RECOVERY (the mode
// the records show), entered and left by transitions RECOVERY -> RECOVERY with their causes.
//
// The transitions, one row each with its cause, and what the motors do in each mode: as tables
// for readers in docs/ARCHITECTURE.md, "The two automata" and "The loop core and its ports"; in
// code, step() and its stepCollision(), stepIdling(), stepLever() below, the motors in
// LoopCore::computeMotorCommands.
//
// The IDLING -> RECOVERY guard is a reachable-set test behind ReachabilityGuard: in the loop, the
// recovery capture set computed offline (control/GuardTable.hpp, docs/REACHABILITY.md); without a
// table (the baseline) NoGuard, which never holds, so IDLING ends on its timeout. A state the
// guard does not cover (a rate beyond the table's grid: covers() false) ends IDLING at once: the
// coast keeps the rate (|omega'| <= the disturbance, about 0.3 rad/s over the timeout), so waiting
// cannot bring the state onto the grid and only adds rotation; the recovery controller, globally
// stable, brakes it from the first cycle (docs/REACHABILITY.md, "Beyond the grid").
//
// Pure: no clock (time in the inputs), no I/O, no allocation.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

#include "control/FlightModeTypes.hpp"

namespace qrecover::control {

/// The state the guards see, in per-axis tilt coordinates (see tiltCoordinates()).
struct GuardState {
  /// Tilt about the body x and y axes [rad], each in [-pi, pi]: the rotation vector of the
  /// shortest rotation taking the body's z axis to the world's down, in body axes.
  Eigen::Vector2d tilt_rad = Eigen::Vector2d::Zero();
  /// Body rates about x and y [rad/s].
  Eigen::Vector2d rate_rad_s = Eigen::Vector2d::Zero();
};

/// Per-axis tilt coordinates of an attitude and rate: the tilt as a rotation vector about
/// horizontal body axes (yaw does not enter), so a 110 deg roll reads (1.92, 0); Euler pitch,
/// limited to +-90 deg, could not express the paper's idling set. At exactly 180 deg (upside down)
/// the axis is taken about body x.
GuardState tiltCoordinates(const Eigen::Quaterniond& q_world_from_body,
                           const Eigen::Vector3d& rate_rad_s) noexcept;

/// The IDLING -> RECOVERY guard: whether the recovery controller, switched on in `state`, reaches
/// the recovery target (the capture set), and by how much (negative inside, as a level-set value).
class ReachabilityGuard {
 public:
  virtual ~ReachabilityGuard() = default;
  [[nodiscard]] virtual double value(const GuardState& state) const noexcept = 0;
  [[nodiscard]] bool inside(const GuardState& state) const noexcept { return value(state) <= 0.0; }
  /// Whether value() knows the state at all (a table: the rates lie on its grid).
  [[nodiscard]] virtual bool covers(const GuardState& /*state*/) const noexcept { return true; }

 protected:
  ReachabilityGuard() = default;
  ReachabilityGuard(const ReachabilityGuard&) = default;
  ReachabilityGuard& operator=(const ReachabilityGuard&) = default;
};

/// A guard that never holds (value +1): IDLING always ends on idling_timeout_s.
class NoGuard final : public ReachabilityGuard {
 public:
  [[nodiscard]] double value(const GuardState&) const noexcept override { return 1.0; }
};

/// The paper's idling target set (§3.3) as a guard, for tests and for the check of how it sits in
/// the capture set (tests/reach); not the loop's guard (GuardTable is). Per axis
/// |theta| = 110 +- 20 deg with the rate turning it back toward level at 180 +- 85 deg/s
/// (theta_dot = -180 deg/s for theta = +110 deg), on either axis; level itself (|theta| below the
/// box) counts as inside too. The value is the largest normalised distance outside the box (<= 0
/// inside).
class IdlingTargetBox final : public ReachabilityGuard {
 public:
  struct Box {
    double tilt_center_rad = 110.0 * 3.14159265358979323846 / 180.0;
    double tilt_half_width_rad = 20.0 * 3.14159265358979323846 / 180.0;
    double rate_center_rad_s = -180.0 * 3.14159265358979323846 / 180.0;  ///< toward level
    double rate_half_width_rad_s = 85.0 * 3.14159265358979323846 / 180.0;
  };
  IdlingTargetBox() noexcept = default;
  explicit IdlingTargetBox(const Box& box) noexcept : box_(box) {}
  [[nodiscard]] double value(const GuardState& state) const noexcept override;

 private:
  Box box_{};
};

struct FlightModesConfig {
  /// Longest COLLISION [s], range [0.005, 1]: contact that goes on (a vehicle pressed against the
  /// wall) must not keep the controller off for good.
  double collision_max_s = 0.05;
  /// Longest IDLING [s], range [0, 2]: if the guard never holds, recover anyway.
  double idling_timeout_s = 0.15;
  /// The recovery target set (paper §3.3): tilt within this on each axis [rad] ...
  double target_tilt_rad = 3.0 * 3.14159265358979323846 / 180.0;
  /// ... and rates within this on each axis [rad/s] ...
  double target_rate_rad_s = 15.0 * 3.14159265358979323846 / 180.0;
  /// ... for this long [s], range [0, 1].
  double target_dwell_s = 0.05;
  /// ... and falling slower than this [m/s], range (0, 10]: the paper's target set is the
  /// attitude's; a vehicle that is level but still falls at the speed the tumble gave it has not
  /// recovered (normal flight would carry it into the ground).
  double max_descent_m_s = 0.5;
  /// A collision whose roll and pitch rates stay below this [rad/s] has not rotated the vehicle:
  /// COLLISION keeps the motors' thrust and goes on to RECOVERY, never IDLING, however strong.
  double no_rotation_rate_rad_s = 60.0 * 3.14159265358979323846 / 180.0;
  /// Pinned to the wall (docs/REACHABILITY.md, "Hits at and below the CG"): in RECOVERY, in
  /// contact, the thrust axis's horizontal part toward the contact (against the residual's push)
  /// at least sin(pinned_tilt_rad) [rad], range [10, 90] deg ...
  double pinned_tilt_rad = 25.0 * 3.14159265358979323846 / 180.0;
  /// ... roll and pitch rates below this [rad/s] ...
  double pinned_rate_rad_s = 30.0 * 3.14159265358979323846 / 180.0;
  /// ... for this long [s], range [0.02, 2]: then RECOVERY levers the vehicle off (levering()).
  double pinned_dwell_s = 0.2;
  /// The lever ends once the thrust axis leans toward the wall by less than this [rad], range
  /// [0, 90] deg: off the wall, the recovery controller's differentials win again ...
  double pinned_release_tilt_rad = 20.0 * 3.14159265358979323846 / 180.0;
  /// ... or after this long [s], range [0.05, 5].
  double pinned_lever_max_s = 1.0;
};

/// What the automaton sees each cycle.
struct FlightModeInputs {
  std::int64_t now_ns = 0;
  bool collision_detected = false;  ///< the detector's edge this cycle (one per impact)
  bool contact_active = false;      ///< the detector's residual still above its threshold
  bool strong_collision = false;    ///< the strength estimate says IDLING
  GuardState state{};               ///< attitude and rates in tilt coordinates
  double descent_m_s = 0.0;         ///< vertical speed since the collision, down positive [m/s]
  /// The detector's residual, horizontal world part [m/s^2]: the contact's push, away from it.
  Eigen::Vector2d residual_xy_m_s2 = Eigen::Vector2d::Zero();
  /// The thrust axis (body -z) in world NED, unit: up is (0, 0, -1).
  Eigen::Vector3d thrust_axis_world{0.0, 0.0, -1.0};
};

struct ModeTransition {
  FlightMode from = FlightMode::kNormal;
  FlightMode to = FlightMode::kNormal;
  ModeCause cause = ModeCause::kNone;
  /// The guard's value at the transition (IDLING -> RECOVERY), else 0.
  double guard_value = 0.0;
};

class FlightModes {
 public:
  /// The guard is kept by reference and must outlive the automaton.
  FlightModes(const FlightModesConfig& config, const ReachabilityGuard& guard) noexcept;

  /// One cycle; returns the transition taken this cycle (to == from and cause kNone if none). At
  /// most one transition per cycle: a mode is always held for at least one cycle.
  ModeTransition step(const FlightModeInputs& inputs) noexcept;

  /// Back to NORMAL (the vehicle was disarmed or armed again); a transition if it was elsewhere.
  ModeTransition reset(std::int64_t now_ns) noexcept;

  /// Straight into RECOVERY (cause kResumed), whatever the mode: a restarted daemon took over a
  /// vehicle that was armed in flight, whose attitude and rates it cannot assume to be level.
  ModeTransition resume(std::int64_t now_ns) noexcept;

  [[nodiscard]] FlightMode mode() const noexcept { return mode_; }
  /// When the current mode was entered [ns].
  [[nodiscard]] std::int64_t enteredNs() const noexcept { return entered_ns_; }
  /// The guard's value this cycle (what the telemetry shows; 0 outside IDLING).
  [[nodiscard]] double guardValue() const noexcept { return guard_value_; }
  /// Whether the estimator must not trust its accelerometer: from COLLISION until NORMAL again
  /// (an impact, a free tumble and a recovery read anything but gravity).
  [[nodiscard]] bool accelerometerUntrusted() const noexcept {
    return mode_ != FlightMode::kNormal;
  }
  /// In COLLISION: the hit has not rotated the vehicle yet, so the motors keep their command
  /// instead of dropping to the idle floor.
  [[nodiscard]] bool holdsThrust() const noexcept {
    return mode_ == FlightMode::kCollision && !rotated_;
  }
  /// Since the vehicle left NORMAL, the motors were cut (COLLISION at the idle floor, IDLING, or
  /// a resume): the fall that the cut caused is what RECOVERY's descent arrest is for. A hit that
  /// kept the thrust loses only what the wall gives, as a vehicle without the strategy does, and
  /// an arrest on the speed integrated through the impact would add that integral's error.
  [[nodiscard]] bool thrustWasCut() const noexcept { return thrust_cut_; }
  /// In RECOVERY, pinned to the wall (entered with cause kPinned): the loop levers the vehicle
  /// off with the one motor whose thrust turns it toward level on the longest arm (leverMotor()),
  /// the others at the idle floor, until the tilt toward the wall is below
  /// pinned_release_tilt_rad (docs/REACHABILITY.md, "Hits at and below the CG").
  [[nodiscard]] bool levering() const noexcept { return levering_; }

 private:
  ModeTransition enter(FlightMode to, ModeCause cause, std::int64_t now_ns) noexcept;
  [[nodiscard]] bool inTargetSet(const FlightModeInputs& in) const noexcept;
  [[nodiscard]] bool pressedIntoContact(const FlightModeInputs& in) const noexcept;
  double pinnedFor(const FlightModeInputs& in) noexcept;
  ModeTransition startLever(const FlightModeInputs& in) noexcept;
  ModeTransition stepLever(const FlightModeInputs& in, double in_mode_s) noexcept;
  ModeTransition stepCollision(const FlightModeInputs& in, double in_mode_s) noexcept;
  ModeTransition stepIdling(const FlightModeInputs& in, double in_mode_s) noexcept;

  FlightModesConfig config_;
  const ReachabilityGuard& guard_;
  FlightMode mode_ = FlightMode::kNormal;
  std::int64_t entered_ns_ = 0;
  std::int64_t in_target_since_ns_ = -1;
  std::int64_t pinned_since_ns_ = -1;  ///< since when RECOVERY presses into the contact, else -1
  bool levering_ = false;              ///< see levering()
  Eigen::Vector2d away_from_wall_ = Eigen::Vector2d::Zero();  ///< the push when it was pinned
  double guard_value_ = 0.0;
  bool rotated_ = false;     ///< since the detection, a roll or pitch rate passed no_rotation_rate
  bool thrust_cut_ = false;  ///< see thrustWasCut()
};

}  // namespace qrecover::control
