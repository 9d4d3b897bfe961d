#include "control/CollectiveThrust.hpp"

#include <algorithm>
#include <cmath>

namespace qrecover::control {

double cosTilt(const Eigen::Quaterniond& q) {
  const Eigen::Quaterniond n = q.normalized();
  // Element (2, 2) of the rotation matrix of q.
  return std::clamp(1.0 - 2.0 * (n.x() * n.x() + n.y() * n.y()), -1.0, 1.0);
}

double recoveryCollective(const CollectiveThrustParams& params, double request_n, double floor_n,
                          const Eigen::Quaterniond& q) {
  const double up = std::pow(std::max(cosTilt(q), 0.0), params.exponent);
  return std::max(floor_n + (request_n - floor_n) * up, floor_n);
}

}  // namespace qrecover::control
