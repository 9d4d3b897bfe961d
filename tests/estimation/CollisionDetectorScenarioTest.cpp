// The collision detector on the plant (tools/plant/): the shipped wall hits are detected within a
// few milliseconds of the first contact, once each, the 2.0 m/s one strong and the 0.5 m/s one
// not; a second wall is a second event; and no run without a collision raises one: prescribed
// hover and tilt sweep with the rotors' vibration, a tilted free flight whose thrust steps from
// idle to full and back, full-rate rolls with the IMU off the centre of mass, and a noisy IMU.
//
// Every run feeds a real AttitudeEstimator (flagged by the detector, as the loop will) from the
// IMU model at 1 kHz through ImuMounting, and the detector the estimate and the collective thrust
// of the plant's motor speeds (T = kT w^2, what the ESCs report). The figures are printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "estimation/AttitudeEstimator.hpp"
#include "estimation/CollisionDetector.hpp"
#include "estimation/ImuMounting.hpp"
#include "tools/plant/Scenario.hpp"
#include "tools/plant/ScenarioPlant.hpp"

namespace qrecover::estimation {
namespace {

using plant::ImuMeasurement;
using plant::Quadrotor;
using plant::Scenario;
using plant::ScenarioPlant;

constexpr double kG = kGravity_m_s2;
constexpr std::int64_t kPlantStepNs = 250'000;  // contact onsets resolved to 0.25 ms

std::string scenarioPath(const char* name) {
  return std::string(QRECOVER_SCENARIO_DIR) + "/" + name;
}

struct Episode {  // one contact episode of the plant (any plane)
  std::int64_t start_ns = 0;
  std::int64_t end_ns = 0;
  bool wall = false;  // the contact force was mostly horizontal
  double peak_force_n = 0.0;
};

struct Detection {
  std::int64_t onset_ns = 0;
  CollisionEvent final;  // the event as it ended (or at the end of the run)
};

struct RunResult {
  std::vector<Episode> episodes;
  std::vector<Detection> detections;
  double peak_residual_m_s2 = 0.0;   // largest horizontal residual of the run
  double peak_bare_eq12_m_s2 = 0.0;  // || [R f + g]_xy ||, the paper's eq. 11-12 without thrust
  double peak_rate_deg_s = 0.0;
  double peak_tilt_deg = 0.0;
  double peak_thrust_n = 0.0;
  std::uint64_t clipped = 0;
  std::uint64_t samples = 0;
};

using CommandSchedule = std::function<std::array<double, 4>(double t_s)>;

double tiltDeg(const Eigen::Quaterniond& q) {
  const double c = (q * Eigen::Vector3d::UnitZ()).z();
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
}

RunResult run(Scenario s, const CollisionDetectorConfig& config = {},
              const CommandSchedule& schedule = nullptr) {
  // The scripted hits (motors at a fixed command, no controller) were laid out for a plant
  // without rotor drag: with it, the free tumble at hover thrust after the 2 m/s hit drifts back
  // into the wall three more times. What is tested is the detector on the hit, not that tumble.
  s.physics.drag.rotor_n_per_rad_s_m_s = 0.0;
  ScenarioPlant plant(s, 0);
  Quadrotor& quad = plant.quadrotor();
  const ImuMounting mounting(s.imu.body_from_sensor, Eigen::Vector3d::Zero(),
                             Eigen::Vector3d::Ones());
  AttitudeEstimator estimator;
  // As the daemon does after the gyro calibration at rest: the attitude and the bias known.
  estimator.reset(quad.state().q_world_from_body, s.imu.body_from_sensor * s.imu.gyro_bias_rad_s);
  CollisionDetector detector(config);
  const double kt = s.physics.motor.thrustCoefficient();
  RunResult r;

  const auto on_sample = [&](const ImuMeasurement& m) {
    const ImuSample sample = mounting.toBodySample(m.time_ns, m.accel_m_s2, m.gyro_rad_s,
                                                   m.accelClipped(), m.gyroClipped());
    const AttitudeEstimate& est = estimator.update(sample, detector.active());
    double thrust_n = 0.0;
    for (const double w : quad.motorSpeedsRadS()) {
      thrust_n += kt * w * w;
    }
    const CollisionState& st = detector.update(sample, est, thrust_n);
    if (st.detected) {
      r.detections.push_back({st.event.onset_ns, st.event});
    }
    if (!r.detections.empty() && r.detections.back().onset_ns == st.event.onset_ns) {
      r.detections.back().final = st.event;
    }
    r.peak_residual_m_s2 = std::max(r.peak_residual_m_s2, st.horizontal_residual_m_s2);
    const Eigen::Vector3d bare =
        est.q_world_from_body * sample.accel_m_s2 + Eigen::Vector3d(0.0, 0.0, kG);
    r.peak_bare_eq12_m_s2 = std::max(r.peak_bare_eq12_m_s2, bare.head<2>().norm());
    r.peak_rate_deg_s =
        std::max(r.peak_rate_deg_s, quad.state().rate_rad_s.norm() * 180.0 / 3.14159265358979);
    r.peak_tilt_deg = std::max(r.peak_tilt_deg, tiltDeg(quad.state().q_world_from_body));
    r.peak_thrust_n = std::max(r.peak_thrust_n, thrust_n);
    r.clipped = st.clipped_samples;
    r.samples = st.samples;
  };

  bool in_contact = false;
  for (std::int64_t t = kPlantStepNs; t <= plant.endNs(); t += kPlantStepNs) {
    if (schedule) {
      quad.setMotorCommands(schedule(static_cast<double>(t) * 1e-9));
    }
    plant.sampler().advanceTo(t, on_sample);
    if (quad.contactActive()) {
      const Eigen::Vector3d f = quad.contactForceWorldN();
      if (!in_contact) {
        r.episodes.push_back({t, 0, f.head<2>().norm() > std::abs(f.z()), 0.0});
      }
      r.episodes.back().peak_force_n = std::max(r.episodes.back().peak_force_n, f.norm());
      r.episodes.back().end_ns = t;
    }
    in_contact = quad.contactActive();
  }
  return r;
}

void print(const char* name, const RunResult& r) {
  std::printf(
      "%s: %zu contact episode(s), %zu event(s), peak residual %.2f m/s^2 (%.2f g), "
      "bare eq. 12 %.2f g, peak rate %.0f deg/s, peak tilt %.0f deg, peak thrust %.1f N, "
      "%llu clipped of %llu samples\n",
      name, r.episodes.size(), r.detections.size(), r.peak_residual_m_s2, r.peak_residual_m_s2 / kG,
      r.peak_bare_eq12_m_s2 / kG, r.peak_rate_deg_s, r.peak_tilt_deg, r.peak_thrust_n,
      static_cast<unsigned long long>(r.clipped), static_cast<unsigned long long>(r.samples));
  for (const Episode& e : r.episodes) {
    std::printf("  contact %s %.2f-%.2f ms, peak %.1f N\n", e.wall ? "wall  " : "ground",
                static_cast<double>(e.start_ns) * 1e-6, static_cast<double>(e.end_ns) * 1e-6,
                e.peak_force_n);
  }
  for (const Detection& d : r.detections) {
    std::printf(
        "  event at %.2f ms, ended %.2f ms: peak %.1f m/s^2 (%.1f g), delta_v %.3f m/s, "
        "direction (%.3f, %.3f), %u above, %u clipped, %s\n",
        static_cast<double>(d.onset_ns) * 1e-6, static_cast<double>(d.final.end_ns) * 1e-6,
        d.final.peak_m_s2, d.final.peak_m_s2 / kG, d.final.delta_v_m_s, d.final.direction_world.x(),
        d.final.direction_world.y(), d.final.samples_above, d.final.clipped_samples,
        d.final.strong ? "STRONG" : "weak");
  }
}

// Every wall contact episode is detected within 5 ms of its start and is one event; returns the
// events that belong to wall episodes.
std::vector<Detection> expectWallHitsDetected(const RunResult& r, std::int64_t max_delay_ns) {
  std::vector<Detection> hits;
  for (const Episode& e : r.episodes) {
    if (!e.wall) {
      continue;
    }
    // The onset may come at most a sample before the 0.25 ms contact step that saw it start.
    const auto it = std::find_if(r.detections.begin(), r.detections.end(), [&](const Detection& d) {
      return d.onset_ns >= e.start_ns - kPlantStepNs && d.onset_ns <= e.start_ns + max_delay_ns;
    });
    const bool part_of_earlier =
        std::any_of(r.detections.begin(), r.detections.end(), [&](const Detection& d) {
          return d.onset_ns < e.start_ns - kPlantStepNs &&
                 (d.final.end_ns == 0 || d.final.end_ns >= e.start_ns);
        });
    if (part_of_earlier) {
      continue;  // a re-contact within an event in progress: the same impact
    }
    EXPECT_NE(it, r.detections.end()) << "wall contact at " << e.start_ns << " ns not detected";
    if (it == r.detections.end()) {
      continue;
    }
    std::printf("  wall contact at %.2f ms detected after %.2f ms\n",
                static_cast<double>(e.start_ns) * 1e-6,
                static_cast<double>(it->onset_ns - e.start_ns) * 1e-6);
    hits.push_back(*it);
    // One event: no other onset during the episode or its hold.
    const std::int64_t until = e.end_ns + 50'000'000;
    const auto others = std::count_if(
        r.detections.begin(), r.detections.end(),
        [&](const Detection& d) { return d.onset_ns > it->onset_ns && d.onset_ns <= until; });
    EXPECT_EQ(others, 0) << "the wall contact at " << e.start_ns << " ns made more than one event";
  }
  return hits;
}

TEST(CollisionDetectorScenario, WallHitAt0p5IsDetectedOnceAndWeak) {
  const RunResult r = run(plant::loadScenario(scenarioPath("wall_0p5.toml")));
  print("wall_0p5", r);
  const std::vector<Detection> hits = expectWallHitsDetected(r, 5'000'000);
  ASSERT_EQ(hits.size(), 1U);
  // The first event is the wall hit; any later one must be a contact of its own: with no
  // controller the roll the hit starts carries the vehicle over and into the ground.
  ASSERT_GE(r.detections.size(), 1U);
  for (std::size_t i = 1; i < r.detections.size(); ++i) {
    const std::int64_t onset = r.detections[i].onset_ns;
    const bool has_contact =
        std::any_of(r.episodes.begin(), r.episodes.end(), [&](const Episode& c) {
          return onset >= c.start_ns - kPlantStepNs && onset <= c.end_ns + 5'000'000;
        });
    EXPECT_TRUE(has_contact) << "event at " << onset << " ns without a contact";
  }
  const CollisionEvent& e = hits.front().final;
  EXPECT_FALSE(e.strong);
  EXPECT_GT(e.peak_m_s2, 5.0 * kG);
  // delta_v = (1 + e) v = about 0.7 m/s for a bounce at e = 0.5; the rebound 0.24 m/s.
  EXPECT_GT(e.delta_v_m_s, 0.5);
  EXPECT_LT(e.delta_v_m_s, 0.8);
  // The wall at x = 1 faces -x: the push is south.
  EXPECT_LT(e.direction_world.x(), -0.95);
  EXPECT_GT(e.end_ns, e.onset_ns);
}

TEST(CollisionDetectorScenario, WallHitAt2p0IsDetectedOnceAndStrong) {
  const RunResult r = run(plant::loadScenario(scenarioPath("wall_2p0.toml")));
  print("wall_2p0", r);
  const std::vector<Detection> hits = expectWallHitsDetected(r, 5'000'000);
  ASSERT_EQ(hits.size(), 1U);
  const CollisionEvent& e = hits.front().final;
  EXPECT_TRUE(e.strong);
  EXPECT_GT(e.clipped_samples, 0U);  // the IMU clips at 16 g: a lower bound
  EXPECT_GT(e.delta_v_m_s, 1.1);
  EXPECT_LT(e.direction_world.x(), -0.95);
  // The first event is the wall hit; any later one must be a contact of its own (the landing).
  for (std::size_t i = 1; i < r.detections.size(); ++i) {
    const std::int64_t onset = r.detections[i].onset_ns;
    const bool has_contact =
        std::any_of(r.episodes.begin(), r.episodes.end(), [&](const Episode& c) {
          return onset >= c.start_ns - kPlantStepNs && onset <= c.end_ns + 5'000'000;
        });
    EXPECT_TRUE(has_contact) << "event at " << onset << " ns without a contact";
  }
}

TEST(CollisionDetectorScenario, SecondWallIsASecondEvent) {
  // The 2.0 m/s hit bounces the vehicle back at about 1 m/s into a second wall 0.35 m behind.
  Scenario s = plant::loadScenario(scenarioPath("wall_2p0.toml"));
  s.walls.push_back(plant::Scene::wall(Eigen::Vector3d(0.45, 0.0, 0.0), Eigen::Vector3d::UnitX()));
  s.ground = false;
  s.duration_s = 1.0;
  const RunResult r = run(s);
  print("two walls", r);
  const std::vector<Detection> hits = expectWallHitsDetected(r, 5'000'000);
  ASSERT_GE(hits.size(), 2U);
  EXPECT_LT(hits[0].final.direction_world.x(), -0.9);  // pushed south by the first wall
  EXPECT_GT(hits[1].final.direction_world.x(), 0.9);   // pushed north by the second
  EXPECT_GT(hits[1].onset_ns - hits[0].final.end_ns, 0);
}

TEST(CollisionDetectorScenario, NoEventInPrescribedHoverWithVibration) {
  const RunResult r = run(plant::loadScenario(scenarioPath("hover.toml")));
  print("hover", r);
  EXPECT_TRUE(r.episodes.empty());
  EXPECT_TRUE(r.detections.empty());
  EXPECT_GT(r.samples, 9'000U);
  EXPECT_LT(r.peak_residual_m_s2, 0.3 * kG);
}

TEST(CollisionDetectorScenario, NoEventInPrescribedTiltSweep) {
  // Kinematic: the motion holds the position while the hover thrust tilts 30 deg, which no real
  // thrust could; the residual keeps g sin(tilt) (up to about 0.6 g) of that. Still no event.
  const RunResult r = run(plant::loadScenario(scenarioPath("tilt_sweep.toml")));
  print("tilt_sweep", r);
  EXPECT_TRUE(r.detections.empty());
  EXPECT_GT(r.peak_tilt_deg, 30.0);
}

Scenario freeFlight() {
  Scenario s = plant::parseScenario("[run]\nmode = \"free\"\n", "free.toml");
  s.ground = false;
  s.position_m = Eigen::Vector3d(0.0, 0.0, -500.0);
  return s;
}

TEST(CollisionDetectorScenario, NoEventWhenTheThrustStepsIdleToFullAndBackTilted) {
  // Tilted 30 deg, no torque: the vehicle keeps its tilt and the thrust accelerates it sideways by
  // up to 6 g, which the bare eq. 12 would take for a collision; the residual does not.
  Scenario s = freeFlight();
  s.duration_s = 1.0;
  s.attitude_rad = Eigen::Vector3d(30.0, 0.0, 0.0) * plant::kDegToRad;
  const double hover = plant::hoverCommand(s.physics, 16.8);
  const CommandSchedule steps = [hover](double t) {
    const double c = t < 0.2 ? hover : t < 0.4 ? 0.06 : t < 0.55 ? 1.0 : t < 0.75 ? 0.06 : hover;
    return std::array<double, 4>{c, c, c, c};
  };
  const RunResult r = run(s, {}, steps);
  print("thrust steps, 30 deg tilt", r);
  EXPECT_TRUE(r.episodes.empty());
  EXPECT_TRUE(r.detections.empty());
  EXPECT_GT(r.peak_thrust_n, 50.0);
  EXPECT_GT(r.peak_bare_eq12_m_s2, 3.0 * kG);  // the bare eq. 12 would fire
  EXPECT_LT(r.peak_residual_m_s2, 0.5 * kG);
}

// Rolls right at full differential thrust to about 720 deg/s, holds the rate through two turns,
// and stops it; then the same to the left.
std::array<double, 4> rollCommands(double t, double hover) {
  // Motors 2 and 3 (index 1, 2) are on the left: more thrust there rolls right (+x).
  const auto differential = [](double left, double right) {
    return std::array<double, 4>{right, left, left, right};
  };
  if (t < 0.1) {
    return differential(hover, hover);
  }
  if (t < 0.13) {
    return differential(0.7, 0.06);
  }
  if (t < 0.6) {
    return differential(hover, hover);
  }
  if (t < 0.63) {
    return differential(0.06, 0.7);  // stops the roll
  }
  if (t < 0.7) {
    return differential(hover, hover);
  }
  if (t < 0.73) {
    return differential(0.06, 0.7);  // rolls left
  }
  if (t < 1.2) {
    return differential(hover, hover);
  }
  if (t < 1.23) {
    return differential(0.7, 0.06);
  }
  return differential(hover, hover);
}

TEST(CollisionDetectorScenario, NoEventInFullRateRollsWithTheImuOffTheCentreOfMass) {
  Scenario s = freeFlight();
  s.duration_s = 1.5;
  s.imu.lever_arm_body_m = Eigen::Vector3d(0.03, -0.04, -0.02);
  const double hover = plant::hoverCommand(s.physics, 16.8);
  const CommandSchedule rolls = [hover](double t) { return rollCommands(t, hover); };
  CollisionDetectorConfig config;
  config.imu_position_m = s.imu.lever_arm_body_m;
  const RunResult r = run(s, config, rolls);
  print("full-rate rolls, lever arm compensated", r);
  EXPECT_TRUE(r.detections.empty());
  EXPECT_GT(r.peak_rate_deg_s, 700.0);
  EXPECT_GT(r.peak_tilt_deg, 170.0);
  EXPECT_LT(r.peak_residual_m_s2, 0.5 * kG);
  // Without the lever arm the same IMU reads the centripetal and angular accelerations of its
  // 5 cm offset: the compensation is what keeps these rolls quiet.
  const RunResult uncompensated = run(s, {}, rolls);
  print("full-rate rolls, lever arm ignored", uncompensated);
  EXPECT_GT(uncompensated.peak_residual_m_s2, 1.0 * kG);
}

TEST(CollisionDetectorScenario, NoEventWithTenTimesTheSensorNoiseAndTripleVibration) {
  Scenario s = plant::loadScenario(scenarioPath("hover.toml"));
  s.imu.accel_noise_density_m_s2_rthz *= 10.0;
  s.imu.gyro_noise_density_rad_s_rthz *= 10.0;
  s.imu.vibration_accel_m_s2_at_max_speed *= 3.0;
  s.imu_seed = 99;
  const RunResult r = run(s);
  print("hover, 10x noise, 3x vibration", r);
  EXPECT_TRUE(r.detections.empty());
  EXPECT_LT(r.peak_residual_m_s2, 0.5 * kG);
}

TEST(CollisionDetectorScenario, NoEventInFullThrottleClimbWithTripleVibration) {
  // The worst vibration: all four rotors near full speed, 3x the default imbalance.
  Scenario s = freeFlight();
  s.duration_s = 0.5;
  s.imu.vibration_accel_m_s2_at_max_speed *= 3.0;
  const CommandSchedule full = [](double) { return std::array<double, 4>{1.0, 1.0, 1.0, 1.0}; };
  const RunResult r = run(s, {}, full);
  print("full throttle, 3x vibration", r);
  EXPECT_TRUE(r.detections.empty());
  EXPECT_GT(r.peak_bare_eq12_m_s2, 1.0 * kG);  // unfiltered, the vibration alone passes 1 g
}

}  // namespace
}  // namespace qrecover::estimation
