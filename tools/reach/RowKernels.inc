// The row kernels of FiniteDifferences.hpp and StageKernel.hpp, included by KernelsIsa.cpp
// inside a namespace named after the instruction set it is compiled for. No include guard:
// it is meant to be included once per build.
namespace {

// No std::max / std::abs here: this file is compiled once per instruction set, and an
// out-of-line instance of a shared template could come from the wrong build.
template <class Real>
inline Real larger(Real a, Real b) {
  return a > b ? a : b;
}
template <class Real>
inline Real magnitude(Real a) {
  return a < Real(0) ? -a : a;
}

// Keeps eps = 1e-6 max(v^2) + floor positive and normal in the precision at hand.
template <class Real>
constexpr Real wenoEpsilonFloor() {
  if constexpr (std::numeric_limits<Real>::digits <= 24) {
    return Real(1e-18);
  } else {
    return Real(1e-99);
  }
}

// The WENO5 combination of five first divided differences ordered upwind to downwind
// (Osher-Fedkiw eq. 3.28-3.39): three third-order ENO candidates weighted by smoothness,
// alpha_k = d_k/(S_k + eps)^2, d = (0.1, 0.6, 0.3). `inverseEps` = 1/eps. Written with the
// common denominator: with u_k = (S_k + eps)/eps, which lies in [1, 3.4e7] because
// S_k <= 33.4 max(v^2) and eps >= 1e-6 max(v^2), the weights are proportional to
// (0.1 u2^2 u3^2, 0.6 u1^2 u3^2, 0.3 u1^2 u2^2), at most 1.3e30: one division instead of four,
// and no overflow or underflow even in single precision.
template <class Real>
inline Real weno5(Real v1, Real v2, Real v3, Real v4, Real v5, Real eps, Real inverseEps) {
  const Real phi1 = v1 * Real(1.0 / 3.0) - v2 * Real(7.0 / 6.0) + v3 * Real(11.0 / 6.0);
  const Real phi2 = v2 * Real(-1.0 / 6.0) + v3 * Real(5.0 / 6.0) + v4 * Real(1.0 / 3.0);
  const Real phi3 = v3 * Real(1.0 / 3.0) + v4 * Real(5.0 / 6.0) - v5 * Real(1.0 / 6.0);
  const Real a = v1 - Real(2) * v2 + v3;
  const Real b = v1 - Real(4) * v2 + Real(3) * v3;
  const Real c = v2 - Real(2) * v3 + v4;
  const Real e = v2 - v4;
  const Real f = v3 - Real(2) * v4 + v5;
  const Real g = Real(3) * v3 - Real(4) * v4 + v5;
  const Real s1 = Real(13.0 / 12.0) * a * a + Real(0.25) * b * b;
  const Real s2 = Real(13.0 / 12.0) * c * c + Real(0.25) * e * e;
  const Real s3 = Real(13.0 / 12.0) * f * f + Real(0.25) * g * g;
  const Real u1 = (s1 + eps) * inverseEps;
  const Real u2 = (s2 + eps) * inverseEps;
  const Real u3 = (s3 + eps) * inverseEps;
  const Real q1 = u1 * u1;
  const Real q2 = u2 * u2;
  const Real q3 = u3 * u3;
  const Real w1 = Real(0.1) * (q2 * q3);
  const Real w2 = Real(0.6) * (q1 * q3);
  const Real w3 = Real(0.3) * (q1 * q2);
  return (w1 * phi1 + w2 * phi2 + w3 * phi3) / (w1 + w2 + w3);
}

// The smaller in magnitude of two second differences (ENO2 stencil choice).
template <class Real>
inline Real smallerMagnitude(Real a, Real b) {
  return magnitude(a) <= magnitude(b) ? a : b;
}

}  // namespace

/// Left and right derivatives of n nodes and their mean. `v` as described above, `invDx` = 1/dx.
template <class Real>
void upwindDerivatives(Scheme scheme, const StencilRows<Real>& v, std::size_t n, Real invDx,
                       Real* __restrict left, Real* __restrict right, Real* __restrict centre) {
  const Real* __restrict m3 = v[0];
  const Real* __restrict m2 = v[1];
  const Real* __restrict m1 = v[2];
  const Real* __restrict c0 = v[3];
  const Real* __restrict p1 = v[4];
  const Real* __restrict p2 = v[5];
  const Real* __restrict p3 = v[6];
  switch (scheme) {
    case Scheme::kUpwindFirst:
      for (std::size_t j = 0; j < n; ++j) {
        const Real l = (c0[j] - m1[j]) * invDx;
        const Real r = (p1[j] - c0[j]) * invDx;
        left[j] = l;
        right[j] = r;
        centre[j] = (l + r) * Real(0.5);
      }
      return;
    case Scheme::kEno2:
      for (std::size_t j = 0; j < n; ++j) {
        // First differences D(k) = (phi_k - phi_{k-1})/dx at k = -1..2.
        const Real dm1 = (m1[j] - m2[j]) * invDx;
        const Real d0 = (c0[j] - m1[j]) * invDx;
        const Real d1 = (p1[j] - c0[j]) * invDx;
        const Real d2 = (p2[j] - p1[j]) * invDx;
        const Real l = d0 + Real(0.5) * smallerMagnitude(d0 - dm1, d1 - d0);
        const Real r = d1 - Real(0.5) * smallerMagnitude(d1 - d0, d2 - d1);
        left[j] = l;
        right[j] = r;
        centre[j] = (l + r) * Real(0.5);
      }
      return;
    case Scheme::kWeno5:
      for (std::size_t j = 0; j < n; ++j) {
        const Real dm2 = (m2[j] - m3[j]) * invDx;
        const Real dm1 = (m1[j] - m2[j]) * invDx;
        const Real d0 = (c0[j] - m1[j]) * invDx;
        const Real d1 = (p1[j] - c0[j]) * invDx;
        const Real d2 = (p2[j] - p1[j]) * invDx;
        const Real d3 = (p3[j] - p2[j]) * invDx;
        // Scale-invariant epsilon (Fedkiw et al.; ToolboxLS "maxOverNeighbor"): 1e-6 of the
        // largest squared difference of the node's stencil, shared by both sides.
        const Real m = larger(larger(larger(dm2 * dm2, dm1 * dm1), larger(d0 * d0, d1 * d1)),
                              larger(d2 * d2, d3 * d3));
        const Real eps = Real(1e-6) * m + wenoEpsilonFloor<Real>();
        const Real inverseEps = Real(1) / eps;
        const Real l = weno5(dm2, dm1, d0, d1, d2, eps, inverseEps);
        const Real r = weno5(d3, d2, d1, d0, dm1, eps, inverseEps);
        left[j] = l;
        right[j] = r;
        centre[j] = (l + r) * Real(0.5);
      }
      return;
  }
}

/// The Lax-Friedrichs rate and one Runge-Kutta stage of a row (StageKernel.hpp).
template <class Real>
void laxFriedrichsStage(const StageRow<Real>& row) {
  Real* __restrict rate = row.rate;
  const Real* __restrict ham = row.hamiltonian;
  for (std::size_t j = 0; j < row.runLength; ++j) {
    rate[j] = ham[j];
  }
  // H(x, (p- + p+)/2) + sum_i alpha_i (p+_i - p-_i)/2, dimension by dimension in order.
  for (std::size_t d = 0; d < row.dims; ++d) {
    const Real* __restrict left = row.left[d];
    const Real* __restrict right = row.right[d];
    const Real* __restrict alpha = row.alpha[d];
    for (std::size_t j = 0; j < row.runLength; ++j) {
      rate[j] += (alpha[j] * Real(0.5)) * (right[j] - left[j]);
    }
  }
  const Real a = row.previousWeight;
  const Real b = row.eulerWeight;
  const Real dt = row.dt;
  const Real* __restrict x0 = row.x0;
  const Real* __restrict x = row.x;
  Real* __restrict y = row.y;
  if (a == Real(0)) {
    for (std::size_t j = 0; j < row.length; ++j) {
      y[j] = b * (x[j] + dt * rate[j]);
    }
  } else {
    for (std::size_t j = 0; j < row.length; ++j) {
      y[j] = a * x0[j] + b * (x[j] + dt * rate[j]);
    }
  }
  if (row.tube) {
    for (std::size_t j = 0; j < row.length; ++j) {
      y[j] = y[j] < x0[j] ? y[j] : x0[j];
    }
  }
  if (row.obstacle != nullptr) {
    const Real* __restrict o = row.obstacle;
    for (std::size_t j = 0; j < row.length; ++j) {
      const Real keepOut = -o[j];
      y[j] = y[j] > keepOut ? y[j] : keepOut;
    }
  }
}
