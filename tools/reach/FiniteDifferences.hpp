#pragma once
// Upwind approximations of one partial derivative: first order, ENO2 and WENO5 (Osher and
// Fedkiw, "Level Set Methods and Dynamic Implicit Surfaces", §3.3-3.4; Jiang and Peng 2000).
//
// Each kernel works on a run of n nodes at once and is written for the vectorizer: it reads
// seven aligned-by-index input runs v[k] (k = 0..6 holding the values at offsets -3..+3 along
// the derivative's dimension, ghost values included) and writes the left (backward, p-) and
// right (forward, p+) derivative of every node. Along the contiguous dimension v[k] is the same
// buffer shifted by k - 3; across dimensions it is seven rows of the value array. The same
// arithmetic is done for every node in the same order, so a result never depends on how the
// grid is split into runs.
#include <array>
#include <cstddef>

namespace qrecover::reach {

enum class Scheme {
  kUpwindFirst,  ///< first order, 1 ghost node
  kEno2,         ///< second-order ENO, 2 ghost nodes
  kWeno5,        ///< fifth-order WENO, 3 ghost nodes
};

/// Ghost nodes every scheme may read on each side.
inline constexpr std::size_t kGhost = 3;

template <class Real>
using StencilRows = std::array<const Real*, 2 * kGhost + 1>;

/// Left and right derivatives of n nodes and their mean (p- + p+)/2. `v` as described above,
/// `invDx` = 1/dx. Runs the AVX-512F or AVX2 build of the kernel where the CPU has it, the
/// x86-64 baseline (SSE2) build elsewhere: all do the same IEEE operations in the same order
/// without contraction, so they agree bit for bit (tested) and a table does not depend on the
/// machine that computed it.
template <class Real>
void upwindDerivatives(Scheme scheme, const StencilRows<Real>& v, std::size_t n, Real invDx,
                       Real* left, Real* right, Real* centre);

/// The instruction-set builds of the row kernels.
enum class Isa { kBaseline, kAvx2, kAvx512 };
/// True if this CPU can run that build.
bool isaAvailable(Isa isa) noexcept;
/// upwindDerivatives in one given build (isaAvailable(isa) must hold), for the test that the
/// builds agree.
template <class Real>
void upwindDerivativesFor(Isa isa, Scheme scheme, const StencilRows<Real>& v, std::size_t n,
                          Real invDx, Real* left, Real* right, Real* centre);

}  // namespace qrecover::reach
