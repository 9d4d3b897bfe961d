// After a hit the estimate must stay with the truth while the loop flies on: a gentle hit of an
// imperfect vehicle (draw 392 of the imperfect-vehicle sweep, seed 1, written out here: 0.93
// m/s at 25 deg, 6 % heavier than the config, its CG 7 mm forward). The estimator once ended the
// hit's rejection with Mahony's boost, which pulled the tilt onto the thrust axis while the
// vehicle still leaned from the hit: the estimate read level, the loop held the true lean, and
// the vehicle ended the 3 s at 4.4 deg true tilt, 6.6 deg off the estimate at worst, never back in
// the target set (189 of the sweep's 196 failures ended off level like this). The tilt error is the
// angle between the true and the estimated down in body axes: blind to the estimator's yaw
// frame, whose origin is the heading at its start.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tools/montecarlo/Envelope.hpp"
#include "tools/sim/Experiment.hpp"

namespace qrecover::montecarlo {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

EnvelopeSample gentleHitOfAHeavyVehicle() {
  EnvelopeSample s;
  s.index = 392;
  s.speed_m_s = 0.9329;
  s.incidence_deg = 25.363;
  s.rotor_plane_z_m = -0.0430;
  s.yaw_deg = 119.53;
  s.lead_s = 0.1319;
  s.stiffness_n_m = 25181.0;
  s.restitution = 0.384;
  s.friction = 0.111;
  s.inertia_scale = {0.975, 1.055, 0.858};
  s.tau_up_scale = 0.941;
  s.tau_down_scale = 0.863;
  s.imu_odr_error_ppm = -213.0;
  s.weak_motor = 3;
  s.weak_motor_scale = 0.9902;
  s.mass_scale = 1.0629;
  s.cg_offset_m = {0.0067, 0.0037, 0.0016};
  s.hit_height_m = 0.0233;
  return s;
}

double tiltErrorDeg(const Eigen::Quaterniond& truth, const Eigen::Quaterniond& estimate) {
  const Eigen::Vector3d a = truth.conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d b = estimate.conjugate() * Eigen::Vector3d::UnitZ();
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kRadToDeg;
}

TEST(AfterTheHit, TheEstimateStaysWithTheTruthAndTheVehicleLevels) {
  sim::ExperimentSpec spec;
  spec.config = strategyConfig(true);
  spec.scenario = collisionScenario(gentleHitOfAHeavyVehicle());
  Eigen::Quaterniond truth = Eigen::Quaterniond::Identity();
  bool hit = false;
  double max_error_deg = 0.0;
  spec.on_step = [&](std::int64_t /*time_ns*/, const plant::Quadrotor& quad) {
    truth = quad.state().q_world_from_body;
    hit = hit || quad.contactActive();
  };
  spec.on_record = [&](const daemon::Record& r) {
    if (r.kind != daemon::Record::Kind::kCycle || !hit) {
      return;
    }
    const auto& q = r.cycle.attitude_wxyz;
    max_error_deg =
        std::max(max_error_deg, tiltErrorDeg(truth, Eigen::Quaterniond(q[0], q[1], q[2], q[3])));
  };
  const sim::ExperimentResult result = sim::runExperiment(spec);
  std::printf(
      "after the hit: largest tilt error %.2f deg, in the target set %.3f s after the "
      "impact, %.2f deg true tilt at the end (%s)\n",
      max_error_deg, result.time_to_target_s, result.end_tilt_deg, result.modeSequence().c_str());
  ASSERT_TRUE(result.impact);
  EXPECT_LT(max_error_deg, 2.0);
  EXPECT_TRUE(result.recovered);
  EXPECT_LT(result.end_tilt_deg, 3.0);
}

}  // namespace
}  // namespace qrecover::montecarlo
