#pragma once
// A Cartesian grid of 1 to kMaxDims dimensions, nodes placed as ToolboxLS and hj_reachability
// place them: a non-periodic dimension of N nodes includes both ends, dx = (max - min)/(N - 1);
// a periodic dimension covers [min, max) with N nodes, dx = (max - min)/N (ToolboxLS: N + 1
// nodes with both ends, the last one dropped because it is the first one again).
//
// Storage order is C order: the last dimension is contiguous (stride 1), the first is the
// slowest. The solver threads over slabs of the first dimension and vectorizes along the last.
#include <array>
#include <cstddef>
#include <vector>

namespace qrecover::reach {

/// The most dimensions a grid may have (the 6-D rigid-body attitude problem fits).
inline constexpr std::size_t kMaxDims = 6;

/// One axis of the grid.
struct Dimension {
  double min = 0.0;       ///< lowest node coordinate [state unit]
  double max = 1.0;       ///< highest node (non-periodic) or period end (periodic) [state unit]
  std::size_t nodes = 2;  ///< node count, >= 2 (>= 3 if periodic)
  bool periodic = false;  ///< true: max wraps to min (an angle)
};

class Grid {
 public:
  /// Throws std::invalid_argument for 0 or more than kMaxDims dimensions, min >= max, too few
  /// nodes, or a node count whose product overflows.
  explicit Grid(std::vector<Dimension> dimensions);

  [[nodiscard]] std::size_t dims() const noexcept { return dims_; }
  [[nodiscard]] const Dimension& dimension(std::size_t d) const { return dimensions_[d]; }
  [[nodiscard]] std::size_t nodes(std::size_t d) const { return dimensions_[d].nodes; }
  [[nodiscard]] bool periodic(std::size_t d) const { return dimensions_[d].periodic; }
  /// Node spacing of dimension d [state unit].
  [[nodiscard]] double dx(std::size_t d) const { return dx_[d]; }
  /// Distance between consecutive elements of dimension d in the value array.
  [[nodiscard]] std::size_t stride(std::size_t d) const { return strides_[d]; }
  /// All nodes of the grid.
  [[nodiscard]] std::size_t totalNodes() const noexcept { return total_; }
  /// Coordinate of node i along dimension d.
  [[nodiscard]] double coordinate(std::size_t d, std::size_t i) const {
    return dimensions_[d].min + static_cast<double>(i) * dx_[d];
  }
  /// The per-dimension indices of the node at flat position `flat`.
  [[nodiscard]] std::array<std::size_t, kMaxDims> indices(std::size_t flat) const;
  /// The flat position of a node from its per-dimension indices.
  [[nodiscard]] std::size_t flat(const std::array<std::size_t, kMaxDims>& index) const;
  /// The coordinates of a node from its flat position.
  [[nodiscard]] std::array<double, kMaxDims> point(std::size_t flat) const;

  /// Samples fn(point) at every node, in storage order. fn takes a std::array<double, kMaxDims>.
  template <class Real, class Fn>
  [[nodiscard]] std::vector<Real> sample(Fn&& fn) const {
    std::vector<Real> values(total_);
    for (std::size_t n = 0; n < total_; ++n) {
      values[n] = static_cast<Real>(fn(point(n)));
    }
    return values;
  }

 private:
  std::vector<Dimension> dimensions_;
  std::size_t dims_ = 0;
  std::array<double, kMaxDims> dx_{};
  std::array<std::size_t, kMaxDims> strides_{};
  std::size_t total_ = 0;
};

}  // namespace qrecover::reach
