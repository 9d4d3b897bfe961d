#include "tools/reach/Grid.hpp"

#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace qrecover::reach {

Grid::Grid(std::vector<Dimension> dimensions) : dimensions_(std::move(dimensions)) {
  dims_ = dimensions_.size();
  if (dims_ == 0 || dims_ > kMaxDims) {
    throw std::invalid_argument("grid: 1 to " + std::to_string(kMaxDims) + " dimensions, not " +
                                std::to_string(dims_));
  }
  total_ = 1;
  for (std::size_t d = 0; d < dims_; ++d) {
    const Dimension& dim = dimensions_[d];
    if (!(dim.min < dim.max)) {
      throw std::invalid_argument("grid: dimension " + std::to_string(d) + " needs min < max");
    }
    if (dim.nodes < (dim.periodic ? 3U : 2U)) {
      throw std::invalid_argument("grid: dimension " + std::to_string(d) + " has too few nodes");
    }
    if (total_ > std::numeric_limits<std::size_t>::max() / dim.nodes) {
      throw std::invalid_argument("grid: too many nodes");
    }
    total_ *= dim.nodes;
    const auto intervals = static_cast<double>(dim.periodic ? dim.nodes : dim.nodes - 1);
    dx_[d] = (dim.max - dim.min) / intervals;
  }
  std::size_t stride = 1;
  for (std::size_t d = dims_; d-- > 0;) {
    strides_[d] = stride;
    stride *= dimensions_[d].nodes;
  }
}

std::array<std::size_t, kMaxDims> Grid::indices(std::size_t flatIndex) const {
  std::array<std::size_t, kMaxDims> index{};
  for (std::size_t d = 0; d < dims_; ++d) {
    index[d] = flatIndex / strides_[d];
    flatIndex -= index[d] * strides_[d];
  }
  return index;
}

std::size_t Grid::flat(const std::array<std::size_t, kMaxDims>& index) const {
  std::size_t n = 0;
  for (std::size_t d = 0; d < dims_; ++d) {
    n += index[d] * strides_[d];
  }
  return n;
}

std::array<double, kMaxDims> Grid::point(std::size_t flatIndex) const {
  const auto index = indices(flatIndex);
  std::array<double, kMaxDims> x{};
  for (std::size_t d = 0; d < dims_; ++d) {
    x[d] = coordinate(d, index[d]);
  }
  return x;
}

}  // namespace qrecover::reach
