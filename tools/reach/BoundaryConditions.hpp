#pragma once
// Ghost nodes beyond the grid's ends: periodic wrap, or linear extrapolation away from zero
// (ToolboxLS addGhostExtrapolate): the ghost continues the edge value with the magnitude of the
// last slope, in the direction that moves it away from zero, so the zero level set is never
// pulled in through the boundary and a sign never flips in the ghost region.
#include <cstddef>

namespace qrecover::reach {

/// Writes n ghost values at distance k (1..kGhost) from the edge: ghost[j] = edge[j] +
/// k sign(edge[j]) |edge[j] - inner[j]|, for n nodes side by side. `inner` is the node next to
/// the edge on the grid's side.
template <class Real>
inline void extrapolateAwayFromZero(const Real* __restrict edge, const Real* __restrict inner,
                                    std::size_t k, std::size_t n, Real* __restrict ghost) {
  const Real distance = static_cast<Real>(k);
  for (std::size_t j = 0; j < n; ++j) {
    const Real e = edge[j];
    const Real slope = e - inner[j];
    const Real magnitude = slope < Real(0) ? -slope : slope;
    // sign(0) = 0 as in MATLAB: a zero edge value stays zero in the ghost region.
    const Real sign = e > Real(0) ? Real(1) : (e < Real(0) ? Real(-1) : Real(0));
    ghost[j] = e + distance * sign * magnitude;
  }
}

/// Index of the node `offset` places from node i on a periodic axis of n nodes.
inline std::size_t wrapIndex(std::size_t i, std::ptrdiff_t offset, std::size_t n) {
  const auto size = static_cast<std::ptrdiff_t>(n);
  std::ptrdiff_t k = (static_cast<std::ptrdiff_t>(i) + offset) % size;
  if (k < 0) {
    k += size;
  }
  return static_cast<std::size_t>(k);
}

}  // namespace qrecover::reach
