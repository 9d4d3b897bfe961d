// Picks the build of the row kernels for the CPU at hand (KernelsIsa.cpp). All builds do the
// same IEEE operations in the same order with contraction off, so the choice never changes a
// bit (tests/reach/KernelIsaTest.cpp), only the speed.
#include "tools/reach/FiniteDifferences.hpp"
#include "tools/reach/StageKernel.hpp"

namespace qrecover::reach {

#define QRECOVER_DECLARE_ISA(isa)                                                           \
  namespace isa {                                                                           \
  template <class Real>                                                                     \
  void upwindDerivatives(Scheme, const StencilRows<Real>&, std::size_t, Real, Real*, Real*, \
                         Real*);                                                            \
  template <class Real>                                                                     \
  void laxFriedrichsStage(const StageRow<Real>&);                                           \
  }
QRECOVER_DECLARE_ISA(baseline)
#if defined(__x86_64__)
QRECOVER_DECLARE_ISA(avx2)
QRECOVER_DECLARE_ISA(avx512)
#undef QRECOVER_DECLARE_ISA

bool avx2Available() noexcept {
  static const bool available = __builtin_cpu_supports("avx2") != 0;
  return available;
}

bool avx512Available() noexcept {
  static const bool available = __builtin_cpu_supports("avx512f") != 0;
  return available;
}
#else
#undef QRECOVER_DECLARE_ISA
// Elsewhere (arm64) only the baseline is built (CMakeLists.txt); the x86 builds are never
// available, and asking for one runs the baseline.
namespace avx2 = baseline;
namespace avx512 = baseline;

bool avx2Available() noexcept {
  return false;
}

bool avx512Available() noexcept {
  return false;
}
#endif

template <class Real>
void upwindDerivatives(Scheme scheme, const StencilRows<Real>& v, std::size_t n, Real invDx,
                       Real* left, Real* right, Real* centre) {
  if (avx512Available()) {
    avx512::upwindDerivatives<Real>(scheme, v, n, invDx, left, right, centre);
  } else if (avx2Available()) {
    avx2::upwindDerivatives<Real>(scheme, v, n, invDx, left, right, centre);
  } else {
    baseline::upwindDerivatives<Real>(scheme, v, n, invDx, left, right, centre);
  }
}

template <class Real>
void upwindDerivativesFor(Isa isa, Scheme scheme, const StencilRows<Real>& v, std::size_t n,
                          Real invDx, Real* left, Real* right, Real* centre) {
  switch (isa) {
    case Isa::kBaseline:
      baseline::upwindDerivatives<Real>(scheme, v, n, invDx, left, right, centre);
      return;
    case Isa::kAvx2:
      avx2::upwindDerivatives<Real>(scheme, v, n, invDx, left, right, centre);
      return;
    case Isa::kAvx512:
      avx512::upwindDerivatives<Real>(scheme, v, n, invDx, left, right, centre);
      return;
  }
}

template <class Real>
void laxFriedrichsStage(const StageRow<Real>& row) {
  if (avx512Available()) {
    avx512::laxFriedrichsStage<Real>(row);
  } else if (avx2Available()) {
    avx2::laxFriedrichsStage<Real>(row);
  } else {
    baseline::laxFriedrichsStage<Real>(row);
  }
}

template <class Real>
void laxFriedrichsStageFor(Isa isa, const StageRow<Real>& row) {
  switch (isa) {
    case Isa::kBaseline:
      baseline::laxFriedrichsStage<Real>(row);
      return;
    case Isa::kAvx2:
      avx2::laxFriedrichsStage<Real>(row);
      return;
    case Isa::kAvx512:
      avx512::laxFriedrichsStage<Real>(row);
      return;
  }
}

bool isaAvailable(Isa isa) noexcept {
  switch (isa) {
    case Isa::kBaseline:
      return true;
    case Isa::kAvx2:
      return avx2Available();
    case Isa::kAvx512:
      return avx512Available();
  }
  return false;
}

#define QRECOVER_INSTANTIATE(Real)                                                             \
  template void upwindDerivatives<Real>(Scheme, const StencilRows<Real>&, std::size_t, Real,   \
                                        Real*, Real*, Real*);                                  \
  template void upwindDerivativesFor<Real>(Isa, Scheme, const StencilRows<Real>&, std::size_t, \
                                           Real, Real*, Real*, Real*);                         \
  template void laxFriedrichsStage<Real>(const StageRow<Real>&);                               \
  template void laxFriedrichsStageFor<Real>(Isa, const StageRow<Real>&);
QRECOVER_INSTANTIATE(float)
QRECOVER_INSTANTIATE(double)
#undef QRECOVER_INSTANTIATE

}  // namespace qrecover::reach
