// Solver behaviour beyond the validation sets: tube vs set, obstacles, roles, snapshots,
// input validation, memory estimate.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "tools/reach/Problems.hpp"
#include "tools/reach/Solver.hpp"

namespace qrecover::reach {
namespace {

TEST(SolverTest, TubeNeverIncreasesAndContainsTheSet) {
  auto tube = doubleIntegratorTtr<double>(41);
  tube.problem.horizon_s = 0.8;
  auto set = doubleIntegratorTtr<double>(41);
  set.problem.horizon_s = 0.8;
  set.problem.kind = SetKind::kReachableSet;
  const auto vt = solve(tube.problem, tube.options).value;
  const auto vs = solve(set.problem, set.options).value;
  std::size_t setOnly = 0;
  for (std::size_t n = 0; n < vt.size(); ++n) {
    EXPECT_LE(vt[n], tube.problem.target[n]);
    // Whatever reaches the target at t = 0.8 has reached it by then.
    if (vs[n] <= 0.0) {
      EXPECT_LE(vt[n], 0.0);
    }
    setOnly += (vs[n] > 0.0 && vt[n] <= 0.0) ? 1U : 0U;
  }
  // Slow states can wait inside the disc, so for this problem the two sets nearly agree.
  EXPECT_LT(setOnly, vt.size() / 20U);
}

TEST(SolverTest, ObstacleNodesStayOutOfTheReachAvoidSet) {
  auto setup = doubleIntegratorTtr<double>(61);
  setup.problem.horizon_s = 1.0;
  // A wall at x1 in [-0.5, -0.4] for all x2.
  setup.problem.obstacle = setup.grid->template sample<double>(
      [](const auto& x) { return std::abs(x[0] + 0.45) - 0.05; });
  const auto value = solve(setup.problem, setup.options).value;
  auto free = doubleIntegratorTtr<double>(61);
  free.problem.horizon_s = 1.0;
  const auto unconstrained = solve(free.problem, free.options).value;
  std::size_t lost = 0;
  for (std::size_t n = 0; n < value.size(); ++n) {
    const auto x = setup.grid->point(n);
    if (std::abs(x[0] + 0.45) <= 0.05) {
      EXPECT_GT(value[n], 0.0) << x[0] << " " << x[1];
    }
    if (value[n] <= 0.0) {
      EXPECT_LE(unconstrained[n], 0.0);  // avoiding the wall never helps reaching the disc
    }
    lost += (unconstrained[n] <= 0.0 && value[n] > 0.0) ? 1U : 0U;
  }
  EXPECT_GT(lost, 20U);  // states behind the wall that needed to cross it
}

TEST(SolverTest, AvoidRolesShrinkWhatCaptureRolesGrow) {
  auto capture = doubleIntegratorTtr<double>(41);
  capture.problem.horizon_s = 0.5;
  auto avoid = doubleIntegratorTtr<double>(41);
  avoid.problem.horizon_s = 0.5;
  avoid.problem.roles = Roles::avoid();
  const auto vc = solve(capture.problem, capture.options).value;
  const auto va = solve(avoid.problem, avoid.options).value;
  std::size_t inCapture = 0, inAvoid = 0;
  for (std::size_t n = 0; n < vc.size(); ++n) {
    inCapture += vc[n] <= 0.0 ? 1U : 0U;
    inAvoid += va[n] <= 0.0 ? 1U : 0U;
  }
  // Avoid: only states the disc reaches whatever the control does (drifting in).
  EXPECT_GT(inCapture, inAvoid + 50U);
}

TEST(SolverTest, SnapshotsLandExactlyOnTheirTimes) {
  auto setup = doubleIntegratorTtr<float>(41);
  setup.options.snapshotTimes = {0.1, 0.333, 2.0};
  const auto solution = solve(setup.problem, setup.options);
  ASSERT_EQ(solution.snapshotTimes.size(), 3U);
  EXPECT_DOUBLE_EQ(solution.snapshotTimes[0], 0.1);
  EXPECT_DOUBLE_EQ(solution.snapshotTimes[1], 0.333);
  EXPECT_DOUBLE_EQ(solution.time_s, 2.0);
  EXPECT_EQ(solution.snapshots[2], solution.value);
  EXPECT_GT(solution.steps, static_cast<std::size_t>(2.0 / solution.cflStep_s));
}

TEST(SolverTest, CflStepFollowsTheDissipationBounds) {
  auto setup = air3d<float>();
  setup.problem.horizon_s = 0.01;
  const auto solution = solve(setup.problem, setup.options);
  // alpha = (ve + vp + w max|y|, vp max|sin psi| + w max|x|, 2 w) over the air3D grid; the
  // heading nodes k 2 pi/50 miss sin = 1 (closest: k = 12).
  const double alphaY = 5.0 * std::sin(2.0 * kPi * 12.0 / 50.0) + 20.0;
  EXPECT_NEAR(solution.alphaMax[0], 20.0, 1e-4);
  EXPECT_NEAR(solution.alphaMax[1], alphaY, 1e-4);
  EXPECT_NEAR(solution.alphaMax[2], 2.0, 1e-6);
  const double inverse = 20.0 / (26.0 / 50.0) + alphaY / (20.0 / 39.0) + 2.0 / (2.0 * kPi / 50.0);
  EXPECT_NEAR(solution.cflStep_s, 0.75 / inverse, 1e-8);
}

TEST(SolverTest, RejectsInconsistentProblems) {
  auto setup = doubleIntegratorTtr<double>(21);
  SolverOptions options;
  auto bad = setup.problem;
  bad.target.pop_back();
  EXPECT_THROW(solve(bad, options), std::invalid_argument);
  bad = setup.problem;
  bad.horizon_s = 0.0;
  EXPECT_THROW(solve(bad, options), std::invalid_argument);
  options.rungeKuttaOrder = 4;
  EXPECT_THROW(solve(setup.problem, options), std::invalid_argument);
  options = {};
  options.cfl = 1.5;
  EXPECT_THROW(solve(setup.problem, options), std::invalid_argument);
  auto air = air3d<double>(11, 9, 10);
  air.problem.dynamics = setup.dynamics.get();  // 2 states on a 3-D grid
  EXPECT_THROW(solve(air.problem, options), std::invalid_argument);
}

TEST(SolverTest, MemoryEstimateCountsValueArrays) {
  const Grid grid({{0.0, 1.0, 100, false}, {0.0, 1.0, 100, false}});
  SolverOptions options;
  const std::size_t rk3 = memoryEstimateBytes<float>(grid, options, false);
  EXPECT_GE(rk3, 4U * 10000U * sizeof(float));
  EXPECT_GT(memoryEstimateBytes<double>(grid, options, true), 2U * rk3);
  options.rungeKuttaOrder = 1;
  EXPECT_LT(memoryEstimateBytes<float>(grid, options, false), rk3);
}

}  // namespace
}  // namespace qrecover::reach
