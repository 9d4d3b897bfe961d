#include "control/RateController.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace qrecover::control {

double RateController::integratedError(double rate_error, int saturation) const {
  // The allocation could not give more torque this way: integrating it would only wind up.
  if ((saturation > 0 && rate_error > 0.0) || (saturation < 0 && rate_error < 0.0) ||
      !std::isfinite(rate_error)) {
    return 0.0;
  }
  const double fade = rate_error / params_.integral_fade_rate_rad_s;
  return std::max(0.0, 1.0 - fade * fade) * rate_error;
}

RateControlTerms RateController::update(const Eigen::Vector3d& rate_setpoint_rad_s,
                                        const Eigen::Vector3d& rate_rad_s, double dt_s,
                                        const std::array<int, 3>& saturation) {
  const Eigen::Vector3d rate_error = rate_setpoint_rad_s - rate_rad_s;
  const Eigen::Matrix3d& inertia = params_.inertia_kg_m2;
  RateControlTerms terms;
  // eq. 17: proportional rate term, the gyroscopic term omega x J omega, the integral so far.
  terms.torque_n_m = inertia * params_.rate_gain_1_s.cwiseProduct(rate_error) +
                     rate_rad_s.cross(inertia * rate_rad_s) + integral_n_m_;
  if (params_.integrate) {
    Eigen::Vector3d integrated = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i) {
      const auto axis = static_cast<std::size_t>(i);
      integrated(i) = integratedError(rate_error(i), saturation.at(axis));
      terms.integral_frozen.at(axis) = integrated(i) == 0.0 && rate_error(i) != 0.0;
    }
    const double dt = std::clamp(dt_s, 0.0, 0.1);
    integral_n_m_ += inertia * params_.integral_gain_1_s2.cwiseProduct(integrated) * dt;
    integral_n_m_ =
        integral_n_m_.cwiseMax(-params_.integral_limit_n_m).cwiseMin(params_.integral_limit_n_m);
  } else {
    terms.integral_frozen = {true, true, true};
  }
  terms.integral_n_m = integral_n_m_;
  return terms;
}

}  // namespace qrecover::control
