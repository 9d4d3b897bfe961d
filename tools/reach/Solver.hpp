#pragma once
// The Hamilton-Jacobi level-set solver: backward reachable sets and tubes, with an optional
// obstacle (reach-avoid), of a Dynamics on a Grid.
//
// Convention. The target is {x : l(x) <= 0}. V(x, t) is the value at horizon t (time to go):
// V(x, 0) = l(x) and
//   V_t = H(x, grad V),  H(x, p) = opt_u opt_d p . f(x, u, d)
// with opt per Roles (capture: min over u, max over d). {V(., t) <= 0} is the set of states
// from which the control can bring the state into the target at time t (reachable set), or at
// some time in [0, t] (tube: V may only decrease, V <- min(V, V_before) after every step),
// whatever the disturbance does. With Roles::avoid() and the unsafe set as target,
// {V(., t) <= 0} is where the disturbance can force the state into it despite the control, and
// {V > 0} is the safe set. An obstacle {o(x) <= 0} is kept out: V <- max(V, -o) after every
// step (reach-avoid).
//
// Numerics: upwind derivatives (FiniteDifferences.hpp), Lax-Friedrichs dissipation
// (ArtificialDissipation.hpp), TVD Runge-Kutta with a CFL step (TimeIntegration.hpp), ghost
// nodes (BoundaryConditions.hpp). Threads work on slabs of the first grid dimension handed out
// dynamically; every node's result is computed by the same operations whatever thread computes
// it, and the only reductions (max of alpha, of the change) are exact, so the result is the
// same bit for bit for any thread count.
#include <array>
#include <cstddef>
#include <vector>

#include "tools/reach/ArtificialDissipation.hpp"
#include "tools/reach/Dynamics.hpp"
#include "tools/reach/FiniteDifferences.hpp"
#include "tools/reach/Grid.hpp"

namespace qrecover::reach {

enum class SetKind {
  kReachableSet,   ///< V(., t): reach the target at time t
  kReachableTube,  ///< min over [0, t]: reach it at some time within t
};

template <class Real>
struct Problem {
  const Grid* grid = nullptr;
  /// bind(grid) is called on it before the solve.
  Dynamics<Real>* dynamics = nullptr;
  Roles roles = Roles::capture();
  SetKind kind = SetKind::kReachableTube;
  /// l(x) at every node in storage order; the target is {l <= 0}.
  std::vector<Real> target;
  /// o(x) at every node, the obstacle is {o <= 0}; empty: no obstacle.
  std::vector<Real> obstacle;
  /// Final time to go t > 0 [s] (an upper bound when the convergence stop is on).
  double horizon_s = 1.0;
};

struct SolverOptions {
  Scheme scheme = Scheme::kWeno5;
  Dissipation dissipation = Dissipation::kGlobal;
  int rungeKuttaOrder = 3;  ///< 1, 2 or 3
  double cfl = 0.75;        ///< (0, 1]
  std::size_t threads = 1;  ///< >= 1; never changes the result
  /// Times (0, horizon] at which to keep a copy of V, ascending; each is hit exactly.
  std::vector<double> snapshotTimes;
  /// > 0: stop early once max |V(t + dt) - V(t)| / dt <= this (infinite-horizon sets, e.g.
  /// the capture set of a tube that stopped growing) [value unit/s]. 0: run to the horizon.
  double convergenceRate = 0.0;
};

template <class Real>
struct Solution {
  std::vector<Real> value;  ///< V at `time_s`, storage order of the grid
  double time_s = 0.0;      ///< time reached [s]
  std::size_t steps = 0;    ///< time steps taken
  bool converged = false;   ///< stopped by convergenceRate
  double cflStep_s = 0.0;   ///< the CFL-limited step [s]
  /// Global Lax-Friedrichs coefficients (max over the grid of alpha_i) [value/state unit].
  std::array<double, kMaxDims> alphaMax{};
  std::vector<double> snapshotTimes;         ///< the snapshot times reached
  std::vector<std::vector<Real>> snapshots;  ///< V at each of them
};

/// Bytes the solve will hold at its peak (value arrays, obstacle, snapshots, thread scratch).
template <class Real>
std::size_t memoryEstimateBytes(const Grid& grid, const SolverOptions& options, bool obstacle);

/// Solves the problem. Throws std::invalid_argument for an inconsistent problem or option.
template <class Real>
Solution<Real> solve(const Problem<Real>& problem, const SolverOptions& options);

extern template std::size_t memoryEstimateBytes<float>(const Grid&, const SolverOptions&, bool);
extern template std::size_t memoryEstimateBytes<double>(const Grid&, const SolverOptions&, bool);
extern template Solution<float> solve<float>(const Problem<float>&, const SolverOptions&);
extern template Solution<double> solve<double>(const Problem<double>&, const SolverOptions&);

}  // namespace qrecover::reach
