#include "control/FlightModes.hpp"

#include <algorithm>
#include <cmath>

namespace qrecover::control {
namespace {

constexpr double kNsPerS = 1e9;

double secondsSince(std::int64_t then_ns, std::int64_t now_ns) noexcept {
  return static_cast<double>(now_ns - then_ns) / kNsPerS;
}

}  // namespace

const char* toString(FlightMode mode) noexcept {
  switch (mode) {
    case FlightMode::kNormal:
      return "NORMAL";
    case FlightMode::kCollision:
      return "COLLISION";
    case FlightMode::kIdling:
      return "IDLING";
    case FlightMode::kRecovery:
      return "RECOVERY";
  }
  return "?";
}

const char* toString(ModeCause cause) noexcept {
  switch (cause) {
    case ModeCause::kNone:
      return "none";
    case ModeCause::kCollisionDetected:
      return "collision_detected";
    case ModeCause::kContactEnded:
      return "contact_ended";
    case ModeCause::kCollisionTimeout:
      return "collision_timeout";
    case ModeCause::kGuardHolds:
      return "guard_holds";
    case ModeCause::kIdlingTimeout:
      return "idling_timeout";
    case ModeCause::kTargetReached:
      return "target_reached";
    case ModeCause::kReset:
      return "reset";
    case ModeCause::kResumed:
      return "resumed";
    case ModeCause::kBeyondGrid:
      return "beyond_grid";
    case ModeCause::kPinned:
      return "pinned";
    case ModeCause::kOffTheWall:
      return "off_the_wall";
    case ModeCause::kLeverTimeout:
      return "lever_timeout";
  }
  return "?";
}

GuardState tiltCoordinates(const Eigen::Quaterniond& q_world_from_body,
                           const Eigen::Vector3d& rate_rad_s) noexcept {
  // The world's down in body axes, and the shortest rotation (about a horizontal body axis)
  // taking the body's z axis onto it.
  const Eigen::Vector3d down_body = q_world_from_body.conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ().cross(down_body);  // (-d_y, d_x, 0)
  const double angle = std::atan2(axis.norm(), down_body.z());             // [0, pi]
  GuardState state;
  if (axis.norm() > 1e-12) {
    // The body's tilt is the rotation from level to now: the opposite of this one.
    state.tilt_rad = -angle * axis.head<2>() / axis.norm();
  } else if (down_body.z() < 0.0) {
    state.tilt_rad = {3.14159265358979323846, 0.0};  // upside down: about body x by convention
  }
  state.rate_rad_s = rate_rad_s.head<2>();
  return state;
}

double IdlingTargetBox::value(const GuardState& state) const noexcept {
  // Inside on either axis suffices: the paper gives the same box for roll and pitch, and a hit
  // tumbles the vehicle about one of them; the other axis must be near level.
  double best = 1e9;
  for (int axis = 0; axis < 2; ++axis) {
    const double tilt = state.tilt_rad[axis];
    const double sign = tilt >= 0.0 ? 1.0 : -1.0;
    const double rate_toward_level = sign * state.rate_rad_s[axis];  // negative: returning
    const double d_tilt =
        std::abs(std::abs(tilt) - box_.tilt_center_rad) / box_.tilt_half_width_rad;
    const double d_rate =
        std::abs(rate_toward_level - box_.rate_center_rad_s) / box_.rate_half_width_rad_s;
    const double other_tilt = std::abs(state.tilt_rad[1 - axis]) / box_.tilt_half_width_rad;
    best = std::min(best, std::max({d_tilt, d_rate, other_tilt}) - 1.0);
  }
  return best;
}

FlightModes::FlightModes(const FlightModesConfig& config, const ReachabilityGuard& guard) noexcept
    : config_(config), guard_(guard) {}

ModeTransition FlightModes::enter(FlightMode to, ModeCause cause, std::int64_t now_ns) noexcept {
  const ModeTransition transition{
      .from = mode_, .to = to, .cause = cause, .guard_value = guard_value_};
  if (mode_ == FlightMode::kNormal && to == FlightMode::kCollision) {
    thrust_cut_ = false;  // a new event
  }
  mode_ = to;
  entered_ns_ = now_ns;
  in_target_since_ns_ = -1;
  pinned_since_ns_ = -1;
  levering_ = false;
  if (to == FlightMode::kCollision) {
    rotated_ = false;
  }
  thrust_cut_ = thrust_cut_ || to == FlightMode::kIdling;
  return transition;
}

bool FlightModes::inTargetSet(const FlightModeInputs& in) const noexcept {
  return in.state.tilt_rad.cwiseAbs().maxCoeff() <= config_.target_tilt_rad &&
         in.state.rate_rad_s.cwiseAbs().maxCoeff() <= config_.target_rate_rad_s &&
         in.descent_m_s <= config_.max_descent_m_s;
}

ModeTransition FlightModes::step(const FlightModeInputs& in) noexcept {
  const std::int64_t now = in.now_ns;
  const double in_mode_s = secondsSince(entered_ns_, now);
  guard_value_ = 0.0;
  switch (mode_) {
    case FlightMode::kNormal:
      if (in.collision_detected) {
        return enter(FlightMode::kCollision, ModeCause::kCollisionDetected, now);
      }
      break;
    case FlightMode::kCollision:
      return stepCollision(in, in_mode_s);
    case FlightMode::kIdling:
      return stepIdling(in, in_mode_s);
    case FlightMode::kRecovery:
      if (in.collision_detected) {
        return enter(FlightMode::kCollision, ModeCause::kCollisionDetected, now);
      }
      if (levering_) {
        return stepLever(in, in_mode_s);
      }
      if (pinnedFor(in) >= config_.pinned_dwell_s) {
        return startLever(in);
      }
      if (inTargetSet(in)) {
        if (in_target_since_ns_ < 0) {
          in_target_since_ns_ = now;
        }
        if (secondsSince(in_target_since_ns_, now) >= config_.target_dwell_s) {
          return enter(FlightMode::kNormal, ModeCause::kTargetReached, now);
        }
      } else {
        in_target_since_ns_ = -1;
      }
      break;
  }
  return ModeTransition{.from = mode_, .to = mode_, .cause = ModeCause::kNone};
}

bool FlightModes::pressedIntoContact(const FlightModeInputs& in) const noexcept {
  const double push = in.residual_xy_m_s2.norm();
  if (!in.contact_active || push <= 0.0) {
    return false;
  }
  // The residual is the contact's push, away from the wall: the thrust presses against it.
  const double toward_contact = -in.thrust_axis_world.head<2>().dot(in.residual_xy_m_s2) / push;
  return toward_contact >= std::sin(config_.pinned_tilt_rad) &&
         in.state.rate_rad_s.cwiseAbs().maxCoeff() <= config_.pinned_rate_rad_s;
}

ModeTransition FlightModes::startLever(const FlightModeInputs& in) noexcept {
  const ModeTransition t = enter(FlightMode::kRecovery, ModeCause::kPinned, in.now_ns);
  levering_ = true;
  away_from_wall_ = in.residual_xy_m_s2.normalized();
  return t;
}

ModeTransition FlightModes::stepLever(const FlightModeInputs& in, double in_mode_s) noexcept {
  // The thrust axis's tilt toward the wall, signed: past level it leans away (negative), past 90
  // deg it points down.
  const Eigen::Vector3d& u = in.thrust_axis_world;
  const double toward_wall = std::atan2(-u.head<2>().dot(away_from_wall_), -u.z());
  if (toward_wall <= config_.pinned_release_tilt_rad) {
    return enter(FlightMode::kRecovery, ModeCause::kOffTheWall, in.now_ns);
  }
  if (in_mode_s >= config_.pinned_lever_max_s) {
    return enter(FlightMode::kRecovery, ModeCause::kLeverTimeout, in.now_ns);
  }
  return ModeTransition{.from = mode_, .to = mode_, .cause = ModeCause::kNone};
}

double FlightModes::pinnedFor(const FlightModeInputs& in) noexcept {
  if (!pressedIntoContact(in)) {
    pinned_since_ns_ = -1;
    return 0.0;
  }
  if (pinned_since_ns_ < 0) {
    pinned_since_ns_ = in.now_ns;
  }
  return secondsSince(pinned_since_ns_, in.now_ns);
}

ModeTransition FlightModes::stepCollision(const FlightModeInputs& in, double in_mode_s) noexcept {
  rotated_ = rotated_ || in.state.rate_rad_s.cwiseAbs().maxCoeff() > config_.no_rotation_rate_rad_s;
  thrust_cut_ = thrust_cut_ || rotated_;  // the motors drop to the idle floor from this cycle
  const bool ended = !in.contact_active;
  if (ended || in_mode_s >= config_.collision_max_s) {
    const ModeCause cause = ended ? ModeCause::kContactEnded : ModeCause::kCollisionTimeout;
    // A weak collision goes straight to RECOVERY (paper §3.3: "the second mode does not
    // appear"), and so does a strong one that did not rotate the vehicle: IDLING exists to let a
    // tumble pass, and without one it only costs height.
    const bool idle = in.strong_collision && rotated_;
    return enter(idle ? FlightMode::kIdling : FlightMode::kRecovery, cause, in.now_ns);
  }
  return ModeTransition{.from = mode_, .to = mode_, .cause = ModeCause::kNone};
}

ModeTransition FlightModes::stepIdling(const FlightModeInputs& in, double in_mode_s) noexcept {
  guard_value_ = guard_.value(in.state);
  if (!in.contact_active && guard_value_ <= 0.0) {
    return enter(FlightMode::kRecovery, ModeCause::kGuardHolds, in.now_ns);
  }
  if (!in.contact_active && !guard_.covers(in.state)) {
    return enter(FlightMode::kRecovery, ModeCause::kBeyondGrid, in.now_ns);
  }
  if (in_mode_s >= config_.idling_timeout_s) {
    return enter(FlightMode::kRecovery, ModeCause::kIdlingTimeout, in.now_ns);
  }
  return ModeTransition{.from = mode_, .to = mode_, .cause = ModeCause::kNone};
}

ModeTransition FlightModes::reset(std::int64_t now_ns) noexcept {
  if (mode_ == FlightMode::kNormal) {
    return ModeTransition{};
  }
  guard_value_ = 0.0;
  return enter(FlightMode::kNormal, ModeCause::kReset, now_ns);
}

ModeTransition FlightModes::resume(std::int64_t now_ns) noexcept {
  guard_value_ = 0.0;
  thrust_cut_ = true;  // the ESCs stopped on their timeout while no daemon ran
  return enter(FlightMode::kRecovery, ModeCause::kResumed, now_ns);
}

}  // namespace qrecover::control
