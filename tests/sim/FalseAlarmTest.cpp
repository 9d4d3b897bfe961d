// The collision detector in closed loop on the vehicle's own hardest manoeuvres, with no obstacle
// anywhere (high above the ground, no wall): full-rate rolls back and forth, and the righting of a
// vehicle released upside down. The residual removes the thrust the motors make, so none of it may
// raise a collision.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "config/Config.hpp"
#include "tools/sim/ClosedLoopSim.hpp"
#include "tools/sim/Experiment.hpp"

namespace qrecover::sim {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

plant::Scenario highUp(double roll_deg) {
  plant::Scenario s;
  s.mode = plant::RunMode::kFree;
  s.ground = false;
  s.position_m = {0.0, 0.0, -50.0};
  s.attitude_rad = {roll_deg * kDeg, 0.0, 0.0};
  return s;
}

struct Outcome {
  int collisions = 0;
  double peak_rate_deg_s = 0.0;
  double peak_residual_m_s2 = 0.0;
  double final_tilt_deg = 0.0;
};

/// Held 1.5 s while the loop comes up and arms, then released; `roll_at(t)` is the roll setpoint
/// [deg] streamed at 50 Hz, t since the release.
template <class RollAt>
Outcome fly(const plant::Scenario& scenario, RollAt roll_at, double seconds) {
  Outcome out;
  // Calibrated as on the bench (the plant's default sensor).
  const config::Config config = calibratedFor(config::defaults(), scenario);
  ClosedLoopSim sim(
      config, scenario,
      [&out](const daemon::Record& r) {
        if (r.kind == daemon::Record::Kind::kEvent &&
            r.event.kind == daemon::EventKind::kCollision) {
          ++out.collisions;
        } else if (r.kind == daemon::Record::Kind::kCycle) {
          out.peak_residual_m_s2 =
              std::max(out.peak_residual_m_s2, double{r.cycle.horizontal_residual_m_s2});
        }
      },
      1.5);
  const double hover =
      config.airframe.mass_kg * 9.80665 / (4.0 * config.airframe.max_thrust_per_motor_n);
  bool armed = false;
  const auto steps = static_cast<int>((1.5 + seconds) * 1000.0);
  for (int k = 0; k < steps; ++k) {
    const double t = sim.elapsedS() - 1.5;
    if (!armed && sim.core().imu().status == daemon::ImuStatus::kReady && sim.elapsedS() > 1.2) {
      sim.command({.kind = daemon::CommandKind::kArm, .request_id = 1});
      armed = true;
    }
    if (armed && k % 20 == 0) {
      const Eigen::Quaterniond q(
          Eigen::AngleAxisd(roll_at(std::max(t, 0.0)) * kDeg, Eigen::Vector3d::UnitX()));
      daemon::Command c{.kind = daemon::CommandKind::kSetpoint};
      c.attitude_wxyz = {static_cast<float>(q.w()), static_cast<float>(q.x()),
                         static_cast<float>(q.y()), static_cast<float>(q.z())};
      c.collective_thrust = static_cast<float>(hover);
      sim.command(c);
    }
    sim.step();
    if (t > 0.0) {
      out.peak_rate_deg_s =
          std::max(out.peak_rate_deg_s, sim.quadrotor().state().rate_rad_s.norm() / kDeg);
    }
  }
  out.final_tilt_deg = tiltDeg(sim.quadrotor().state().q_world_from_body);
  EXPECT_EQ(sim.core().state(), daemon::VehicleState::kArmed);
  return out;
}

TEST(FalseAlarms, FullRateRollsRaiseNoCollision) {
  // +-60 deg every 0.5 s: the attitude controller runs at its 220 deg/s limit back and forth.
  const Outcome o = fly(
      highUp(0.0), [](double t) { return std::fmod(t, 1.0) < 0.5 ? 60.0 : -60.0; }, 4.0);
  std::printf("full-rate rolls: peak rate %.0f deg/s, peak residual %.2f g, collisions %d\n",
              o.peak_rate_deg_s, o.peak_residual_m_s2 / 9.80665, o.collisions);
  EXPECT_GT(o.peak_rate_deg_s, 180.0) << "the manoeuvre must be a hard one";
  EXPECT_EQ(o.collisions, 0);
}

TEST(FalseAlarms, RightingFromUpsideDownRaisesNoCollision) {
  const Outcome o = fly(
      highUp(179.0), [](double) { return 0.0; }, 3.0);
  std::printf(
      "righting from inverted: peak rate %.0f deg/s, peak residual %.2f g, final tilt %.1f "
      "deg, collisions %d\n",
      o.peak_rate_deg_s, o.peak_residual_m_s2 / 9.80665, o.final_tilt_deg, o.collisions);
  EXPECT_LT(o.final_tilt_deg, 5.0) << "the vehicle must have been righted";
  EXPECT_EQ(o.collisions, 0);
}

}  // namespace
}  // namespace qrecover::sim
