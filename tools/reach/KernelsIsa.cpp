// One build of the row kernels (FiniteDifferences.hpp, StageKernel.hpp) for the instruction set
// named by QRECOVER_REACH_ISA (compiled once per set by CMakeLists.txt).
#include <cstddef>
#include <limits>

#include "tools/reach/FiniteDifferences.hpp"
#include "tools/reach/StageKernel.hpp"

#ifndef QRECOVER_REACH_ISA
#error "QRECOVER_REACH_ISA names the build (baseline, avx2 or avx512)"
#endif

namespace qrecover::reach::QRECOVER_REACH_ISA {
#include "tools/reach/RowKernels.inc"

template void upwindDerivatives<float>(Scheme, const StencilRows<float>&, std::size_t, float,
                                       float*, float*, float*);
template void upwindDerivatives<double>(Scheme, const StencilRows<double>&, std::size_t, double,
                                        double*, double*, double*);
template void laxFriedrichsStage<float>(const StageRow<float>&);
template void laxFriedrichsStage<double>(const StageRow<double>&);
}  // namespace qrecover::reach::QRECOVER_REACH_ISA
