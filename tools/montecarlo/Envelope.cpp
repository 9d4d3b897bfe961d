#include "tools/montecarlo/Envelope.hpp"

#include <cmath>
#include <random>
#include <string>

namespace qrecover::montecarlo {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

/// Uniform doubles from a 64-bit engine, the same on every standard library.
class Uniform {
 public:
  explicit Uniform(std::mt19937_64& engine) : engine_(engine) {}
  /// [lo, hi): the top 53 bits of one draw.
  double operator()(double lo, double hi) {
    const double unit = static_cast<double>(engine_() >> 11U) * 0x1.0p-53;
    return lo + (hi - lo) * unit;
  }
  /// log-uniform on [lo, hi), lo > 0.
  double logUniform(double lo, double hi) { return std::exp((*this)(std::log(lo), std::log(hi))); }
  bool coin() { return (engine_() >> 63U) != 0U; }
  std::uint64_t bits() { return engine_(); }

 private:
  std::mt19937_64& engine_;
};

std::mt19937_64 engineFor(std::uint64_t base_seed, Stream stream, std::uint64_t index) {
  // std::seed_seq's mixing is specified by the standard: the same words give the same engine on
  // every platform, and neighbouring indices give unrelated streams.
  const auto lo = [](std::uint64_t v) { return static_cast<std::uint32_t>(v & 0xffffffffU); };
  const auto hi = [](std::uint64_t v) { return static_cast<std::uint32_t>(v >> 32U); };
  std::seed_seq seq{lo(base_seed), hi(base_seed), lo(static_cast<std::uint64_t>(stream)), lo(index),
                    hi(index)};
  return std::mt19937_64(seq);
}

// The weak motor, the mass and the CG; the rings placed at the hit height above the true CG.
void applyVehicleErrors(const EnvelopeSample& s, plant::QuadrotorParams& physics) {
  physics.motor_thrust_scale[static_cast<std::size_t>(s.weak_motor - 1)] = s.weak_motor_scale;
  physics.mass.mass_kg *= s.mass_scale;
  physics.cg_offset_body_m = {s.cg_offset_m[0], s.cg_offset_m[1], s.cg_offset_m[2]};
  physics.contact.ring_z_m = s.cg_offset_m[2] - s.hit_height_m;
}

// The vehicle's own errors, drawn after everything else (the order is part of the format).
void drawVehicleErrors(Uniform& u, const EnvelopeRanges& ranges, EnvelopeSample& s) {
  s.weak_motor = 1 + static_cast<int>(u.bits() % 4U);
  s.weak_motor_scale = u(ranges.min_weak_motor_scale, 1.0);
  s.mass_scale = u(ranges.min_mass_scale, ranges.max_mass_scale);
  for (double& offset : s.cg_offset_m) {
    offset = u(-ranges.max_cg_offset_m, ranges.max_cg_offset_m);
  }
  const double height = u(ranges.min_hit_height_m, ranges.max_hit_height_m);
  s.hit_height_m = ranges.hit_height_drawn ? height : s.cg_offset_m[2] - s.rotor_plane_z_m;
}

plant::Scenario baseScenario(const EnvelopeSample& s, const std::string& name) {
  plant::Scenario scenario;
  scenario.source = name;
  scenario.mode = plant::RunMode::kFree;
  scenario.position_m = {0.0, 0.0, -2.0};
  const double incidence = s.incidence_deg * kDegToRad;
  scenario.velocity_m_s = {s.speed_m_s * std::cos(incidence), s.speed_m_s * std::sin(incidence),
                           0.0};
  scenario.attitude_rad = {s.roll_deg * kDegToRad, s.pitch_deg * kDegToRad, s.yaw_deg * kDegToRad};
  scenario.rate_rad_s = {s.rate_deg_s[0] * kDegToRad, s.rate_deg_s[1] * kDegToRad,
                         s.rate_deg_s[2] * kDegToRad};

  plant::QuadrotorParams& physics = scenario.physics;
  physics.contact.stiffness = s.stiffness_n_m;
  physics.contact.restitution = s.restitution;
  physics.contact.friction = s.friction;
  physics.motor.rotor_plane_z_m = s.rotor_plane_z_m;
  physics.motor.time_constant_up_s *= s.tau_up_scale;
  physics.motor.time_constant_down_s *= s.tau_down_scale;
  for (int i = 0; i < 3; ++i) {
    physics.mass.inertia_kg_m2(i, i) *= s.inertia_scale[static_cast<std::size_t>(i)];
  }
  scenario.imu_odr_error_ppm = s.imu_odr_error_ppm;
  scenario.imu_seed = s.imu_seed;
  applyVehicleErrors(s, physics);
  return scenario;
}

}  // namespace

EnvelopeRanges EnvelopeRanges::nominalVehicle() {
  EnvelopeRanges r;
  r.max_speed_m_s = 3.0;
  r.min_weak_motor_scale = 1.0;
  r.min_mass_scale = 1.0;
  r.max_mass_scale = 1.0;
  r.max_cg_offset_m = 0.0;
  r.hit_height_drawn = false;
  return r;
}

EnvelopeSample drawSample(std::uint64_t base_seed, Stream stream, std::uint64_t index,
                          const EnvelopeRanges& ranges) {
  std::mt19937_64 engine = engineFor(base_seed, stream, index);
  Uniform u(engine);
  EnvelopeSample s;
  s.index = index;
  // The order of the draws is part of the format: a new quantity goes at the end.
  s.speed_m_s = u(ranges.min_speed_m_s, ranges.max_speed_m_s);
  s.incidence_deg = u(0.0, 45.0) * (u.coin() ? 1.0 : -1.0);
  s.rotor_plane_z_m = u(-0.06, -0.02);
  s.yaw_deg = u(45.0, 135.0);
  s.lead_s = u(0.05, 0.2);
  s.stiffness_n_m = u.logUniform(1.2e4, 4.8e4);
  s.restitution = u(0.3, 0.7);
  s.friction = u(0.05, 0.3);
  for (double& scale : s.inertia_scale) {
    scale = u(0.85, 1.15);
  }
  s.tau_up_scale = u(0.7, 1.3);
  s.tau_down_scale = u(0.7, 1.3);
  s.imu_odr_error_ppm = u(-1000.0, 1000.0);
  s.imu_seed = u.bits();
  if (stream == Stream::kFreeAir && index % 2U == 1U) {
    s.roll_deg = u(-60.0, 60.0);
    s.pitch_deg = u(-60.0, 60.0);
    for (double& rate : s.rate_deg_s) {
      rate = u(-720.0, 720.0);
    }
  }
  drawVehicleErrors(u, ranges, s);
  return s;
}

plant::Scenario collisionScenario(const EnvelopeSample& sample) {
  plant::Scenario scenario =
      baseScenario(sample, "montecarlo-collision-" + std::to_string(sample.index));
  scenario.ground = true;
  scenario.walls = {plant::Scene::wall({1.0, 0.0, 0.0}, {-1.0, 0.0, 0.0})};
  scenario.impact_gap_m =
      sample.speed_m_s * std::cos(sample.incidence_deg * kDegToRad) * sample.lead_s;
  return scenario;
}

plant::Scenario freeAirScenario(const EnvelopeSample& sample) {
  plant::Scenario scenario =
      baseScenario(sample, "montecarlo-free-air-" + std::to_string(sample.index));
  scenario.ground = false;
  scenario.walls.clear();
  scenario.impact_gap_m = -1.0;
  return scenario;
}

config::Config strategyConfig(bool recovery_enabled) {
  config::Config config = config::defaults();
  config.recovery.enabled = recovery_enabled;
  return config;
}

}  // namespace qrecover::montecarlo
