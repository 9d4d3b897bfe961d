// The IMU path through the paper's 2.0 m/s wall hit, in process and deterministic: the plant in
// its scripted hit (tools/emulator/scenarios/wall_2p0.toml: free dynamics, motors held at the
// hover command, no controller), the IMU model, the ICM-42688-P register model, the daemon's
// driver, the mounting calibration and the attitude estimator, at the loop's 1 kHz. The gyro bias
// is measured first at rest (GyroBiasCalibrator), as before arming.
//
// The tilt error (the angle between the vertical as the estimate and the truth see it; yaw is
// unobservable) must stay within 5 deg through the impact and within 2 deg from 0.5 s after it.
// Across the hit the accelerometer clips and reads tens of g, and in the tumble after it reads the
// motors' thrust, not gravity: the attitude is the gyro's integral, so this is the test of the
// gates, the integration and the driver's timestamps together.
//
// The collision flag the estimator takes is raised here by the paper's rule (eq. 11-12: the
// estimated world acceleration above 1 g horizontally, or a clipped accelerometer) and held for
// the rest of the run, as the mode logic holds it from COLLISION until the vehicle is back in the
// recovery target set; with no controller in this test it never is.
//
// The vehicle flies 0.3 s (2.0 m/s) or 1.2 s (0.5 m/s) before the hit, with the estimator seeded
// from 50 ms of accelerometer average (the rotors' vibration averages out) and the gyro bias
// measured at rest before.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>

#include "estimation/AttitudeEstimator.hpp"
#include "estimation/GyroBiasCalibrator.hpp"
#include "estimation/ImuMounting.hpp"
#include "spi/icm42688/Icm42688Driver.hpp"
#include "tools/emulator/VehicleEmulator.hpp"
#include "tools/plant/Scenario.hpp"
#include "tools/plant/ScenarioPlant.hpp"

namespace {

using namespace qrecover;

constexpr std::int64_t kPeriodNs = 1'000'000;  // the loop's 1 kHz
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

double tiltErrorDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  // The world's vertical seen from each body: R^T e3 does not depend on yaw (R = Rz(yaw) R_tilt).
  const Eigen::Vector3d za = a.conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d zb = b.conjugate() * Eigen::Vector3d::UnitZ();
  return std::atan2(za.cross(zb).norm(), za.dot(zb)) * kRadToDeg;
}

// The estimate carried from its last sample's time to `now_ns` with its own rate, so that it is
// compared with the truth at the same instant.
Eigen::Quaterniond estimateAt(const estimation::AttitudeEstimate& e, std::int64_t now_ns) {
  const double dt_s = static_cast<double>(now_ns - e.time_ns) * 1e-9;
  const Eigen::Vector3d turn = e.rate_rad_s * dt_s;
  if (turn.norm() < 1e-12) {
    return e.q_world_from_body;
  }
  return e.q_world_from_body *
         Eigen::Quaterniond(Eigen::AngleAxisd(turn.norm(), turn.normalized()));
}

estimation::ImuSample toBody(const estimation::ImuMounting& mounting,
                             const spi::Icm42688Sample& s) {
  return mounting.toBodySample(s.time_ns,
                               Eigen::Vector3d(s.accel_m_s2[0], s.accel_m_s2[1], s.accel_m_s2[2]),
                               Eigen::Vector3d(s.gyro_rad_s[0], s.gyro_rad_s[1], s.gyro_rad_s[2]),
                               s.accel_clipped, s.gyro_clipped);
}

// The shipped scenario's IMU errors, with the accelerometer calibrated (offset and scale) as a
// bench calibration would leave it: the test is of the path, not of an uncalibrated bias.
estimation::ImuMounting calibratedMounting(const plant::ImuParams& imu) {
  const Eigen::Vector3d scale = (Eigen::Vector3d::Ones() + imu.accel_scale_error).cwiseInverse();
  return estimation::ImuMounting(imu.body_from_sensor, imu.accel_bias_m_s2, scale);
}

// One vehicle (plant, IMU model, register model) read by the driver at 1 kHz.
struct Rig {
  Rig(const plant::Scenario& scenario, std::int64_t start_ns, bool open_loop)
      : plant(scenario, start_ns),
        vehicle(plant, {.open_loop = open_loop}, start_ns),
        driver(vehicle.imuRegisters(), spi::Icm42688DriverConfig{}),
        now_ns(start_ns) {}

  template <typename OnSample>
  void cycle(OnSample&& on_sample) {
    now_ns += kPeriodNs;
    vehicle.advanceTo(now_ns);
    const std::size_t n = driver.poll(now_ns, samples);
    for (std::size_t i = 0; i < n; ++i) {
      on_sample(samples[i]);
    }
  }

  plant::ScenarioPlant plant;
  emu::VehicleEmulator vehicle;
  spi::Icm42688Driver driver;
  std::array<spi::Icm42688Sample, spi::Icm42688Driver::kMaxSamplesPerPoll> samples{};
  std::int64_t now_ns;
};

struct HitFigures {
  double impact_s = -1.0;             // first contact, from the start of the run
  double max_error_impact_deg = 0.0;  // within [impact, impact + 0.5 s)
  double max_error_after_deg = 0.0;   // within [impact + 0.5 s, the next contact or the end)
  double peak_tilt_deg = 0.0;
  int after_cycles = 0;
  std::uint64_t clipped_accel = 0;
  std::uint64_t rejected = 0;
};

HitFigures runHit(const char* scenario_file) {
  plant::Scenario rest;
  rest.mode = plant::RunMode::kHover;
  rest.position_m = Eigen::Vector3d::Zero();
  rest.hover_command = false;
  rest.command = 0.0;
  plant::Scenario hit = plant::loadScenario(scenario_file);
  // A longer approach than the shipped 0.1 m, so that the estimate has settled before the hit.
  const double approach_m = 0.6;
  hit.duration_s += (approach_m - hit.impact_gap_m) / hit.velocity_m_s.norm();
  hit.impact_gap_m = approach_m;
  // The scripted hit (motors at the hover command, no controller) was laid out for a plant
  // without rotor drag, which would slow the approach (the 0.5 m/s run never reaches the wall)
  // and change the free tumble after it. What is tested is the IMU path through the hit.
  hit.physics.drag.rotor_n_per_rad_s_m_s = 0.0;
  rest.imu = hit.imu;  // the same sensor: its biases are what the calibration measures
  rest.imu_seed = hit.imu_seed + 100;
  const estimation::ImuMounting mounting = calibratedMounting(hit.imu);

  // 1. At rest before arming: the driver brings the sensor up, the calibrator measures the bias.
  estimation::GyroBiasCalibrator calibrator;
  {
    Rig bench(rest, 1'000'000'000, /*open_loop=*/false);
    for (int i = 0; i < 5000 && !calibrator.done(); ++i) {
      bench.cycle([&](const spi::Icm42688Sample& s) { calibrator.addSample(toBody(mounting, s)); });
    }
  }
  EXPECT_TRUE(calibrator.done());

  // 2. The hit. The estimator starts from the level attitude of its first samples' gravity.
  Rig rig(hit, 10'000'000'000, /*open_loop=*/true);
  estimation::AttitudeEstimator estimator;
  bool seeded = false;
  bool collision_flagged = false;
  Eigen::Vector3d seed_sum = Eigen::Vector3d::Zero();
  int seed_count = 0;
  constexpr int kSeedSamples = 50;
  HitFigures f;
  bool left_first_contact = false;
  const std::int64_t start_ns = rig.now_ns;
  const std::int64_t end_ns = rig.plant.endNs();
  std::int64_t impact_ns = -1;
  while (rig.now_ns < end_ns) {
    rig.cycle([&](const spi::Icm42688Sample& s) {
      const estimation::ImuSample body = toBody(mounting, s);
      if (!seeded) {
        seed_sum += body.accel_m_s2;
        if (++seed_count == kSeedSamples) {
          estimator.reset(estimation::levelAttitudeFromSpecificForce(seed_sum / kSeedSamples),
                          calibrator.bias());
          seeded = true;
        }
        return;
      }
      const estimation::AttitudeEstimate& e = estimator.update(body, collision_flagged);
      collision_flagged = collision_flagged || body.accel_clipped ||
                          e.accel_world_m_s2.head<2>().norm() > estimation::kGravity_m_s2;
    });
    if (!seeded) {
      continue;
    }
    const plant::Quadrotor& quad = rig.vehicle.quadrotor();
    const bool contact = quad.contactActive();
    if (impact_ns < 0 && contact) {
      impact_ns = rig.now_ns;
      f.impact_s = static_cast<double>(impact_ns - start_ns) * 1e-9;
    }
    if (impact_ns < 0) {
      continue;
    }
    left_first_contact = left_first_contact || !contact;
    const double since_s = static_cast<double>(rig.now_ns - impact_ns) * 1e-9;
    const Eigen::Quaterniond truth = quad.state().q_world_from_body;
    const double error = tiltErrorDeg(estimateAt(estimator.estimate(), rig.now_ns), truth);
    f.peak_tilt_deg =
        std::max(f.peak_tilt_deg, tiltErrorDeg(truth, Eigen::Quaterniond::Identity()));
    if (since_s < 0.5) {
      f.max_error_impact_deg = std::max(f.max_error_impact_deg, error);
    } else {
      if (left_first_contact && contact) {
        break;  // the next contact (the ground): another collision, not this test's
      }
      f.max_error_after_deg = std::max(f.max_error_after_deg, error);
      ++f.after_cycles;
    }
  }
  f.clipped_accel = estimator.estimate().accel_clipped_samples;
  f.rejected = estimator.estimate().accel_rejected_samples;
  std::printf(
      "%s: impact at %.3f s; tilt error max %.3f deg in the 0.5 s from the impact, %.3f deg over "
      "the %d ms after; peak true tilt %.1f deg; %llu accel samples clipped, %llu rejected\n",
      scenario_file, f.impact_s, f.max_error_impact_deg, f.max_error_after_deg, f.after_cycles,
      f.peak_tilt_deg, static_cast<unsigned long long>(f.clipped_accel),
      static_cast<unsigned long long>(f.rejected));
  return f;
}

TEST(WallHitEstimation, TwoMetresPerSecondTiltWithin5DegThroughTheImpactAnd2DegAfter) {
  const HitFigures f = runHit(QRECOVER_SCENARIOS "/wall_2p0.toml");
  ASSERT_GT(f.impact_s, 0.0) << "the vehicle never reached the wall";
  EXPECT_GT(f.clipped_accel, 0U) << "a 2 m/s hit clips the 16 g accelerometer";
  EXPECT_GT(f.peak_tilt_deg, 90.0) << "the scripted hit rolls the vehicle over";
  EXPECT_LT(f.max_error_impact_deg, 5.0);
  EXPECT_GT(f.after_cycles, 100) << "the window after the impact must be judged";
  EXPECT_LT(f.max_error_after_deg, 2.0);
}

TEST(WallHitEstimation, HalfAMetrePerSecondTheSame) {
  const HitFigures f = runHit(QRECOVER_SCENARIOS "/wall_0p5.toml");
  ASSERT_GT(f.impact_s, 0.0);
  EXPECT_LT(f.max_error_impact_deg, 5.0);
  EXPECT_GT(f.after_cycles, 100);
  EXPECT_LT(f.max_error_after_deg, 2.0);
}

}  // namespace
