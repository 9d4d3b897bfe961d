// The upwind derivative kernels: exactness and order on smooth data, ENO/WENO behaviour at a
// kink, and bit-for-bit agreement of the instruction-set builds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <random>
#include <vector>

#include "tools/reach/BoundaryConditions.hpp"
#include "tools/reach/FiniteDifferences.hpp"
#include "tools/reach/StageKernel.hpp"

namespace qrecover::reach {
namespace {

// Left and right derivatives of f sampled at x_j = j h (j = -3 .. n+2) for nodes 0..n-1.
struct Line {
  std::vector<double> values, left, right, centre;
};

template <class F>
Line derivatives(Scheme scheme, F f, double h, std::size_t n) {
  Line line;
  line.values.resize(n + 2 * kGhost + 8);
  for (std::size_t k = 0; k < line.values.size(); ++k) {
    line.values[k] = f((static_cast<double>(k) - 3.0) * h);
  }
  line.left.resize(n);
  line.right.resize(n);
  line.centre.resize(n);
  StencilRows<double> v;
  for (std::size_t k = 0; k < v.size(); ++k) {
    v[k] = line.values.data() + k;
  }
  upwindDerivatives(scheme, v, n, 1.0 / h, line.left.data(), line.right.data(), line.centre.data());
  return line;
}

TEST(KernelTest, FirstOrderIsExactForLinearData) {
  const auto line = derivatives(
      Scheme::kUpwindFirst, [](double x) { return 3.0 * x - 1.0; }, 0.1, 16);
  for (std::size_t j = 0; j < 16; ++j) {
    EXPECT_NEAR(line.left[j], 3.0, 1e-12);
    EXPECT_NEAR(line.right[j], 3.0, 1e-12);
    EXPECT_NEAR(line.centre[j], 3.0, 1e-12);
  }
}

TEST(KernelTest, Eno2IsExactForQuadraticData) {
  const auto line = derivatives(
      Scheme::kEno2, [](double x) { return x * x; }, 0.1, 16);
  for (std::size_t j = 0; j < 16; ++j) {
    const double x = static_cast<double>(j) * 0.1;
    EXPECT_NEAR(line.left[j], 2.0 * x, 1e-12);
    EXPECT_NEAR(line.right[j], 2.0 * x, 1e-12);
  }
}

// Max error over the same interval [0, 1.28) whatever h.
double maxError(Scheme scheme, double h) {
  const auto n = static_cast<std::size_t>(std::lround(1.28 / h));
  const auto line = derivatives(
      scheme, [](double x) { return std::sin(x + 0.3); }, h, n);
  double worst = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    const double exact = std::cos(static_cast<double>(j) * h + 0.3);
    worst = std::max({worst, std::abs(line.left[j] - exact), std::abs(line.right[j] - exact)});
  }
  return worst;
}

// Observed orders on a smooth function as h halves: about 1, 2 and 5.
TEST(KernelTest, OrdersOfAccuracyOnSmoothData) {
  const auto order = [](Scheme s) { return std::log2(maxError(s, 0.04) / maxError(s, 0.02)); };
  EXPECT_NEAR(order(Scheme::kUpwindFirst), 1.0, 0.15);
  EXPECT_NEAR(order(Scheme::kEno2), 2.0, 0.25);
  EXPECT_GT(order(Scheme::kWeno5), 4.5);
}

// At a kink |x| the one-sided derivatives keep the two slopes apart: WENO5 picks the smooth
// stencils, so the left derivative right of the kink is +1 within a small error.
TEST(KernelTest, WenoKeepsOneSidedSlopesAtAKink) {
  const auto line = derivatives(
      Scheme::kWeno5, [](double x) { return std::abs(x - 0.8); }, 0.1, 16);
  EXPECT_NEAR(line.left[2], -1.0, 1e-6);  // x = 0.2, far left of the kink
  EXPECT_NEAR(line.right[8], 1.0, 1e-2);  // x = 0.8: right derivative sees +1
  EXPECT_NEAR(line.left[8], -1.0, 1e-2);  // and the left one -1
  EXPECT_NEAR(line.right[12], 1.0, 1e-6);
}

TEST(KernelTest, ExtrapolationMovesAwayFromZero) {
  const double edge[3] = {0.5, -0.5, 0.0};
  const double inner[3] = {0.7, -0.2, 1.0};  // slopes toward zero, away, and a zero edge
  double ghost[3];
  extrapolateAwayFromZero(edge, inner, 2, 3, ghost);
  EXPECT_DOUBLE_EQ(ghost[0], 0.9);   // 0.5 + 2 * 0.2: increasing although the data decrease
  EXPECT_DOUBLE_EQ(ghost[1], -1.1);  // -0.5 - 2 * 0.3
  EXPECT_DOUBLE_EQ(ghost[2], 0.0);
  EXPECT_EQ(wrapIndex(0, -1, 50), 49U);
  EXPECT_EQ(wrapIndex(49, 3, 50), 2U);
}

template <class Real>
void checkBuildsAgree() {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const std::size_t n = 203;  // not a multiple of any vector width: the remainders run too
  std::vector<Real> values(n + 2 * kGhost);
  for (auto& v : values) {
    // Mixed scales, zeros and repeated values: every branch of the kernels.
    const double u = uniform(random);
    v = static_cast<Real>(u > 0.8 ? 0.0 : u * std::pow(10.0, 3.0 * uniform(random)));
  }
  StencilRows<Real> rows;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    rows[k] = values.data() + k;
  }
  for (const Scheme scheme : {Scheme::kUpwindFirst, Scheme::kEno2, Scheme::kWeno5}) {
    std::vector<Real> reference(3 * n);
    upwindDerivativesFor(Isa::kBaseline, scheme, rows, n, Real(37), reference.data(),
                         reference.data() + n, reference.data() + 2 * n);
    for (const Isa isa : {Isa::kAvx2, Isa::kAvx512}) {
      if (!isaAvailable(isa)) {
        continue;  // nothing to compare on this CPU; the baseline build is what runs
      }
      std::vector<Real> other(3 * n);
      upwindDerivativesFor(isa, scheme, rows, n, Real(37), other.data(), other.data() + n,
                           other.data() + 2 * n);
      EXPECT_EQ(std::memcmp(reference.data(), other.data(), reference.size() * sizeof(Real)), 0)
          << "scheme " << static_cast<int>(scheme) << " isa " << static_cast<int>(isa);
    }
  }
}

template <class Real>
void checkStageBuildsAgree() {
  std::mt19937 random(11);
  std::uniform_real_distribution<double> uniform(-2.0, 2.0);
  const std::size_t n = 203;
  const std::size_t run = 208;
  std::vector<Real> data(12 * run);
  for (auto& v : data) {
    v = static_cast<Real>(uniform(random));
  }
  StageRow<Real> row;
  row.length = n;
  row.runLength = run;
  row.dims = 3;
  row.hamiltonian = data.data();
  for (std::size_t d = 0; d < 3; ++d) {
    row.left[d] = data.data() + (1 + d) * run;
    row.right[d] = data.data() + (4 + d) * run;
    row.alpha[d] = data.data() + (7 + d) * run;
  }
  row.previousWeight = Real(0.75);
  row.eulerWeight = Real(0.25);
  row.dt = Real(0.0123);
  row.x0 = data.data() + 10 * run;
  row.x = data.data() + 11 * run;
  row.tube = true;
  row.obstacle = data.data() + 2 * run;
  std::vector<Real> rate(run), reference(n), other(n);
  row.rate = rate.data();
  row.y = reference.data();
  laxFriedrichsStageFor(Isa::kBaseline, row);
  for (const Isa isa : {Isa::kAvx2, Isa::kAvx512}) {
    if (!isaAvailable(isa)) {
      continue;
    }
    row.y = other.data();
    laxFriedrichsStageFor(isa, row);
    EXPECT_EQ(std::memcmp(reference.data(), other.data(), n * sizeof(Real)), 0)
        << "isa " << static_cast<int>(isa);
  }
}

TEST(KernelTest, StageBuildsAgreeBitForBit) {
  checkStageBuildsAgree<float>();
  checkStageBuildsAgree<double>();
}

TEST(KernelTest, InstructionSetBuildsAgreeBitForBitFloat) {
  checkBuildsAgree<float>();
}
TEST(KernelTest, InstructionSetBuildsAgreeBitForBitDouble) {
  checkBuildsAgree<double>();
}

// The machine this project's tables and benchmarks are made on has both AVX builds; if a CPU
// lacks them the baseline runs and the comparison above has nothing to compare.
TEST(KernelTest, BaselineIsAlwaysAvailable) {
  EXPECT_TRUE(isaAvailable(Isa::kBaseline));
}

TEST(KernelTest, StageAppliesTubeAndObstacle) {
  const std::size_t n = 4;
  const double ham[8] = {-1.0, -1.0, 1.0, 1.0};
  const double zero[8] = {};
  const double x0[4] = {0.0, 0.0, 0.0, 0.0};
  const double obstacle[4] = {1.0, -0.5, 1.0, -0.5};  // nodes 1 and 3 inside the obstacle
  double rate[8];
  double y[4];
  StageRow<double> row;
  row.length = n;
  row.runLength = 8;
  row.dims = 1;
  row.hamiltonian = ham;
  row.left[0] = zero;
  row.right[0] = zero;
  row.alpha[0] = zero;
  row.rate = rate;
  row.dt = 0.1;
  row.x0 = x0;
  row.x = x0;
  row.y = y;
  row.tube = true;
  row.obstacle = obstacle;
  laxFriedrichsStage(row);
  EXPECT_DOUBLE_EQ(y[0], -0.1);  // decreases
  EXPECT_DOUBLE_EQ(y[1], 0.5);   // kept out: max(-0.1, 0.5)
  EXPECT_DOUBLE_EQ(y[2], 0.0);   // would increase: the tube keeps the minimum
  EXPECT_DOUBLE_EQ(y[3], 0.5);
}

}  // namespace
}  // namespace qrecover::reach
