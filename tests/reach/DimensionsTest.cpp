// Grids of 1, 3 and 4 dimensions and periodic first dimensions, beyond the 2-D and air3D cases.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <vector>

#include "tools/reach/Solver.hpp"
#include "tools/reach/systems/Holonomic.hpp"

namespace qrecover::reach {
namespace {

template <std::size_t N>
std::vector<double> ballError(std::size_t nodes, double& maxError) {
  std::vector<Dimension> dims(N, Dimension{-1.0, 1.0, nodes, false});
  const Grid grid(dims);
  systems::Holonomic<double, N> dynamics(1.0, 0.25);
  Problem<double> problem;
  problem.grid = &grid;
  problem.dynamics = &dynamics;
  problem.kind = SetKind::kReachableSet;
  problem.horizon_s = 0.2;
  const auto radius = [](const std::array<double, kMaxDims>& x) {
    double r2 = 0.0;
    for (std::size_t d = 0; d < N; ++d) {
      r2 += x[d] * x[d];
    }
    return std::sqrt(r2);
  };
  problem.target = grid.sample<double>([&](const auto& x) { return radius(x) - 0.2; });
  SolverOptions options;
  options.threads = 2;
  const auto solution = solve(problem, options);
  maxError = 0.0;
  for (std::size_t n = 0; n < grid.totalNodes(); ++n) {
    const double r = radius(grid.point(n));
    if (r > 0.35 && r < 0.7) {
      maxError = std::max(maxError, std::abs(solution.value[n] - (r - 0.2 - 0.75 * 0.2)));
    }
  }
  return solution.value;
}

TEST(DimensionsTest, OneDimensionalBallGrowsAtTheNetSpeed) {
  double error = 0.0;
  ballError<1>(201, error);
  EXPECT_LT(error, 1e-6);
}

TEST(DimensionsTest, ThreeDimensionalBall) {
  double error = 0.0;
  ballError<3>(41, error);
  EXPECT_LT(error, 2e-3);
}

TEST(DimensionsTest, FourDimensionalBall) {
  double error = 0.0;
  ballError<4>(21, error);
  EXPECT_LT(error, 1e-2);
}

// On a grid periodic in both dimensions (a torus) a system that does not depend on x gives
// the same numbers for a target moved by whole cells, only moved: every node sees the same
// values through the wrap, the first (slab) dimension included.
TEST(DimensionsTest, PeriodicWrapInTheFirstAndLastDimensionIsExact) {
  const std::size_t n0 = 40, n1 = 36;
  const Grid grid({{-1.0, 1.0, n0, true}, {-1.0, 1.0, n1, true}});
  systems::Holonomic<double, 2> dynamics(1.0, 0.0);
  const auto solveFrom = [&](std::size_t c0, std::size_t c1) {
    Problem<double> problem;
    problem.grid = &grid;
    problem.dynamics = &dynamics;
    problem.horizon_s = 0.3;
    problem.target.resize(grid.totalNodes());
    for (std::size_t i = 0; i < n0; ++i) {
      for (std::size_t j = 0; j < n1; ++j) {
        // Wrapped index distance to the centre: the same numbers wherever the centre is.
        const auto wrap = [](std::size_t a, std::size_t c, std::size_t n) {
          const std::size_t d = a >= c ? a - c : c - a;
          return static_cast<double>(std::min(d, n - d));
        };
        const double d0 = wrap(i, c0, n0) * grid.dx(0);
        const double d1 = wrap(j, c1, n1) * grid.dx(1);
        problem.target[i * n1 + j] = std::hypot(d0, d1) - 0.3;
      }
    }
    SolverOptions options;
    options.threads = 3;
    return solve(problem, options).value;
  };
  const auto a = solveFrom(3, 2);
  const auto b = solveFrom(3 + 31, 2 + 29);  // the target straddles both wraps
  std::size_t inside = 0;
  for (std::size_t i = 0; i < n0; ++i) {
    for (std::size_t j = 0; j < n1; ++j) {
      const double va = a[i * n1 + j];
      const double vb = b[((i + 31) % n0) * n1 + (j + 29) % n1];
      ASSERT_EQ(va, vb) << i << " " << j;
      inside += va <= 0.0 ? 1U : 0U;
    }
  }
  EXPECT_GT(inside, 100U);
}

}  // namespace
}  // namespace qrecover::reach
