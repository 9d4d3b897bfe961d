// The attitude estimate under a sustained tilt of the thrust, in closed loop on the plant (rotor
// drag on): in flight the accelerometer reads thrust and drag, so a tilt that accelerates the
// vehicle reads as level to a filter that takes the specific force for -g. With the drag model
// (estimator.drag_linear) the estimate must stay within 2 deg of the truth through 3 s of a
// sustained 0.3 g horizontal acceleration, and through NORMAL flight on a motor at 80 % of its
// thrust; without it (drag_linear = 0, the Mahony correction) it does not. With the rate integral
// (shipped) the weak motor's vehicle holds level within 2 deg.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "config/Config.hpp"
#include "tools/sim/ClosedLoopSim.hpp"
#include "tools/sim/Experiment.hpp"

namespace qrecover::sim {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kG = 9.80665;
constexpr double kHoldS = 1.5;
// A motor that weakens at once tilts the vehicle until the rate integral has learnt it: its zero
// at k_i / k_r = 1.35 rad/s settles in about a second (docs/VEHICLE.md §10).
constexpr double kSettleS = 1.5;

plant::Scenario highUp() {
  plant::Scenario s;
  s.mode = plant::RunMode::kFree;
  s.ground = false;
  s.position_m = {0.0, 0.0, -50.0};
  return s;
}

/// The angle between the true and the estimated body z axes [deg]: the tilt error, blind to yaw.
double tiltErrorDeg(const Eigen::Quaterniond& truth, const Eigen::Quaterniond& estimate) {
  const Eigen::Vector3d a = truth * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d b = estimate * Eigen::Vector3d::UnitZ();
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kDeg;
}

struct Flight {
  double max_error_deg = 0.0;     ///< |true - estimated tilt| after the release
  double mean_accel_m_s2 = 0.0;   ///< the true horizontal speed gained / the time
  double max_tilt_deg = 0.0;      ///< true
  double settled_tilt_deg = 0.0;  ///< true, the largest from kSettleS after the release on
  double speed_m_s = 0.0;         ///< true horizontal speed at the end
};

struct Case {
  config::Config config = config::defaults();
  plant::Scenario scenario = highUp();
  /// Horizontal acceleration north the pitch setpoint asks for [m/s^2]; 0: level.
  double accel_m_s2 = 0.0;
  /// The weak motor's thrust as a fraction of the others' from the release (its speed scaled by
  /// the square root: the ESC's command is what the plant's motor sees).
  double weak_motor_thrust = 1.0;
  std::size_t weak_motor = 1;  ///< index 0..3 (motor 2 by default)
  double seconds = 3.0;
};

/// The pitch (FRD: negative nose down) whose thrust and drag give `accel` north at `speed` [rad]:
/// tan(pitch) = -(a + d v) / g with the plant's linear and quadratic drag per unit mass, plus a
/// pull toward the speed a t that a sustained `accel` gives at t (the controller's lag).
double pitchFor(double accel_m_s2, double t_s, double speed_m_s) {
  const double drag_per_s = 0.196 + 0.02 / 0.536 + 0.01 / 0.536 * std::abs(speed_m_s);
  const double pull = 2.0 * (accel_m_s2 * t_s - speed_m_s);
  return -std::atan((accel_m_s2 + pull + drag_per_s * speed_m_s) / kG);
}

daemon::Command setpointFor(const config::Config& config, double pitch_rad) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()));
  daemon::Command c{.kind = daemon::CommandKind::kSetpoint};
  c.attitude_wxyz = {static_cast<float>(q.w()), static_cast<float>(q.x()),
                     static_cast<float>(q.y()), static_cast<float>(q.z())};
  c.collective_thrust =
      static_cast<float>(config.airframe.mass_kg * kG /
                         (4.0 * config.airframe.max_thrust_per_motor_n) / std::cos(pitch_rad));
  return c;
}

Flight fly(const Case& c) {
  Flight out;
  const config::Config config = calibratedFor(c.config, c.scenario);
  ClosedLoopSim sim(config, c.scenario, {}, kHoldS);
  bool armed = false;
  const auto steps = static_cast<int>((kHoldS + c.seconds) * 1000.0);
  const double scale = std::sqrt(c.weak_motor_thrust);
  double start_speed = 0.0;
  for (int k = 0; k < steps; ++k) {
    const double t = sim.elapsedS() - kHoldS;
    const plant::RigidBodyState& truth = sim.quadrotor().state();
    if (!armed && sim.core().imu().status == daemon::ImuStatus::kReady && sim.elapsedS() > 1.2) {
      sim.command({.kind = daemon::CommandKind::kArm, .request_id = 1});
      armed = true;
    }
    if (armed && k % 20 == 0) {
      const bool accelerate = t > 0.0 && c.accel_m_s2 != 0.0;
      const double pitch = accelerate ? pitchFor(c.accel_m_s2, t, truth.velocity_m_s.x()) : 0.0;
      sim.command(setpointFor(config, pitch));
    }
    sim.step();
    if (t > 0.0 && scale != 1.0) {
      std::array<double, 4> commands = sim.quadrotor().motorCommands();
      commands[c.weak_motor] *= scale;  // held until the ESCs' next output
      sim.quadrotor().setMotorCommands(commands);
    }
    if (t <= 0.0) {
      start_speed = truth.velocity_m_s.head<2>().norm();
      continue;
    }
    out.max_error_deg = std::max(
        out.max_error_deg,
        tiltErrorDeg(sim.quadrotor().state().q_world_from_body, sim.core().imu().attitude));
    const double tilt = tiltDeg(sim.quadrotor().state().q_world_from_body);
    out.max_tilt_deg = std::max(out.max_tilt_deg, tilt);
    if (t >= kSettleS) {
      out.settled_tilt_deg = std::max(out.settled_tilt_deg, tilt);
    }
  }
  EXPECT_EQ(sim.core().state(), daemon::VehicleState::kArmed);
  out.speed_m_s = sim.quadrotor().state().velocity_m_s.head<2>().norm();
  out.mean_accel_m_s2 = (out.speed_m_s - start_speed) / c.seconds;
  return out;
}

void print(const char* name, const Flight& f) {
  std::printf(
      "%-40s tilt error max %5.2f deg, true tilt max %5.1f deg (from %.1f s on %4.1f), %4.2f g, "
      "%5.2f m/s\n",
      name, f.max_error_deg, f.max_tilt_deg, kSettleS, f.settled_tilt_deg, f.mean_accel_m_s2 / kG,
      f.speed_m_s);
}

TEST(SustainedThrustTilt, StaysTrueThroughThreeSecondsAtPointThreeG) {
  Case c;
  c.accel_m_s2 = 0.3 * kG;
  const Flight drag = fly(c);
  print("0.3 g, drag model", drag);
  EXPECT_NEAR(drag.mean_accel_m_s2, 0.3 * kG, 0.3);
  EXPECT_LE(drag.max_error_deg, 2.0);

  c.config.estimator.drag_linear = 0.0;  // the direction of f, as before
  const Flight mahony = fly(c);
  print("0.3 g, Mahony", mahony);
  EXPECT_GT(mahony.max_error_deg, 8.0);
}

TEST(SustainedThrustTilt, TracksTheTrueTiltOnAMotorAtEightyPercent) {
  // Without the rate integral the weak motor leans the vehicle for the whole flight: the
  // sustained tilt of the thrust that the estimate must see through.
  Case c;
  c.weak_motor_thrust = 0.8;
  c.config.control.rate_integral_gain = {0.0, 0.0, 0.0};
  const Flight drag = fly(c);
  print("motor 2 at 80 %, no integral, drag model", drag);
  EXPECT_GT(drag.settled_tilt_deg, 5.0);
  EXPECT_LE(drag.max_error_deg, 2.0);

  c.config.estimator.drag_linear = 0.0;
  const Flight mahony = fly(c);
  print("motor 2 at 80 %, no integral, Mahony", mahony);
  EXPECT_GT(mahony.max_error_deg, 4.0);
}

TEST(SustainedThrustTilt, TheShippedVehicleHoldsLevelOnAMotorAtEightyPercent) {
  // The shipped config (rate integral and drag model on): from kSettleS after the motor weakens,
  // the true tilt stays within 2 deg, and the estimate with it.
  for (const std::size_t motor : {std::size_t{0}, std::size_t{2}}) {
    Case c;
    c.weak_motor_thrust = 0.8;
    c.weak_motor = motor;
    const Flight f = fly(c);
    print(motor == 0 ? "motor 1 at 80 %, shipped" : "motor 3 at 80 %, shipped", f);
    EXPECT_LE(f.settled_tilt_deg, 2.0) << "motor " << motor + 1;
    EXPECT_LE(f.max_error_deg, 2.0) << "motor " << motor + 1;
  }
}

TEST(SustainedThrustTilt, HoldsWithAWrongDragCoefficientAndStrongVibration) {
  // The estimator's drag 30 % off the plant's either way (both coefficients), and the rotors
  // shaking the IMU five times the default (2 m/s^2 per rotor at hover).
  for (const double scale : {0.7, 1.3}) {
    Case c;
    c.accel_m_s2 = 0.3 * kG;
    c.config.estimator.drag_linear *= scale;
    c.config.estimator.drag_quadratic *= scale;
    const Flight f = fly(c);
    print(scale < 1.0 ? "0.3 g, drag model -30 %" : "0.3 g, drag model +30 %", f);
    EXPECT_LE(f.max_error_deg, 4.0);  // about |eps| a / g (RotorDragObserver.hpp)
  }
  Case c;
  c.accel_m_s2 = 0.3 * kG;
  c.scenario.imu.vibration_accel_m_s2_at_max_speed *= 5.0;
  const Flight shaken = fly(c);
  print("0.3 g, drag model, vibration x5", shaken);
  EXPECT_LE(shaken.max_error_deg, 2.0);
}

}  // namespace
}  // namespace qrecover::sim
