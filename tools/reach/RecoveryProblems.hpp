#pragma once
// The quadrotor's per-axis sets (docs/REACHABILITY.md), from the model the config defines
// (control::RecoveryAxisModel, converted by the CLI):
//   recoveryCapture  the recovery capture set: states from which the recovery controller brings
//                    one tilt axis into the recovery target set (|theta| <= target_tilt,
//                    |omega| <= target_rate) within horizon - coast, whatever the disturbance
//                    does (RecoveryAxis, capture roles, reach tube);
//   idlingReach      the paper's idling target set (|theta| = 110 +- 20 deg, rate 180 +- 85
//                    deg/s toward level) and the states that coast into it (motors equal: no
//                    torque but the disturbance) within the idling timeout.
// guardFromCapture turns the capture set into the guard table: the set seen after a coast of
// the motor lag (the first torque rise from equal thrusts takes about one time constant, in
// which the vehicle keeps turning at its rate): G(theta, omega) = V(theta + coast omega, omega).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tools/reach/Problems.hpp"
#include "tools/reach/systems/DoubleIntegrator.hpp"
#include "tools/reach/systems/RecoveryAxis.hpp"

namespace qrecover::reach {

struct RecoveryGrid {
  std::size_t tilt_nodes = 180;   ///< over [-pi, pi), periodic
  std::size_t rate_nodes = 241;   ///< over [-rate_max, rate_max]
  double rate_max_rad_s = 17.45;  ///< [rad/s]
};

struct RecoveryTarget {
  double tilt_rad = 3.0 * kPi / 180.0;
  double rate_rad_s = 15.0 * kPi / 180.0;
};

/// The paper's idling target set (§3.3) for a positive tilt; mirrored for a negative one.
struct IdlingTarget {
  double tilt_center_rad = 110.0 * kPi / 180.0;
  double tilt_half_rad = 20.0 * kPi / 180.0;
  double rate_center_rad_s = -180.0 * kPi / 180.0;  ///< toward level
  double rate_half_rad_s = 85.0 * kPi / 180.0;
};

inline std::vector<Dimension> recoveryDimensions(const RecoveryGrid& g) {
  return {{-kPi, kPi, g.tilt_nodes, true},
          {-g.rate_max_rad_s, g.rate_max_rad_s, g.rate_nodes, false}};
}

/// l of the recovery target: the box in units of its half widths, minus 1 (<= 0 inside).
inline double recoveryTargetLevel(double tilt, double rate, const RecoveryTarget& t) {
  return std::max(std::abs(tilt) / t.tilt_rad, std::abs(rate) / t.rate_rad_s) - 1.0;
}

/// l of the idling target, both signs of the tilt (<= 0 inside).
inline double idlingTargetLevel(double tilt, double rate, const IdlingTarget& t) {
  const double sign = tilt >= 0.0 ? 1.0 : -1.0;
  return std::max(std::abs(std::abs(tilt) - t.tilt_center_rad) / t.tilt_half_rad,
                  std::abs(sign * rate - t.rate_center_rad_s) / t.rate_half_rad_s) -
         1.0;
}

namespace detail {
/// A capture tube on the tilt-rate grid with target {level(theta, omega) <= 0}.
template <class Real, class Level>
ProblemSetup<Real> tiltRateTube(std::string name, std::string system, const RecoveryGrid& grid,
                                std::unique_ptr<Dynamics<Real>> dynamics, double horizon_s,
                                Level level) {
  auto setup = makeSetup<Real>(std::move(name), std::move(system), recoveryDimensions(grid),
                               std::move(dynamics));
  setup.problem.roles = Roles::capture();
  setup.problem.kind = SetKind::kReachableTube;
  setup.problem.horizon_s = horizon_s;
  setup.problem.target =
      setup.grid->template sample<Real>([&level](const auto& x) { return level(x[0], x[1]); });
  return setup;
}
}  // namespace detail

template <class Real>
ProblemSetup<Real> recoveryCapture(const systems::RecoveryAxisParams& axis,
                                   const RecoveryGrid& grid, const RecoveryTarget& target,
                                   double horizon_s) {
  return detail::tiltRateTube<Real>(
      "recovery_capture", "recovery_axis", grid,
      std::make_unique<systems::RecoveryAxis<Real>>(axis), horizon_s,
      [&target](double tilt, double rate) { return recoveryTargetLevel(tilt, rate, target); });
}

/// IDLING: theta' = omega, omega' = d, |d| <= disturbance_accel (the controller is off, the
/// motors equal); the tube of states that surely reach the idling target within horizon_s.
template <class Real>
ProblemSetup<Real> idlingReach(double disturbance_accel_rad_s2, const RecoveryGrid& grid,
                               const IdlingTarget& target, double horizon_s) {
  return detail::tiltRateTube<Real>("idling_reach", "free_rotation", grid,
                                    std::make_unique<systems::DoubleIntegrator<Real>>(
                                        Real(0), static_cast<Real>(disturbance_accel_rad_s2)),
                                    horizon_s, [&target](double tilt, double rate) {
                                      return idlingTargetLevel(tilt, rate, target);
                                    });
}

/// G(theta_i, omega_j) = V(theta_i + coast omega_j, omega_j), linear in the periodic tilt.
template <class Real>
std::vector<Real> guardFromCapture(const Grid& grid, const std::vector<Real>& value,
                                   double coast_s) {
  const std::size_t nt = grid.nodes(0);
  const std::size_t nr = grid.nodes(1);
  const double dt = grid.dx(0);
  const double n = static_cast<double>(nt);
  std::vector<Real> out(value.size());
  for (std::size_t i = 0; i < nt; ++i) {
    for (std::size_t j = 0; j < nr; ++j) {
      const double rate = grid.dimension(1).min + static_cast<double>(j) * grid.dx(1);
      double u = static_cast<double>(i) + coast_s * rate / dt;
      u -= n * std::floor(u / n);
      auto i0 = static_cast<std::size_t>(u);
      if (i0 >= nt) {
        i0 = 0;
        u = 0.0;
      }
      const std::size_t i1 = i0 + 1 == nt ? 0 : i0 + 1;
      const double f = u - static_cast<double>(i0);
      const double a = static_cast<double>(value[i0 * nr + j]);
      const double b = static_cast<double>(value[i1 * nr + j]);
      out[i * nr + j] = static_cast<Real>(a + f * (b - a));
    }
  }
  return out;
}

}  // namespace qrecover::reach
