// The per-point dynamics interface: f, optimal inputs per role, Hamiltonian and alpha of a row.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "tools/reach/systems/Air3d.hpp"
#include "tools/reach/systems/DoubleIntegrator.hpp"
#include "tools/reach/systems/Holonomic.hpp"

namespace qrecover::reach {
namespace {

TEST(DynamicsTest, DoubleIntegratorOptimalInputsFollowTheRoles) {
  const systems::DoubleIntegrator<double> di(1.0, 0.3);
  const std::array<double, 2> x{0.2, -0.4};
  const std::array<double, 2> p{0.5, 2.0};
  std::array<double, 1> u{};
  std::array<double, 1> d{};
  di.optimalControl(x, p, Roles::capture(), u);
  di.optimalDisturbance(x, p, Roles::capture(), d);
  EXPECT_DOUBLE_EQ(u[0], -1.0);  // minimises p2 u
  EXPECT_DOUBLE_EQ(d[0], 0.3);   // maximises p2 d
  di.optimalControl(x, p, Roles::avoid(), u);
  di.optimalDisturbance(x, p, Roles::avoid(), d);
  EXPECT_DOUBLE_EQ(u[0], 1.0);
  EXPECT_DOUBLE_EQ(d[0], -0.3);
  std::array<double, 2> xdot{};
  di.f(x, u, d, xdot);
  EXPECT_DOUBLE_EQ(xdot[0], -0.4);
  EXPECT_DOUBLE_EQ(xdot[1], 0.7);
}

// H of the row equals p . f at the optimal inputs, and alpha bounds |f_i| over all inputs.
TEST(DynamicsTest, Air3dRowHamiltonianIsPDotFAtTheOptimalInputs) {
  systems::Air3d<double> air(5.0, 5.0, 1.0, 1.0);
  const Grid grid({{-6.0, 20.0, 5, false}, {-10.0, 10.0, 4, false}, {0.0, 6.28318530718, 8, true}});
  air.bind(grid);
  std::array<double, 8> coordinate{}, p0{}, p1{}, p2{}, h{}, alpha{};
  RowView<double> row;
  row.length = 8;
  row.outerCoordinate = {2.0, -3.0};
  row.outerIndex = {1, 1};  // coordinates need not be grid nodes for this check
  row.rowCoordinate = coordinate.data();
  row.roles = Roles::avoid();
  for (std::size_t j = 0; j < 8; ++j) {
    coordinate[j] = grid.coordinate(2, j);
    p0[j] = std::sin(1.0 + static_cast<double>(j));
    p1[j] = std::cos(2.0 * static_cast<double>(j));
    p2[j] = 0.3 - 0.1 * static_cast<double>(j);
  }
  row.p = {p0.data(), p1.data(), p2.data()};
  air.hamiltonianRow(row, h.data());
  for (std::size_t j = 0; j < 8; ++j) {
    const std::array<double, 3> x{2.0, -3.0, coordinate[j]};
    const std::array<double, 3> p{p0[j], p1[j], p2[j]};
    std::array<double, 1> u{}, d{};
    air.optimalControl(x, p, Roles::avoid(), u);
    air.optimalDisturbance(x, p, Roles::avoid(), d);
    std::array<double, 3> f{};
    air.f(x, u, d, f);
    EXPECT_NEAR(h[j], p[0] * f[0] + p[1] * f[1] + p[2] * f[2], 1e-9);
    // ToolboxLS air3DHamFunc: p.f0 + we |x2 p1 - x1 p2 - p3| - wp |p3|.
    const double toolbox = p[0] * (-5.0 + 5.0 * std::cos(x[2])) + p[1] * 5.0 * std::sin(x[2]) +
                           std::abs(x[1] * p[0] - x[0] * p[1] - p[2]) - std::abs(p[2]);
    EXPECT_NEAR(h[j], toolbox, 1e-9);
  }
  air.alphaRow(row, 1, alpha.data());
  for (std::size_t j = 0; j < 8; ++j) {
    EXPECT_NEAR(alpha[j], 5.0 * std::abs(std::sin(coordinate[j])) + 2.0, 1e-12);
  }
}

TEST(DynamicsTest, HolonomicBallInputsPointAlongTheGradient) {
  const systems::Holonomic<double, 2> h(2.0, 0.5);
  const std::array<double, 2> x{0.0, 0.0};
  const std::array<double, 2> p{3.0, 4.0};
  std::array<double, 2> u{}, d{};
  h.optimalControl(x, p, Roles::capture(), u);
  h.optimalDisturbance(x, p, Roles::capture(), d);
  EXPECT_NEAR(u[0], -0.6, 1e-12);
  EXPECT_NEAR(u[1], -0.8, 1e-12);
  EXPECT_NEAR(d[0], 0.3, 1e-12);
  EXPECT_NEAR(d[1], 0.4, 1e-12);
}

}  // namespace
}  // namespace qrecover::reach
