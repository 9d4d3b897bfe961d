#pragma once
// The validation criterion: a node may be classified (inside {V <= 0} or not)
// differently from the analytic set only within 1.5 cells of the analytic boundary.
#include <cmath>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "tools/reach/Grid.hpp"

namespace qrecover::reach::test {

struct Misclassification {
  std::size_t mismatched = 0;      ///< nodes classified differently from the analytic set
  std::size_t farMismatched = 0;   ///< of those, farther than the allowance from the boundary
  std::size_t farFalseInside = 0;  ///< far ones the solver puts inside (not conservative)
  double worstCells = 0.0;         ///< largest distance of a mismatched node, capped at 4
  std::size_t inside = 0;          ///< nodes inside the analytic set (of those compared)
  std::size_t compared = 0;        ///< nodes compared
  std::string firstFar;            ///< a description of the first far one
};

/// Distance in cells from (x0, x1) to the nearest point with the other analytic sign, searched
/// on a 0.05-cell lattice up to `limit` cells (returns limit if none is found).
inline double cellsToBoundary(const Grid& grid, double x0, double x1, bool inside,
                              const std::function<double(double, double)>& analytic, double limit) {
  const double step = 0.05;
  const auto samples = static_cast<int>(std::ceil(limit / step));
  double best = limit;
  for (int a = -samples; a <= samples; ++a) {
    for (int b = -samples; b <= samples; ++b) {
      const double r = std::hypot(a * step, b * step);
      if (r >= best) {
        continue;
      }
      if ((analytic(x0 + a * step * grid.dx(0), x1 + b * step * grid.dx(1)) <= 0.0) != inside) {
        best = r;
      }
    }
  }
  return best;
}

/// `analytic(x)` <= 0 inside the analytic set; `include(x)` selects the nodes compared (all by
/// default). Distance in cells is sqrt(sum ((x_i - y_i)/dx_i)^2). 2-D grids.
template <class Real>
Misclassification compareSets(
    const Grid& grid, const std::vector<Real>& value,
    const std::function<double(double, double)>& analytic, double cells = 1.5,
    const std::function<bool(double, double)>& include = [](double, double) { return true; }) {
  Misclassification result;
  for (std::size_t n = 0; n < grid.totalNodes(); ++n) {
    const auto x = grid.point(n);
    if (!include(x[0], x[1])) {
      continue;
    }
    ++result.compared;
    const bool analyticInside = analytic(x[0], x[1]) <= 0.0;
    const bool numericInside = value[n] <= Real(0);
    result.inside += analyticInside ? 1U : 0U;
    if (analyticInside == numericInside) {
      continue;
    }
    ++result.mismatched;
    // Coarse first: most mismatches are within a cell or two.
    double distance = cellsToBoundary(grid, x[0], x[1], analyticInside, analytic, cells);
    if (distance >= cells) {
      distance = cellsToBoundary(grid, x[0], x[1], analyticInside, analytic, 4.0);
    }
    result.worstCells = std::max(result.worstCells, distance);
    if (distance >= cells) {
      if (result.farMismatched == 0) {
        result.firstFar = "node (" + std::to_string(x[0]) + ", " + std::to_string(x[1]) +
                          ") value " + std::to_string(value[n]) + " analytic " +
                          std::to_string(analytic(x[0], x[1])) + ", " + std::to_string(distance) +
                          " cells from the boundary";
      }
      ++result.farMismatched;
      result.farFalseInside += numericInside ? 1U : 0U;
    }
  }
  return result;
}

}  // namespace qrecover::reach::test
