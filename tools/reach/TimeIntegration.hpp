#pragma once
// Total-variation-diminishing Runge-Kutta schemes of order 1 to 3 (Shu and Osher 1988; ToolboxLS
// odeCFL1-3, hj_reachability time_integration.py) as convex combinations of Euler steps: stage
// s computes  u_s = a_s u_0 + b_s (u_{s-1} + dt L(u_{s-1})),  the last stage is the new value.
// The step is dt = CFL / max_x sum_i alpha_i(x)/dx_i (CflStep), shortened to land exactly on
// every requested output time.
#include <array>
#include <cstddef>
#include <stdexcept>

namespace qrecover::reach {

struct RungeKuttaStage {
  double previousWeight;  ///< a_s: weight of the value at the start of the step
  double eulerWeight;     ///< b_s: weight of the Euler step from the previous stage
};

struct TvdRungeKutta {
  std::size_t stages = 0;
  std::array<RungeKuttaStage, 3> stage{};
};

/// The TVD RK scheme of order 1, 2 or 3. Throws std::invalid_argument otherwise.
inline TvdRungeKutta tvdRungeKutta(int order) {
  switch (order) {
    case 1:
      return {1, {{{0.0, 1.0}}}};
    case 2:
      return {2, {{{0.0, 1.0}, {0.5, 0.5}}}};
    case 3:
      return {3, {{{0.0, 1.0}, {0.75, 0.25}, {1.0 / 3.0, 2.0 / 3.0}}}};
    default:
      throw std::invalid_argument("time integration: TVD Runge-Kutta order 1, 2 or 3");
  }
}

}  // namespace qrecover::reach
