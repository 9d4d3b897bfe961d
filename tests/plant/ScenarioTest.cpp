// The scenario files: each shipped one loads, errors name file:line:column and key, and the
// scripted 2.0 m/s wall hit does what the paper's vehicle did (a hard hit that rolls it).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "tools/plant/GroundTruthCsv.hpp"
#include "tools/plant/Scenario.hpp"
#include "tools/plant/ScenarioPlant.hpp"

namespace qrecover::plant {
namespace {

std::string scenarioPath(const char* name) {
  return std::string(QRECOVER_SCENARIO_DIR) + "/" + name;
}

std::string errorOf(const std::string& text) {
  try {
    parseScenario(text, "bad.toml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Scenario, EveryShippedScenarioLoads) {
  for (const char* name : {"hover.toml",
                           "tilt_sweep.toml",
                           "wall_0p5.toml",
                           "wall_2p0.toml",
                           "wall_2p0_weak_motor.toml",
                           "wall_2p0_below_cg.toml",
                           "wall_2p0_prop_chipped.toml",
                           "release_inverted.toml",
                           "faults/esc_silent.toml",
                           "faults/esc_errors.toml",
                           "faults/esc_reboot.toml",
                           "faults/imu_frozen.toml",
                           "faults/imu_transfer_errors.toml",
                           "faults/imu_bad_headers.toml",
                           "faults/imu_overflow.toml",
                           "faults/imu_who_am_i.toml",
                           "faults/imu_clipping.toml",
                           "faults/imu_invalid_samples.toml",
                           "faults/can_error_frames.toml",
                           "faults/can_link_down.toml",
                           "faults/can_flood.toml",
                           "faults/can_flood_long.toml",
                           "faults/loop_stall.toml",
                           "faults/setpoint_stop.toml"}) {
    EXPECT_NO_THROW(loadScenario(scenarioPath(name))) << name;
  }
  const Scenario wall = loadScenario(scenarioPath("wall_2p0.toml"));
  EXPECT_EQ(wall.mode, RunMode::kFree);
  ASSERT_EQ(wall.walls.size(), 1U);
  EXPECT_EQ(wall.walls[0].normal, Eigen::Vector3d(-1.0, 0.0, 0.0));
  EXPECT_DOUBLE_EQ(wall.velocity_m_s.x(), 2.0);
  EXPECT_DOUBLE_EQ(wall.physics.contact.restitution, 0.5);
  EXPECT_DOUBLE_EQ(wall.impact_gap_m, 0.1);
  const Scenario hover = loadScenario(scenarioPath("hover.toml"));
  EXPECT_EQ(hover.mode, RunMode::kHover);
  EXPECT_NEAR(hover.attitude_rad.x(), 3.0 * kDegToRad, 1e-15);
  EXPECT_DOUBLE_EQ(hover.imu_odr_error_ppm, 100.0);
}

TEST(Scenario, FaultEventsAreReadInTimeOrderAndBadOnesNamed) {
  const Scenario s = parseScenario(
      "[[faults.event]]\nat_s = 1.5\nkind = \"esc_reboot\"\nmotor = 4\n"
      "[[faults.event]]\nat_s = 0.5\nkind = \"imu_transfer_errors\"\ncount = 7\n"
      "[[faults.event]]\nat_s = -3600\nkind = \"imu_who_am_i\"\nvalue = 0x12\n",
      "faults.toml");
  ASSERT_EQ(s.faults.size(), 3U);
  EXPECT_EQ(s.faults[0].kind, FaultKind::kImuWhoAmI);
  EXPECT_EQ(s.faults[0].value, 0x12);
  EXPECT_EQ(s.faults[1].kind, FaultKind::kImuTransferErrors);
  EXPECT_EQ(s.faults[1].count, 7);
  EXPECT_EQ(s.faults[2].kind, FaultKind::kEscReboot);
  EXPECT_EQ(s.faults[2].motor, 4);
  EXPECT_EQ(errorOf("[[faults.event]]\nkind = \"esc_exploded\"\n"),
            "bad.toml:2:8: faults.event.kind = \"esc_exploded\" is not allowed: allowed "
            "\"esc_silent\", \"esc_resume\", \"esc_errors\", \"esc_reboot\", \"imu_who_am_i\", "
            "\"imu_frozen\", \"imu_unfrozen\", \"imu_bad_headers\", \"imu_transfer_errors\", "
            "\"imu_overflow\", \"imu_clipping\", \"imu_invalid_samples\", \"can_error_frames\", "
            "\"can_link_down\", \"can_link_up\", \"can_flood\", \"setpoint_stop\", "
            "\"loop_stall\", \"motor_thrust\"");
  EXPECT_NE(errorOf("[[faults.event]]\nkind = \"esc_silent\"\nmotor = 5\n").find("motor = 5"),
            std::string::npos);
  EXPECT_NE(errorOf("[faults]\nevent = 3\n").find("array of tables"), std::string::npos);
}

TEST(Scenario, TheImperfectVehicleKeysAreReadAndRangeChecked) {
  const Scenario s = parseScenario(
      "[physics]\nmotor_thrust_scale = [1.0, 0.8, 1.0, 1.1]\ncg_offset_m = [0.01, -0.02, 0.005]\n"
      "ring_z_m = 0.04\n"
      "[[faults.event]]\nat_s = 0.25\nkind = \"motor_thrust\"\nmotor = 3\nscale = 0.6\n",
      "imperfect.toml");
  EXPECT_EQ(s.physics.motor_thrust_scale[1], 0.8);
  EXPECT_EQ(s.physics.motor_thrust_scale[3], 1.1);
  EXPECT_EQ(s.physics.cg_offset_body_m, Eigen::Vector3d(0.01, -0.02, 0.005));
  ASSERT_TRUE(s.physics.contact.ring_z_m.has_value());
  EXPECT_EQ(*s.physics.contact.ring_z_m, 0.04);
  ASSERT_EQ(s.faults.size(), 1U);
  EXPECT_EQ(s.faults[0].kind, FaultKind::kMotorThrust);
  EXPECT_EQ(s.faults[0].motor, 3);
  EXPECT_EQ(s.faults[0].scale, 0.6);
  EXPECT_EQ(s.faults[0].at_s, 0.25);
  // Unset: the rings in the rotor plane, nominal motors, the CG at the frame's centre.
  const Scenario plain = parseScenario("[run]\nduration_s = 1\n", "plain.toml");
  EXPECT_FALSE(plain.physics.contact.ring_z_m.has_value());
  EXPECT_EQ(plain.physics.motor_thrust_scale[0], 1.0);
  EXPECT_EQ(plain.physics.cg_offset_body_m, Eigen::Vector3d::Zero());

  EXPECT_EQ(errorOf("[physics]\nmotor_thrust_scale = [1.0, 0.2, 1.0, 1.0]\n"),
            "bad.toml:2:28: physics.motor_thrust_scale[1] = 0.2 is out of range: allowed 0.3..1.2");
  EXPECT_EQ(errorOf("[physics]\nmotor_thrust_scale = [1.0, 0.9]\n"),
            "bad.toml:2:22: physics.motor_thrust_scale must be an array of 4 numbers");
  EXPECT_EQ(errorOf("[physics]\ncg_offset_m = [0.0, 0.0, 0.08]\n"),
            "bad.toml:2:26: physics.cg_offset_m[2] = 0.08 is out of range: allowed -0.05..0.05");
  EXPECT_EQ(errorOf("[physics]\nring_z_m = 0.3\n"),
            "bad.toml:2:12: physics.ring_z_m = 0.3 is out of range: allowed -0.2..0.2");
  EXPECT_EQ(errorOf("[[faults.event]]\nkind = \"motor_thrust\"\nscale = 1.5\n"),
            "bad.toml:3:9: faults.event.scale = 1.5 is out of range: allowed 0..1.2");
  // A motor number is a whole number: 2.5 is not motor 2.
  EXPECT_EQ(errorOf("[[faults.event]]\nkind = \"motor_thrust\"\nmotor = 2.5\n"),
            "bad.toml:3:9: faults.event.motor must be an integer: allowed 1..4");
}

TEST(Scenario, MissingKeysTakeTheDefaults) {
  const Scenario s = parseScenario("", "empty.toml");
  EXPECT_EQ(s.mode, RunMode::kFree);
  EXPECT_DOUBLE_EQ(s.physics.mass.mass_kg, 0.536);
  EXPECT_DOUBLE_EQ(s.physics.contact.stiffness, 2.4e4);
  EXPECT_TRUE(s.ground);
  EXPECT_TRUE(s.walls.empty());
}

// What a new user met: an empty file or a directory ran as the default scene, and a fractional
// seed was silently truncated.
TEST(Scenario, AnEmptyFileADirectoryAndAFractionalSeedAreErrors) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("scenario_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path empty = dir / "empty.toml";
  std::ofstream(empty) << "# nothing but a comment\n";
  const auto messageOf = [](const std::string& path) {
    try {
      (void)loadScenario(path);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(messageOf(empty.string()),
            empty.string() + ": empty: a scenario file sets at least one table or key");
  EXPECT_EQ(messageOf(dir.string()),
            dir.string() + ": cannot read: is a directory, not a regular file");
  std::filesystem::remove_all(dir);
  EXPECT_EQ(errorOf("[imu]\nseed = 3.7\n"),
            "bad.toml:2:8: imu.seed must be an integer: allowed 0..9000000000000000");
}

TEST(Scenario, OutOfRangeValueNamesFileLineKeyAndRange) {
  EXPECT_EQ(errorOf("[physics]\ne = 1.4\n"),
            "bad.toml:2:5: physics.e = 1.4 is out of range: allowed 0.05..0.95");
  EXPECT_EQ(errorOf("[run]\nduration_s = \"long\"\n"),
            "bad.toml:2:14: run.duration_s must be a number");
  EXPECT_EQ(errorOf("[run]\nmode = \"loop\"\n"),
            "bad.toml:2:8: run.mode = \"loop\" is not allowed: allowed \"hover\", \"tilt_sweep\", "
            "\"free\"");
  EXPECT_EQ(errorOf("[initial]\nvelocity_m_s = [1.0, 2.0]\n"),
            "bad.toml:2:16: initial.velocity_m_s must be an array of 3 numbers");
}

TEST(Scenario, UnknownKeysAreErrors) {
  EXPECT_EQ(errorOf("[physics]\nstiffness = 1.0\n"), "bad.toml:2:1: unknown key physics.stiffness");
  EXPECT_EQ(errorOf("[bogus]\n"), "bad.toml:1:2: unknown key bogus");
  EXPECT_EQ(errorOf("[faults]\nmotor_out = 1\n"), "bad.toml:2:1: unknown key faults.motor_out");
  EXPECT_EQ(errorOf("[[scene.wall]]\npoint = [1, 0, 0]\n"),
            "bad.toml:2:1: unknown key scene.wall.point");
  // Every error of the file is reported.
  const std::string two = errorOf("[physics]\nmu = -1\nfoo = 2\n");
  EXPECT_NE(two.find("bad.toml:2:6: physics.mu = -1 is out of range: allowed 0..2"),
            std::string::npos)
      << two;
  EXPECT_NE(two.find("bad.toml:3:1: unknown key physics.foo"), std::string::npos) << two;
}

TEST(Scenario, SyntaxErrorsAndMissingFilesAreReported) {
  EXPECT_EQ(errorOf("[run\n").rfind("bad.toml:1:", 0), 0U);
  EXPECT_THROW(loadScenario("/no/such/scenario.toml"), ScenarioError);
}

struct HitSummary {
  bool contact = false;
  double peak_horizontal_accel = 0.0;  // world, CG [m/s^2]
  double peak_tilt_rad = 0.0;          // angle between body z and world z
  double vx_after_contact = 0.0;       // world x velocity when the first contact episode ended
  double peak_accel_meas = 0.0;        // horizontal specific force the IMU measured (rotated)
  int clipped_samples = 0;
};

HitSummary runWallHit(const char* file) {
  const Scenario s = loadScenario(scenarioPath(file));
  ScenarioPlant plant(s, 0);
  Quadrotor& quad = plant.quadrotor();
  HitSummary r;
  bool first_episode_over = false;
  for (std::int64_t t = 1'000'000; t <= plant.endNs(); t += 1'000'000) {
    plant.sampler().advanceTo(t, [&](const ImuMeasurement& m) {
      r.clipped_samples += m.accelClipped() ? 1 : 0;
      const Eigen::Vector3d f_world =
          quad.state().q_world_from_body * (s.imu.body_from_sensor * m.accel_m_s2);
      r.peak_accel_meas = std::max(r.peak_accel_meas, f_world.head<2>().norm());
    });
    const Eigen::Vector3d a = quad.acceleration().accel_world_m_s2;
    r.peak_horizontal_accel = std::max(r.peak_horizontal_accel, a.head<2>().norm());
    const Eigen::Matrix3d rot = quad.state().q_world_from_body.toRotationMatrix();
    r.peak_tilt_rad = std::max(r.peak_tilt_rad, std::acos(std::clamp(rot(2, 2), -1.0, 1.0)));
    if (quad.contactActive()) {
      r.contact = true;
    } else if (r.contact && !first_episode_over) {
      first_episode_over = true;
      r.vx_after_contact = quad.state().velocity_m_s.x();
    }
  }
  std::printf(
      "%s: peak horizontal accel %.1f m/s^2 (%.1f g), IMU-measured %.1f m/s^2, %d clipped "
      "samples, peak tilt %.0f deg, vx after contact %.2f m/s\n",
      file, r.peak_horizontal_accel, r.peak_horizontal_accel / kStandardGravity, r.peak_accel_meas,
      r.clipped_samples, r.peak_tilt_rad / kDegToRad, r.vx_after_contact);
  return r;
}

TEST(WallHit, TwoMetresPerSecondHitsHardAndRollsTheVehicle) {
  const HitSummary r = runWallHit("wall_2p0.toml");
  EXPECT_TRUE(r.contact);
  EXPECT_GT(r.peak_horizontal_accel, 1.0 * kStandardGravity);  // the paper's detection threshold
  EXPECT_GT(r.peak_accel_meas, 1.0 * kStandardGravity);
  EXPECT_LT(r.vx_after_contact, 0.0);            // it rebounds away from the wall
  EXPECT_GT(r.peak_tilt_rad, 90.0 * kDegToRad);  // rolled far past the vertical
}

TEST(WallHit, HalfAMetrePerSecondHitsAndTilts) {
  const HitSummary r = runWallHit("wall_0p5.toml");
  EXPECT_TRUE(r.contact);
  EXPECT_GT(r.peak_horizontal_accel, 1.0 * kStandardGravity);
  EXPECT_LT(r.vx_after_contact, 0.0);
  EXPECT_GT(r.peak_tilt_rad, 10.0 * kDegToRad);
}

TEST(GroundTruthCsv, WritesAHeaderAndOneRowPerMillisecond) {
  const Scenario s = loadScenario(scenarioPath("wall_2p0.toml"));
  ScenarioPlant plant(s, 0);
  std::FILE* out = std::tmpfile();
  ASSERT_NE(out, nullptr);
  GroundTruthCsv csv(out);
  csv.writeHeader();
  int rows = 0;
  for (std::int64_t t = 0; t <= 10'000'000; t += 250'000) {  // 4 kHz calls, 1 kHz rows
    plant.sampler().advanceTo(t, [](const ImuMeasurement&) {});
    rows += csv.writeIfDue(t, plant.quadrotor()) ? 1 : 0;
  }
  EXPECT_EQ(rows, 11);
  std::rewind(out);
  char line[1024];
  ASSERT_NE(std::fgets(line, sizeof line, out), nullptr);
  const std::string header(line);
  EXPECT_EQ(header.rfind("time_ns,x_m,y_m,z_m,", 0), 0U);
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 32);
  ASSERT_NE(std::fgets(line, sizeof line, out), nullptr);
  const std::string first(line);
  EXPECT_EQ(first.rfind("0,", 0), 0U);
  EXPECT_EQ(std::count(first.begin(), first.end(), ','), 32);
  std::fclose(out);
}

}  // namespace
}  // namespace qrecover::plant
