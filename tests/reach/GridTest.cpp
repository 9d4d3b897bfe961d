// Node placement as ToolboxLS and hj_reachability place them, storage order, validation.
#include <gtest/gtest.h>

#include <stdexcept>

#include "tools/reach/Grid.hpp"

namespace qrecover::reach {
namespace {

TEST(GridTest, NonPeriodicDimensionIncludesBothEnds) {
  const Grid grid({{-1.0, 1.0, 101, false}});
  EXPECT_DOUBLE_EQ(grid.dx(0), 0.02);
  EXPECT_DOUBLE_EQ(grid.coordinate(0, 0), -1.0);
  EXPECT_DOUBLE_EQ(grid.coordinate(0, 100), 1.0);
  EXPECT_EQ(grid.totalNodes(), 101U);
}

TEST(GridTest, PeriodicDimensionDropsTheLastNode) {
  // air3D's heading: [0, 2 pi) with 50 nodes, spacing 2 pi/50, last node 2 pi - dx.
  const double twoPi = 6.283185307179586;
  const Grid grid({{0.0, twoPi, 50, true}});
  EXPECT_DOUBLE_EQ(grid.dx(0), twoPi / 50.0);
  EXPECT_NEAR(grid.coordinate(0, 49), twoPi - twoPi / 50.0, 1e-12);
}

TEST(GridTest, LastDimensionIsContiguous) {
  const Grid grid({{0.0, 1.0, 3, false}, {0.0, 1.0, 4, false}, {0.0, 1.0, 5, false}});
  EXPECT_EQ(grid.stride(2), 1U);
  EXPECT_EQ(grid.stride(1), 5U);
  EXPECT_EQ(grid.stride(0), 20U);
  const auto index = grid.indices(2 * 20 + 3 * 5 + 4);
  EXPECT_EQ(index[0], 2U);
  EXPECT_EQ(index[1], 3U);
  EXPECT_EQ(index[2], 4U);
  EXPECT_EQ(grid.flat(index), 2U * 20U + 3U * 5U + 4U);
  const auto x = grid.point(grid.flat(index));
  EXPECT_DOUBLE_EQ(x[0], 1.0);
  EXPECT_DOUBLE_EQ(x[1], 1.0);
  EXPECT_DOUBLE_EQ(x[2], 1.0);
}

TEST(GridTest, SixDimensionsAreAllowedAndSevenAreNot) {
  std::vector<Dimension> six(6, Dimension{-1.0, 1.0, 3, false});
  EXPECT_EQ(Grid(six).totalNodes(), 729U);
  std::vector<Dimension> seven(7, Dimension{-1.0, 1.0, 3, false});
  EXPECT_THROW(Grid{seven}, std::invalid_argument);
}

TEST(GridTest, RejectsEmptyOrInvertedDimensions) {
  EXPECT_THROW(Grid({}), std::invalid_argument);
  EXPECT_THROW(Grid({{1.0, 1.0, 3, false}}), std::invalid_argument);
  EXPECT_THROW(Grid({{0.0, 1.0, 1, false}}), std::invalid_argument);
  EXPECT_THROW(Grid({{0.0, 1.0, 2, true}}), std::invalid_argument);
}

}  // namespace
}  // namespace qrecover::reach
