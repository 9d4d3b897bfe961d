#pragma once
// Bounded input sets for controls and disturbances (hj_reachability sets.py): what the solver
// needs of a set is its support function h(c) = max over s in the set of c . s, which gives the
// optimal input's contribution to the Hamiltonian without a branch, and the extreme point
// attaining it, which is the optimal input itself.
#include <array>
#include <cmath>
#include <cstddef>

namespace qrecover::reach {

/// An axis-aligned box lo <= s <= hi in R^M.
template <class Real, std::size_t M>
struct Box {
  std::array<Real, M> lo{};
  std::array<Real, M> hi{};

  /// max over the box of c . s
  [[nodiscard]] Real support(const std::array<Real, M>& c) const {
    Real h = Real(0);
    for (std::size_t k = 0; k < M; ++k) {
      const Real a = c[k] * lo[k];
      const Real b = c[k] * hi[k];
      h += a > b ? a : b;
    }
    return h;
  }
  /// A point of the box maximising c . s (lo where c < 0, hi elsewhere).
  [[nodiscard]] std::array<Real, M> argmax(const std::array<Real, M>& c) const {
    std::array<Real, M> s{};
    for (std::size_t k = 0; k < M; ++k) {
      s[k] = c[k] < Real(0) ? lo[k] : hi[k];
    }
    return s;
  }
  /// max over the box of |g . s| for one row g of an input matrix.
  [[nodiscard]] Real maxMagnitude(const std::array<Real, M>& g) const {
    std::array<Real, M> minus{};
    for (std::size_t k = 0; k < M; ++k) {
      minus[k] = -g[k];
    }
    const Real a = support(g);
    const Real b = support(minus);
    return a > b ? a : b;
  }
};

/// A symmetric box |s_k| <= bound_k.
template <class Real, std::size_t M>
[[nodiscard]] Box<Real, M> symmetricBox(const std::array<Real, M>& bound) {
  Box<Real, M> box;
  for (std::size_t k = 0; k < M; ++k) {
    box.lo[k] = -bound[k];
    box.hi[k] = bound[k];
  }
  return box;
}

/// A ball |s - center| <= radius in R^M.
template <class Real, std::size_t M>
struct Ball {
  std::array<Real, M> center{};
  Real radius = Real(0);

  [[nodiscard]] Real support(const std::array<Real, M>& c) const {
    Real dot = Real(0);
    Real norm2 = Real(0);
    for (std::size_t k = 0; k < M; ++k) {
      dot += c[k] * center[k];
      norm2 += c[k] * c[k];
    }
    return dot + radius * std::sqrt(norm2);
  }
  [[nodiscard]] std::array<Real, M> argmax(const std::array<Real, M>& c) const {
    Real norm2 = Real(0);
    for (std::size_t k = 0; k < M; ++k) {
      norm2 += c[k] * c[k];
    }
    const Real norm = std::sqrt(norm2);
    std::array<Real, M> s = center;
    if (norm > Real(0)) {
      for (std::size_t k = 0; k < M; ++k) {
        s[k] += radius * c[k] / norm;
      }
    }
    return s;
  }
  [[nodiscard]] Real maxMagnitude(const std::array<Real, M>& g) const {
    std::array<Real, M> minus{};
    for (std::size_t k = 0; k < M; ++k) {
      minus[k] = -g[k];
    }
    const Real a = support(g);
    const Real b = support(minus);
    return a > b ? a : b;
  }
};

}  // namespace qrecover::reach
