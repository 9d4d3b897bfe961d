// Validation against closed-form sets: the double integrator's reach tube with and
// without a matched disturbance, and the braking avoid set. Each node's inside/outside
// classification may differ from the analytic one only within 1.5 cells of the analytic
// boundary.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <vector>

#include "tests/reach/SetComparison.hpp"
#include "tools/reach/Problems.hpp"
#include "tools/reach/Solver.hpp"

namespace qrecover::reach {
namespace {

// Nodes whose optimal trajectory rides the switching curve x1 = -x2|x2|/(2a) before it reaches
// the target (its final arc there is longer than the target's 0.3 s). Along that curve the time
// to reach, and with it V, is only Hoelder-1/2 continuous: on one side T grows like
// sqrt(distance), so no finite-difference scheme transports values along the curve to
// within a cell, and the error reaches every node fed by it (about 0.14 in x1 at 101 x 101,
// halving with each refinement). The 1.5-cell criterion is checked on all other nodes;
// on the fed ones the solver must still be conservative (never inside where the analytic set
// is not, beyond the 1.5 cells).
bool fedBySwitchingCurve(double x1, double x2, double a) {
  const double t = systems::timeToReachOrigin(x1, x2, a);
  const bool left = x1 < -x2 * std::abs(x2) / (2.0 * a);
  const double switchSpeed = left ? (a * t + x2) / 2.0 : (a * t - x2) / 2.0;
  return switchSpeed / a > 0.3;
}

void checkDoubleIntegrator(double disturbance) {
  auto setup = doubleIntegratorAnalytic<double>(disturbance);
  setup.options.snapshotTimes = {0.5, 1.0, 1.5};
  setup.options.threads = 2;
  const Solution<double> solution = solve(setup.problem, setup.options);
  ASSERT_EQ(solution.snapshots.size(), 3U);
  const double a = 1.0 - disturbance;
  for (std::size_t k = 0; k < 3; ++k) {
    const double t = solution.snapshotTimes[k];
    EXPECT_DOUBLE_EQ(t, setup.options.snapshotTimes[k]);
    const auto analytic = [&](double x1, double x2) {
      return systems::timeToReachOrigin(x1, x2, a) - 0.3 - t;
    };
    const auto notFed =
        test::compareSets(*setup.grid, solution.snapshots[k], analytic, 1.5,
                          [a](double x1, double x2) { return !fedBySwitchingCurve(x1, x2, a); });
    EXPECT_EQ(notFed.farMismatched, 0U)
        << "t = " << t << ": " << notFed.farMismatched << " of " << notFed.mismatched
        << " mismatched nodes farther than 1.5 cells, e.g. " << notFed.firstFar;
    EXPECT_GT(notFed.compared, 300U);
    const auto all = test::compareSets(*setup.grid, solution.snapshots[k], analytic);
    EXPECT_EQ(all.farFalseInside, 0U) << "t = " << t << ": " << all.firstFar;
    // The sets are not trivial: hundreds of nodes inside, and growing.
    EXPECT_GT(all.inside, 400U * (k + 1));
  }
}

TEST(AnalyticSetsTest, DoubleIntegratorTubeMatchesTimeToReach) {
  checkDoubleIntegrator(0.0);
}

TEST(AnalyticSetsTest, DoubleIntegratorWithMatchedDisturbanceUsesReducedAuthority) {
  checkDoubleIntegrator(0.3);
}

// The criterion has teeth: the disturbed problem's tube compared with the undisturbed analytic
// set (authority 1 instead of 0.7) fails it, also away from the switching curve.
TEST(AnalyticSetsTest, WrongAuthorityFailsTheCriterion) {
  auto setup = doubleIntegratorAnalytic<double>(0.3);
  setup.problem.horizon_s = 1.0;
  const Solution<double> solution = solve(setup.problem, setup.options);
  const auto result = test::compareSets(
      *setup.grid, solution.value,
      [](double x1, double x2) { return systems::timeToReachOrigin(x1, x2, 1.0) - 1.3; }, 1.5,
      [](double x1, double x2) { return !fedBySwitchingCurve(x1, x2, 1.0); });
  EXPECT_GT(result.farMismatched, 20U);
}

// The nodes the criterion above leaves out are not left unchecked: there the error carried along
// the switching curve (fedBySwitchingCurve) must shrink as the grid is refined (at first order:
// about the same number of cells at each resolution, half the distance) and stay conservative.
double worstFedDisplacement(std::size_t nodes, std::size_t* farFalseInside) {
  auto setup = doubleIntegratorAnalytic<double>(0.0, nodes);
  setup.options.threads = 2;
  const Solution<double> solution = solve(setup.problem, setup.options);
  const Grid& grid = *setup.grid;
  const auto analytic = [](double x1, double x2) {
    return systems::timeToReachOrigin(x1, x2, 1.0) - 1.8;
  };
  const double step = grid.dx(0) / 4.0;
  const double limit = 0.3;  // [x units]: 15 cells at 101 nodes
  const auto steps = static_cast<int>(limit / step);
  double worst = 0.0;
  for (std::size_t n = 0; n < grid.totalNodes(); ++n) {
    const auto x = grid.point(n);
    const bool inside = analytic(x[0], x[1]) <= 0.0;
    if (!fedBySwitchingCurve(x[0], x[1], 1.0) || inside == (solution.value[n] <= 0.0)) {
      continue;
    }
    *farFalseInside += inside ? 0U : 1U;
    double best = limit;
    for (int a = -steps; a <= steps; ++a) {
      for (int b = -steps; b <= steps; ++b) {
        const double r = std::hypot(a * step, b * step);
        if (r < best && (analytic(x[0] + a * step, x[1] + b * step) <= 0.0) != inside) {
          best = r;
        }
      }
    }
    worst = std::max(worst, best);
  }
  return worst;
}

TEST(AnalyticSetsTest, NodesFedByTheSwitchingCurveConvergeAsTheGridIsRefined) {
  std::size_t falseInside = 0;
  const double coarse = worstFedDisplacement(101, &falseInside);
  const double fine = worstFedDisplacement(201, &falseInside);
  std::printf(
      "double integrator, t = 1.5, nodes fed by the switching curve: worst misclassified node "
      "%.3f from the analytic boundary at 101 x 101 (%.1f cells), %.3f at 201 x 201 (%.1f cells)\n",
      coarse, coarse / 0.02, fine, fine / 0.01);
  EXPECT_GT(coarse, 0.0) << "nothing to converge: the exclusion would not be needed";
  EXPECT_LT(fine, 0.7 * coarse);
  EXPECT_EQ(falseInside, 0U) << "the solver put a node inside that the analytic set has outside";
}

TEST(AnalyticSetsTest, BrakingAvoidSetMatchesOvershootBound) {
  auto setup = braking<double>(1.0, 0.5, 1.0, 161, 321);
  setup.options.threads = 2;
  const Solution<double> solution = solve(setup.problem, setup.options);
  EXPECT_DOUBLE_EQ(solution.time_s, 1.0);
  // {V <= 0} is the unsafe tube, so the analytic "inside" is a negative margin.
  const auto result = test::compareSets(*setup.grid, solution.value, [](double th, double om) {
    return systems::brakingMargin(th, om, 1.0, 0.5, 1.0);
  });
  EXPECT_EQ(result.farMismatched, 0U)
      << result.farMismatched << " of " << result.mismatched
      << " mismatched nodes farther than 1.5 cells, e.g. " << result.firstFar;
  EXPECT_GT(result.inside, 10000U);
  EXPECT_LT(result.inside, setup.grid->totalNodes() - 10000U);
}

// An infinite-horizon avoid set: with the convergence stop the solve ends well before the
// horizon, at the braking set for T -> infinity: |theta + omega |omega|/(2a)| < theta_m.
TEST(AnalyticSetsTest, ConvergenceStopEndsAtTheInfiniteHorizonSet) {
  auto setup = braking<double>(1.0, 0.5, 20.0, 81, 161);
  setup.options.convergenceRate = 1e-6;
  setup.options.threads = 2;
  const Solution<double> solution = solve(setup.problem, setup.options);
  EXPECT_TRUE(solution.converged);
  EXPECT_LT(solution.time_s, 10.0);
  const auto result = test::compareSets(*setup.grid, solution.value, [](double th, double om) {
    return systems::brakingMargin(th, om, 1.0, 0.5, 1e9);
  });
  EXPECT_EQ(result.farMismatched, 0U) << result.firstFar;
}

}  // namespace
}  // namespace qrecover::reach
