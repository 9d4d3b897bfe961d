#include "control/RateController.hpp"

#include <Eigen/Geometry>
#include <algorithm>

namespace qrecover::control {

RateControlTerms RateController::update(const Eigen::Vector3d& rate_setpoint_rad_s,
                                        const Eigen::Vector3d& rate_rad_s, double dt_s,
                                        const std::array<bool, 3>& axis_saturated) {
  const Eigen::Vector3d rate_error = rate_setpoint_rad_s - rate_rad_s;
  const Eigen::Matrix3d& inertia = params_.inertia_kg_m2;
  RateControlTerms terms;
  const Eigen::Vector3d integral_rate =
      inertia * params_.integral_gain_1_s2.cwiseProduct(rate_error);
  const double dt = std::clamp(dt_s, 0.0, 0.1);
  for (int i = 0; i < 3; ++i) {
    const auto axis = static_cast<std::size_t>(i);
    terms.integral_frozen.at(axis) = axis_saturated.at(axis);
    if (!axis_saturated.at(axis)) {
      integral_n_m_(i) += integral_rate(i) * dt;
    }
    integral_n_m_(i) =
        std::clamp(integral_n_m_(i), -params_.integral_limit_n_m(i), params_.integral_limit_n_m(i));
  }
  // eq. 17: proportional rate term plus the gyroscopic term omega x J omega.
  terms.torque_n_m = inertia * params_.rate_gain_1_s.cwiseProduct(rate_error) +
                     rate_rad_s.cross(inertia * rate_rad_s) + integral_n_m_;
  terms.integral_n_m = integral_n_m_;
  return terms;
}

}  // namespace qrecover::control
