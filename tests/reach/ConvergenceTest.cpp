// Observed order of convergence on a smooth problem: the holonomic point x' = v u + d,
// |u| <= 1, |d| <= 0.25, from the ball |x| <= 0.2: V = |x| - 0.2 - 0.75 t exactly, smooth away
// from the origin's kink (which opens into the flat region |x| < 0.75 t). Errors are measured
// on the annulus 0.35 <= |x| <= 0.8, away from the kink and from the grid boundary.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>

#include "tools/reach/Problems.hpp"
#include "tools/reach/Solver.hpp"

namespace qrecover::reach {
namespace {

struct Errors {
  double mean = 0.0;
  double max = 0.0;
};

Errors holonomicError(std::size_t nodes, Scheme scheme, int rk) {
  auto setup = holonomic<double>(nodes);
  setup.options.scheme = scheme;
  setup.options.rungeKuttaOrder = rk;
  setup.options.cfl = 0.5;
  setup.options.threads = 2;
  const Solution<double> solution = solve(setup.problem, setup.options);
  const double t = solution.time_s;
  Errors e;
  std::size_t count = 0;
  for (std::size_t n = 0; n < setup.grid->totalNodes(); ++n) {
    const auto x = setup.grid->point(n);
    const double r = std::hypot(x[0], x[1]);
    if (r < 0.35 || r > 0.8) {
      continue;
    }
    const double error = std::abs(solution.value[n] - (r - 0.2 - 0.75 * t));
    e.mean += error;
    e.max = std::max(e.max, error);
    ++count;
  }
  e.mean /= static_cast<double>(count);
  return e;
}

TEST(ConvergenceTest, Weno5WithRk3IsAtLeastSecondOrder) {
  const Errors coarse = holonomicError(41, Scheme::kWeno5, 3);
  const Errors medium = holonomicError(81, Scheme::kWeno5, 3);
  const Errors fine = holonomicError(161, Scheme::kWeno5, 3);
  const double order1 = std::log2(coarse.mean / medium.mean);
  const double order2 = std::log2(medium.mean / fine.mean);
  RecordProperty("order_41_81", std::to_string(order1));
  RecordProperty("order_81_161", std::to_string(order2));
  EXPECT_GE(order1, 2.0) << coarse.mean << " " << medium.mean;
  EXPECT_GE(order2, 2.0) << medium.mean << " " << fine.mean;
  EXPECT_GE(std::log2(medium.max / fine.max), 2.0) << medium.max << " " << fine.max;
  EXPECT_LT(fine.max, 1e-4);
}

TEST(ConvergenceTest, FirstOrderSchemeIsFirstOrder) {
  const Errors coarse = holonomicError(41, Scheme::kUpwindFirst, 1);
  const Errors medium = holonomicError(81, Scheme::kUpwindFirst, 1);
  const Errors fine = holonomicError(161, Scheme::kUpwindFirst, 1);
  const double order1 = std::log2(coarse.mean / medium.mean);
  const double order2 = std::log2(medium.mean / fine.mean);
  EXPECT_NEAR(order1, 1.0, 0.35);
  EXPECT_NEAR(order2, 1.0, 0.35);
}

}  // namespace
}  // namespace qrecover::reach
