#include "tools/plant/Contact.hpp"

#include <algorithm>
#include <cmath>

namespace qrecover::plant {

double huntCrossleyResidual(double u, double restitution) {
  return std::log((1.0 + u) / (1.0 - restitution * u)) - (1.0 + restitution) * u;
}

double huntCrossleyDampingRatio(double restitution) {
  if (restitution >= 1.0) {
    return 0.0;
  }
  // The residual is negative on (0, u*) (it starts as (e^2 - 1) u^2 / 2) and grows without bound
  // toward 1/e, so (0, 1/e) brackets the one root. e -> 0 (a plastic hit) needs u -> infinity:
  // callers keep e >= 0.05 (about u = 19).
  double lo = 0.0;
  double hi = 1.0 / std::max(restitution, 1e-6);
  for (int i = 0; i < 200 && hi - lo > 1e-16 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (huntCrossleyResidual(mid, restitution) < 0.0) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

double huntCrossleyDampingRatioEq10(double restitution) {
  const double s = 2.0 * restitution - 1.0;
  return 6.0 * (1.0 - restitution) / (s * s + 3.0);
}

double huntCrossleyForce(const ContactParams& params, double lambda, double d_m, double d_dot_m_s) {
  if (d_m <= 0.0) {
    return 0.0;
  }
  const double dn = params.exponent == 1.0 ? d_m : std::pow(d_m, params.exponent);
  return std::max(0.0, params.stiffness * dn + lambda * dn * d_dot_m_s);  // eq. 9
}

}  // namespace qrecover::plant
