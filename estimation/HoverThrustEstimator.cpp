#include "estimation/HoverThrustEstimator.hpp"

#include <algorithm>
#include <cmath>

namespace qrecover::estimation {
namespace {

constexpr double kGravity_m_s2 = 9.80665;

}  // namespace

HoverThrustEstimator::HoverThrustEstimator(const HoverThrustEstimatorParams& params) noexcept
    : params_(params) {
  reset();
}

void HoverThrustEstimator::reset() noexcept {
  x_ = 1.0;
  taken_off_ = false;
  variance_ = params_.initial_std * params_.initial_std;
}

void HoverThrustEstimator::predict(double dt_s) noexcept {
  const double q = params_.process_noise_1_sqrt_s;
  variance_ += q * q * std::clamp(dt_s, 0.0, 0.1);
}

bool HoverThrustEstimator::update(double model_thrust_n,
                                  double thrust_axis_specific_force_m_s2) noexcept {
  const double thrust_ratio = model_thrust_n / params_.nominal_hover_n;
  if (!std::isfinite(thrust_ratio) || !std::isfinite(thrust_axis_specific_force_m_s2) ||
      thrust_ratio < params_.min_learn_thrust_ratio) {
    return false;
  }
  taken_off_ = taken_off_ || model_thrust_n >= params_.takeoff_thrust_share * hoverThrustN();
  if (!taken_off_) {
    return false;
  }
  const double h = kGravity_m_s2 * thrust_ratio;  // ds/dx
  const double r = params_.measurement_noise_m_s2;
  const double s = h * h * variance_ + r * r;
  const double bound = params_.innovation_gate * std::sqrt(s);
  const double innovation = std::clamp(thrust_axis_specific_force_m_s2 - h * x_, -bound, bound);
  const double gain = variance_ * h / s;
  // The bounds on H / H_nom are bounds on x = 1 / (H / H_nom).
  x_ = std::clamp(x_ + gain * innovation, 1.0 / params_.max_ratio, 1.0 / params_.min_ratio);
  variance_ -= gain * h * variance_;
  return true;
}

double HoverThrustEstimator::ratioStd() const noexcept {
  // d(1/x)/dx = -1/x^2.
  return std::sqrt(variance_) / (x_ * x_);
}

}  // namespace qrecover::estimation
