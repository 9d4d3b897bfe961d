#include "tools/plant/Battery.hpp"

#include <algorithm>
#include <cmath>

namespace qrecover::plant {

namespace {
constexpr std::array<double, 7> kSoc{0.0, 0.05, 0.10, 0.20, 0.50, 0.80, 1.00};
constexpr std::array<double, 7> kCellV{3.30, 3.55, 3.65, 3.70, 3.80, 3.95, 4.20};
}  // namespace

double openCircuitVoltage(const BatteryParams& params, double soc) {
  const double s = std::clamp(soc, 0.0, 1.0);
  std::size_t i = 1;
  while (i + 1 < kSoc.size() && s > kSoc.at(i)) {
    ++i;
  }
  const double f = (s - kSoc.at(i - 1)) / (kSoc.at(i) - kSoc.at(i - 1));
  return static_cast<double>(params.cells) *
         (kCellV.at(i - 1) + f * (kCellV.at(i) - kCellV.at(i - 1)));
}

Battery::Battery(const BatteryParams& params)
    : params_(params),
      soc_(std::clamp(params.initial_soc, 0.0, 1.0)),
      voltage_v_(openCircuitVoltage(params, soc_)),
      current_a_(0.0) {
  updateLoad({0.0, 0.0, 0.0, 0.0});
}

void Battery::updateLoad(const std::array<double, 4>& speed_ratio) {
  double power_w = 0.0;
  for (const double r : speed_ratio) {
    power_w += params_.full_speed_power_w * r * r * r;
  }
  const double e =
      openCircuitVoltage(params_, soc_) - params_.internal_resistance_ohm * params_.idle_current_a;
  const double discriminant = e * e - 4.0 * power_w * params_.internal_resistance_ohm;
  voltage_v_ = 0.5 * (e + std::sqrt(std::max(discriminant, 0.0)));
  current_a_ = (voltage_v_ > 0.0 ? power_w / voltage_v_ : 0.0) + params_.idle_current_a;
}

void Battery::step(double dt_s) {
  const double capacity_c = params_.capacity_mah * 3.6;  // mAh -> coulomb
  soc_ = std::clamp(soc_ - current_a_ * dt_s / capacity_c, 0.0, 1.0);
}

}  // namespace qrecover::plant
