#pragma once
// The per-row arithmetic after the derivatives: the Lax-Friedrichs numerical Hamiltonian
// (ArtificialDissipation.hpp) and one TVD Runge-Kutta stage (TimeIntegration.hpp) with the tube
// and obstacle post-processing of the last stage (Solver.hpp). Built per instruction set like
// the derivative kernels (FiniteDifferences.hpp), with the same guarantee of equal bits.
#include <cstddef>

#include "tools/reach/FiniteDifferences.hpp"
#include "tools/reach/Grid.hpp"

namespace qrecover::reach {

template <class Real>
struct StageRow {
  std::size_t length = 0;     ///< nodes of the row: y is written for these only
  std::size_t runLength = 0;  ///< length rounded up to the vector run (rate, inputs padded)
  std::size_t dims = 0;
  const Real* hamiltonian = nullptr;  ///< H(x, (p- + p+)/2) [runLength]
  const Real* left[kMaxDims] = {};    ///< p- per dimension [runLength]
  const Real* right[kMaxDims] = {};   ///< p+ per dimension [runLength]
  const Real* alpha[kMaxDims] = {};   ///< dissipation coefficient per dimension [runLength]
  Real* rate = nullptr;               ///< scratch [runLength]
  Real previousWeight = 0;            ///< a of u = a u0 + b (u' + dt L(u'))
  Real eulerWeight = 1;               ///< b
  Real dt = 0;                        ///< [s]
  const Real* x0 = nullptr;           ///< value at the start of the step [length]
  const Real* x = nullptr;            ///< value at the previous stage [length]
  Real* y = nullptr;                  ///< this stage's value [length]
  bool tube = false;                  ///< last stage of a tube: y = min(y, x0)
  const Real* obstacle = nullptr;     ///< last stage with an obstacle: y = max(y, -o)
};

/// Computes the row's stage (dispatched to the best instruction set, like upwindDerivatives).
template <class Real>
void laxFriedrichsStage(const StageRow<Real>& row);

/// laxFriedrichsStage in one given build (isaAvailable(isa) must hold), for the test that the
/// builds agree.
template <class Real>
void laxFriedrichsStageFor(Isa isa, const StageRow<Real>& row);

}  // namespace qrecover::reach
