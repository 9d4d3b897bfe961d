#pragma once
// The validation and benchmark problems, set up once for the CLI, the tests and the benchmark:
//   double-integrator-ttr   ToolboxLS doubleIntegratorTTR: [-1,1]^2, 101^2, |u| <= 1, disc target
//                           r = 0.2, reach tube to t = 2
//   air3d                   ToolboxLS air3D: 51 x 40 x 50, capture cylinder r = 5, speeds 5,
//                           turn rates 1, evader controls (avoid roles), tube to t = 2.8
//   double-integrator       target {T <= 0.3}, T the analytic time to reach the origin
//   double-integrator-disturbed  the same with |d| <= 0.3
//   braking                 avoid |theta| >= 0.5 with |u| <= 1, T = 1, 161 x 321
//   holonomic               ball target r = 0.2, v = 1, |d| <= 0.25, t = 0.25, 2-D
// All use WENO5, TVD RK3, CFL 0.75, global Lax-Friedrichs unless a caller changes the options.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "tools/reach/Grid.hpp"
#include "tools/reach/Solver.hpp"
#include "tools/reach/systems/Air3d.hpp"
#include "tools/reach/systems/Braking.hpp"
#include "tools/reach/systems/DoubleIntegrator.hpp"
#include "tools/reach/systems/Holonomic.hpp"

namespace qrecover::reach {

/// A problem with the grid and dynamics it points to (kept on the heap, so moving the setup
/// keeps the problem's pointers valid).
template <class Real>
struct ProblemSetup {
  std::string name;
  std::string system;
  std::unique_ptr<Grid> grid;
  std::unique_ptr<Dynamics<Real>> dynamics;
  Problem<Real> problem;
  SolverOptions options;
};

inline constexpr double kPi = 3.14159265358979323846;

namespace detail {

/// The signed Euclidean distance to the boundary of {fn <= 0} at every node of a 2-D grid
/// (negative inside), from boundary points found on a lattice `refine` times finer than the
/// grid (sign changes along lattice edges, linearly interpolated): an implicit surface for a set
/// whose natural function is not Lipschitz (the double integrator's time to reach grows like a
/// square root next to the switching curve, which no finite-difference scheme follows).
template <class Real, class Fn>
std::vector<Real> signedDistance2d(const Grid& grid, Fn&& fn, std::size_t refine = 10) {
  const std::size_t n0 = (grid.nodes(0) - 1) * refine + 1;
  const std::size_t n1 = (grid.nodes(1) - 1) * refine + 1;
  const double h0 = grid.dx(0) / static_cast<double>(refine);
  const double h1 = grid.dx(1) / static_cast<double>(refine);
  const double lo0 = grid.dimension(0).min;
  const double lo1 = grid.dimension(1).min;
  std::vector<double> f(n0 * n1);
  for (std::size_t i = 0; i < n0; ++i) {
    for (std::size_t j = 0; j < n1; ++j) {
      f[i * n1 + j] = fn(lo0 + static_cast<double>(i) * h0, lo1 + static_cast<double>(j) * h1);
    }
  }
  std::vector<std::array<double, 2>> boundary;
  auto crossing = [&](std::size_t a, std::size_t b, double x0, double y0, double dx0, double dy0) {
    const double fa = f[a];
    const double fb = f[b];
    if ((fa <= 0.0) != (fb <= 0.0)) {
      const double s = fa / (fa - fb);
      boundary.push_back({x0 + s * dx0, y0 + s * dy0});
    }
  };
  for (std::size_t i = 0; i < n0; ++i) {
    for (std::size_t j = 0; j < n1; ++j) {
      const double x = lo0 + static_cast<double>(i) * h0;
      const double y = lo1 + static_cast<double>(j) * h1;
      if (i + 1 < n0) {
        crossing(i * n1 + j, (i + 1) * n1 + j, x, y, h0, 0.0);
      }
      if (j + 1 < n1) {
        crossing(i * n1 + j, i * n1 + j + 1, x, y, 0.0, h1);
      }
    }
  }
  std::vector<Real> value(grid.totalNodes());
  for (std::size_t n = 0; n < grid.totalNodes(); ++n) {
    const auto p = grid.point(n);
    double best = std::numeric_limits<double>::infinity();
    for (const auto& b : boundary) {
      const double d0 = p[0] - b[0];
      const double d1 = p[1] - b[1];
      best = std::min(best, d0 * d0 + d1 * d1);
    }
    const double d = std::sqrt(best);
    value[n] = static_cast<Real>(fn(p[0], p[1]) <= 0.0 ? -d : d);
  }
  return value;
}

template <class Real>
ProblemSetup<Real> makeSetup(std::string name, std::string system, std::vector<Dimension> dims,
                             std::unique_ptr<Dynamics<Real>> dynamics) {
  ProblemSetup<Real> setup;
  setup.name = std::move(name);
  setup.system = std::move(system);
  setup.grid = std::make_unique<Grid>(std::move(dims));
  setup.dynamics = std::move(dynamics);
  setup.problem.grid = setup.grid.get();
  setup.problem.dynamics = setup.dynamics.get();
  return setup;
}
}  // namespace detail

/// ToolboxLS doubleIntegratorTTR. `nodes` per dimension (101 as ToolboxLS).
template <class Real>
ProblemSetup<Real> doubleIntegratorTtr(std::size_t nodes = 101) {
  auto setup =
      detail::makeSetup<Real>("double-integrator-ttr", "double_integrator",
                              {{-1.0, 1.0, nodes, false}, {-1.0, 1.0, nodes, false}},
                              std::make_unique<systems::DoubleIntegrator<Real>>(Real(1), Real(0)));
  setup.problem.roles = Roles::capture();
  setup.problem.kind = SetKind::kReachableTube;
  setup.problem.horizon_s = 2.0;
  setup.problem.target =
      setup.grid->template sample<Real>([](const auto& x) { return std::hypot(x[0], x[1]) - 0.2; });
  return setup;
}

/// ToolboxLS air3D: [-6,20] x [-10,10] x [0, 2 pi), 51 x 40 x 50.
template <class Real>
ProblemSetup<Real> air3d(std::size_t nx = 51, std::size_t ny = 40, std::size_t npsi = 50) {
  auto setup = detail::makeSetup<Real>(
      "air3d", "air3d",
      {{-6.0, 20.0, nx, false}, {-10.0, 10.0, ny, false}, {0.0, 2.0 * kPi, npsi, true}},
      std::make_unique<systems::Air3d<Real>>(Real(5), Real(5), Real(1), Real(1)));
  setup.problem.roles = Roles::avoid();
  setup.problem.kind = SetKind::kReachableTube;
  setup.problem.horizon_s = 2.8;
  setup.problem.target =
      setup.grid->template sample<Real>([](const auto& x) { return std::hypot(x[0], x[1]) - 5.0; });
  return setup;
}

/// The double integrator with target {T <= 0.3} (T: timeToReachOrigin with a - b), tube to 1.5;
/// l is the signed distance to the target (signedDistance2d), the tube is then {T <= 0.3 + t}.
template <class Real>
ProblemSetup<Real> doubleIntegratorAnalytic(double disturbance_bound, std::size_t nodes = 101) {
  const double effective = 1.0 - disturbance_bound;
  auto setup = detail::makeSetup<Real>(
      disturbance_bound > 0.0 ? "double-integrator-disturbed" : "double-integrator",
      "double_integrator", {{-1.0, 1.0, nodes, false}, {-1.0, 1.0, nodes, false}},
      std::make_unique<systems::DoubleIntegrator<Real>>(Real(1),
                                                        static_cast<Real>(disturbance_bound)));
  setup.problem.roles = Roles::capture();
  setup.problem.kind = SetKind::kReachableTube;
  setup.problem.horizon_s = 1.5;
  setup.problem.target =
      detail::signedDistance2d<Real>(*setup.grid, [effective](double x1, double x2) {
        return systems::timeToReachOrigin(x1, x2, effective) - 0.3;
      });
  return setup;
}

/// Braking avoid set: unsafe {|theta| >= theta_m}, |u| <= a, horizon T; theta in [-1, 1],
/// omega in [-2, 2] (161 x 321: 0.0125 rad and 0.0125 rad/s per cell).
template <class Real>
ProblemSetup<Real> braking(double a = 1.0, double theta_m = 0.5, double horizon = 1.0,
                           std::size_t ntheta = 161, std::size_t nomega = 321) {
  auto setup = detail::makeSetup<Real>(
      "braking", "braking", {{-1.0, 1.0, ntheta, false}, {-2.0, 2.0, nomega, false}},
      std::make_unique<systems::Braking<Real>>(static_cast<Real>(a), Real(0)));
  setup.problem.roles = Roles::avoid();
  setup.problem.kind = SetKind::kReachableTube;
  setup.problem.horizon_s = horizon;
  setup.problem.target = setup.grid->template sample<Real>(
      [theta_m](const auto& x) { return theta_m - std::abs(x[0]); });
  return setup;
}

/// Holonomic 2-D point, ball target radius 0.2, v = 1, |d| <= 0.25, reachable set at t = 0.25;
/// exact V = max(|x| - 0.75 t, 0) - 0.2 (smooth for |x| > 0.75 t).
template <class Real>
ProblemSetup<Real> holonomic(std::size_t nodes = 101) {
  auto setup = detail::makeSetup<Real>(
      "holonomic", "holonomic", {{-1.0, 1.0, nodes, false}, {-1.0, 1.0, nodes, false}},
      std::make_unique<systems::Holonomic<Real, 2>>(Real(1), Real(0.25)));
  setup.problem.roles = Roles::capture();
  setup.problem.kind = SetKind::kReachableSet;
  setup.problem.horizon_s = 0.25;
  setup.problem.target =
      setup.grid->template sample<Real>([](const auto& x) { return std::hypot(x[0], x[1]) - 0.2; });
  return setup;
}

/// The problem of that name (the list at the top). Throws std::invalid_argument.
template <class Real>
ProblemSetup<Real> problemByName(const std::string& name) {
  if (name == "double-integrator-ttr") {
    return doubleIntegratorTtr<Real>();
  }
  if (name == "air3d") {
    return air3d<Real>();
  }
  if (name == "double-integrator") {
    return doubleIntegratorAnalytic<Real>(0.0);
  }
  if (name == "double-integrator-disturbed") {
    return doubleIntegratorAnalytic<Real>(0.3);
  }
  if (name == "braking") {
    return braking<Real>();
  }
  if (name == "holonomic") {
    return holonomic<Real>();
  }
  throw std::invalid_argument("unknown problem '" + name + "'");
}

inline const char* const kProblemNames[] = {
    "double-integrator-ttr",       "air3d",   "double-integrator",
    "double-integrator-disturbed", "braking", "holonomic"};

}  // namespace qrecover::reach
