// The collision detector on synthetic signals: eq. 12 on the thrust-free residual, the hold that
// makes one impact one event and re-arms for the next, the strength figures, clipping, the lever
// arm, the filter's delay and its rejection of rotor vibration, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "estimation/CollisionDetector.hpp"
#include "tests/estimation/SyntheticImu.hpp"

namespace qrecover::estimation {
namespace {

using test::fromEulerDeg;

constexpr double kG = kGravity_m_s2;
constexpr double kMass = 0.536;
constexpr std::int64_t kDtNs = 1'000'000;  // 1 kHz

// A rigid body at attitude q holding thrust T along body -z, plus an external horizontal push
// (world, per unit mass): what a body-frame IMU at the CG reads.
ImuSample sampleOf(std::int64_t i, const Eigen::Quaterniond& q, double thrust_n,
                   const Eigen::Vector3d& push_world_m_s2 = Eigen::Vector3d::Zero()) {
  ImuSample s;
  s.time_ns = i * kDtNs;
  // f = R^T (a - g) with a = g + R (0, 0, -T/m) + push.
  s.accel_m_s2 = Eigen::Vector3d(0.0, 0.0, -thrust_n / kMass) + q.conjugate() * push_world_m_s2;
  return s;
}

// A half-sine pulse of `peak` [m/s^2] lasting `duration_ms`, starting at sample `start`.
double halfSine(std::int64_t i, std::int64_t start, double duration_ms, double peak) {
  const double t_ms = static_cast<double>(i - start);
  if (t_ms < 0.0 || t_ms > duration_ms) {
    return 0.0;
  }
  return peak * std::sin(std::numbers::pi * t_ms / duration_ms);
}

struct Pulse {
  std::int64_t start;
  double duration_ms;
  double peak_m_s2;
};

// Feeds n samples at hover, level, with the pulses pushing along -x (a wall to the north).
struct PulseRun {
  std::uint64_t events = 0;
  std::int64_t first_onset = -1;
  std::int64_t second_onset = -1;
  CollisionEvent first;
};

PulseRun runPulses(CollisionDetector& d, std::int64_t n, std::initializer_list<Pulse> pulses) {
  PulseRun r;
  const Eigen::Quaterniond level = Eigen::Quaterniond::Identity();
  for (std::int64_t i = 0; i < n; ++i) {
    double push = 0.0;
    for (const Pulse& p : pulses) {
      push += halfSine(i, p.start, p.duration_ms, p.peak_m_s2);
    }
    const CollisionState& st =
        d.update(sampleOf(i, level, kMass * kG, Eigen::Vector3d(-push, 0.0, 0.0)), level,
                 Eigen::Vector3d::Zero(), kMass * kG);
    if (st.detected) {
      ++r.events;
      (r.first_onset < 0 ? r.first_onset : r.second_onset) = i;
    }
    if (r.events == 1) {
      r.first = st.event;
    }
  }
  return r;
}

TEST(CollisionDetector, HoverIsQuiet) {
  CollisionDetector d;
  const Eigen::Quaterniond q = fromEulerDeg(0.0, 0.0, 37.0);
  for (std::int64_t i = 0; i < 1000; ++i) {
    const CollisionState& st =
        d.update(sampleOf(i, q, kMass * kG), q, Eigen::Vector3d::Zero(), kMass * kG);
    ASSERT_FALSE(st.active);
    ASSERT_LT(st.horizontal_residual_m_s2, 1e-9);
  }
  EXPECT_EQ(d.state().events, 0U);
  EXPECT_EQ(d.state().samples, 1000U);
}

TEST(CollisionDetector, ThrustIsRemovedAtAnyAttitude) {
  // 3 g of thrust tilted 60 deg accelerates the vehicle by 2.6 g horizontally: no collision. The
  // bare eq. 12 (thrust 0 given) sees it.
  const Eigen::Quaterniond q = fromEulerDeg(60.0, 0.0, 20.0);
  const double thrust = 3.0 * kMass * kG;
  CollisionDetector with_thrust;
  CollisionDetector without;
  for (std::int64_t i = 0; i < 200; ++i) {
    with_thrust.update(sampleOf(i, q, thrust), q, Eigen::Vector3d::Zero(), thrust);
    without.update(sampleOf(i, q, thrust), q, Eigen::Vector3d::Zero(), 0.0);
  }
  EXPECT_EQ(with_thrust.state().events, 0U);
  EXPECT_LT(with_thrust.state().horizontal_residual_m_s2, 1e-9);
  EXPECT_EQ(without.state().events, 1U);
  EXPECT_NEAR(without.state().horizontal_residual_m_s2, 3.0 * kG * std::sin(60.0 * test::kDeg),
              1e-6);
  // Inverted, the thrust points down: still removed.
  const Eigen::Quaterniond inverted = fromEulerDeg(180.0, 0.0, 0.0);
  CollisionDetector upside_down;
  for (std::int64_t i = 0; i < 200; ++i) {
    upside_down.update(sampleOf(i, inverted, thrust), inverted, Eigen::Vector3d::Zero(), thrust);
  }
  EXPECT_EQ(upside_down.state().events, 0U);
}

TEST(CollisionDetector, ThresholdIsOneGOfHorizontalResidual) {
  // A steady push just under and just over 1 g, in a diagonal world direction, rolled vehicle.
  const Eigen::Quaterniond q = fromEulerDeg(25.0, -10.0, 80.0);
  const Eigen::Vector3d diagonal = Eigen::Vector3d(1.0, 1.0, 0.0).normalized();
  for (const double scale : {0.98, 1.02}) {
    CollisionDetector d;
    for (std::int64_t i = 0; i < 100; ++i) {
      d.update(sampleOf(i, q, kMass * kG, scale * kG * diagonal), q, Eigen::Vector3d::Zero(),
               kMass * kG);
    }
    EXPECT_EQ(d.state().events, scale > 1.0 ? 1U : 0U) << scale;
  }
  // A vertical push is not eq. 12's business.
  CollisionDetector vertical;
  for (std::int64_t i = 0; i < 100; ++i) {
    vertical.update(sampleOf(i, q, kMass * kG, Eigen::Vector3d(0.0, 0.0, -5.0 * kG)), q,
                    Eigen::Vector3d::Zero(), kMass * kG);
  }
  EXPECT_EQ(vertical.state().events, 0U);
  EXPECT_NEAR(vertical.state().residual_world_m_s2.z(), -5.0 * kG, 1e-6);
}

TEST(CollisionDetector, AnImpactIsOneEventWithItsStrength) {
  // 10 ms half-sine of 15 g: delta_v = peak * 2 T / pi = 0.94 m/s.
  CollisionDetector d;
  const PulseRun r = runPulses(d, 300, {{100, 10.0, 15.0 * kG}});
  EXPECT_EQ(r.events, 1U);
  ASSERT_GE(r.first_onset, 100);
  const std::int64_t delay_ms = r.first_onset - 100;
  std::printf(
      "15 g 10 ms pulse: detected %lld ms after its start, peak %.1f m/s^2, delta_v %.3f "
      "m/s\n",
      static_cast<long long>(delay_ms), r.first.peak_m_s2, r.first.delta_v_m_s);
  EXPECT_LE(delay_ms, 2);  // sample 100 is the pulse's zero, 101 its first push
  EXPECT_NEAR(r.first.delta_v_m_s, 15.0 * kG * 0.010 * 2.0 / std::numbers::pi, 0.05);
  EXPECT_GT(r.first.peak_m_s2, 10.0 * kG);  // the filter passes most of the peak
  EXPECT_LT(r.first.peak_m_s2, 15.0 * kG);
  EXPECT_NEAR(r.first.direction_world.x(), -1.0, 1e-6);
  EXPECT_NEAR(r.first.direction_world.y(), 0.0, 1e-6);
  EXPECT_FALSE(r.first.strong);  // below the default 1.0 m/s
  EXPECT_EQ(r.first.onset_ns, r.first_onset * kDtNs);
  // It ended after the hold: 50 ms after the last sample above 1 g.
  EXPECT_GT(r.first.end_ns, r.first.onset_ns + 50 * kDtNs);
  EXPECT_LT(r.first.end_ns, r.first.onset_ns + 70 * kDtNs);
  EXPECT_FALSE(d.active());
  EXPECT_GE(r.first.samples_above, 8U);
}

TEST(CollisionDetector, ABounceWithinTheHoldIsTheSameEvent) {
  CollisionDetector d;
  const PulseRun r = runPulses(d, 300, {{100, 10.0, 8.0 * kG}, {130, 10.0, 4.0 * kG}});
  EXPECT_EQ(r.events, 1U);
  // Both pulses are in delta_v: 8 g and 4 g over 10 ms each.
  EXPECT_NEAR(r.first.delta_v_m_s, 12.0 * kG * 0.010 * 2.0 / std::numbers::pi, 0.05);
}

TEST(CollisionDetector, ASecondImpactAfterTheHoldIsDetectedAgain) {
  CollisionDetector d;
  const PulseRun r = runPulses(d, 400, {{100, 10.0, 8.0 * kG}, {200, 15.0, 20.0 * kG}});
  EXPECT_EQ(r.events, 2U);
  EXPECT_LE(r.second_onset - 200, 2);
  EXPECT_EQ(d.state().events, 2U);
  // The second event's figures are its own.
  EXPECT_NEAR(d.state().event.delta_v_m_s, 20.0 * kG * 0.015 * 2.0 / std::numbers::pi, 0.08);
  EXPECT_TRUE(d.strong());  // 1.87 m/s
  EXPECT_EQ(d.state().strong_events, 1U);
}

TEST(CollisionDetector, StrongOnDeltaVOrOnPeak) {
  CollisionDetectorConfig config;
  config.strong_delta_v_m_s = 0.5;
  CollisionDetector by_dv(config);
  bool edge_seen = false;
  const Eigen::Quaterniond level = Eigen::Quaterniond::Identity();
  for (std::int64_t i = 0; i < 200; ++i) {
    const double push = halfSine(i, 50, 10.0, 15.0 * kG);
    const CollisionState& st =
        by_dv.update(sampleOf(i, level, kMass * kG, Eigen::Vector3d(0.0, push, 0.0)), level,
                     Eigen::Vector3d::Zero(), kMass * kG);
    if (st.became_strong) {
      EXPECT_FALSE(edge_seen);
      edge_seen = true;
      EXPECT_GE(st.event.delta_v_m_s, 0.5);
      EXPECT_LT(st.event.delta_v_m_s, 0.7);  // decided during the pulse, not at its end
    }
  }
  EXPECT_TRUE(edge_seen);
  EXPECT_TRUE(by_dv.strong());
  EXPECT_NEAR(by_dv.state().event.direction_world.y(), 1.0, 1e-6);

  config = {};
  config.strong_peak_m_s2 = 5.0 * kG;
  CollisionDetector by_peak(config);
  runPulses(by_peak, 200, {{50, 10.0, 8.0 * kG}});
  EXPECT_TRUE(by_peak.strong());
  CollisionDetector weak;
  runPulses(weak, 200, {{50, 10.0, 8.0 * kG}});
  EXPECT_FALSE(weak.strong());
}

TEST(CollisionDetector, AClippedAccelerometerIsACollision) {
  // The clipped sample's residual is small (the axis that clipped is vertical here), yet it counts.
  CollisionDetector d;
  const Eigen::Quaterniond level = Eigen::Quaterniond::Identity();
  for (std::int64_t i = 0; i < 10; ++i) {
    ImuSample s = sampleOf(i, level, kMass * kG);
    s.accel_clipped = i == 5;
    const CollisionState& st = d.update(s, level, Eigen::Vector3d::Zero(), kMass * kG);
    EXPECT_EQ(st.detected, i == 5) << i;
    EXPECT_EQ(st.above_threshold, i == 5) << i;
    EXPECT_EQ(st.in_contact, i == 5) << i;
  }
  EXPECT_EQ(d.state().events, 1U);
  EXPECT_EQ(d.state().event.clipped_samples, 1U);
  EXPECT_EQ(d.state().clipped_samples, 1U);
  EXPECT_TRUE(d.active());
}

TEST(CollisionDetector, TheLeverArmIsCompensated) {
  // An IMU 6 cm off the CG on a vehicle spun up about x by alpha = A sin^2(pi t / T) (A =
  // 1500 rad/s^2, T = 30 ms: a smooth torque, as motor lag makes it) to 22.5 rad/s (1290 deg/s).
  // The attitude is held level (it only rotates the residual; this isolates the lever arm).
  const Eigen::Vector3d r_m(0.02, -0.05, -0.03);
  constexpr double kA = 1500.0;
  constexpr double kT = 0.030;
  CollisionDetectorConfig config;
  config.imu_position_m = r_m;
  CollisionDetector compensated(config);
  CollisionDetector ignored;
  double worst_compensated = 0.0;
  double worst_ignored = 0.0;
  double worst_alpha_error = 0.0;
  const Eigen::Quaterniond level = Eigen::Quaterniond::Identity();
  for (std::int64_t i = 0; i < 100; ++i) {
    const double t = std::clamp(static_cast<double>(i - 10) * 1e-3, 0.0, kT);
    const double s = std::sin(std::numbers::pi * t / kT);
    const Eigen::Vector3d a(kA * s * s, 0.0, 0.0);
    const Eigen::Vector3d w(
        kA * (t / 2.0 - kT / (4.0 * std::numbers::pi) * std::sin(2.0 * std::numbers::pi * t / kT)),
        0.0, 0.0);
    ImuSample sample = sampleOf(i, level, kMass * kG);
    sample.accel_m_s2 += a.cross(r_m) + w.cross(w.cross(r_m));
    const CollisionState& st = compensated.update(sample, level, w, kMass * kG);
    worst_compensated = std::max(worst_compensated, st.horizontal_residual_m_s2);
    worst_alpha_error = std::max(worst_alpha_error, (st.angular_accel_rad_s2 - a).norm());
    worst_ignored = std::max(worst_ignored,
                             ignored.update(sample, level, w, kMass * kG).horizontal_residual_m_s2);
  }
  std::printf(
      "lever arm: residual %.2f m/s^2 compensated (alpha error %.1f rad/s^2), %.2f m/s^2 "
      "ignored\n",
      worst_compensated, worst_alpha_error, worst_ignored);
  EXPECT_EQ(compensated.state().events, 0U);
  EXPECT_LT(worst_alpha_error, 0.02 * kA);
  EXPECT_LT(worst_compensated, 0.05 * kG);
  EXPECT_GT(worst_ignored, 2.0 * kG);
  EXPECT_EQ(ignored.state().events, 1U);
  EXPECT_NEAR(compensated.state().angular_accel_rad_s2.x(), 0.0, 1e-6);
}

TEST(CollisionDetector, TheFilterRejectsRotorVibration) {
  // 20 m/s^2 (2 g) of horizontal vibration at 475 Hz (full-throttle rotors aliased at 1 kHz) and
  // 1.6 m/s^2 at 140 Hz (hover): no event; the same 2 g at 20 Hz is a real push and is one.
  const auto peakOf = [](double freq_hz, double amp_m_s2) {
    CollisionDetector d;
    const Eigen::Quaterniond level = Eigen::Quaterniond::Identity();
    double peak = 0.0;
    for (std::int64_t i = 0; i < 1000; ++i) {
      const double t = static_cast<double>(i) * 1e-3;
      // Elliptic, as two counter-rotating rotor imbalances make it.
      const Eigen::Vector3d push(amp_m_s2 * std::sin(2.0 * std::numbers::pi * freq_hz * t),
                                 0.5 * amp_m_s2 * std::cos(2.0 * std::numbers::pi * freq_hz * t),
                                 0.0);
      const CollisionState& st = d.update(sampleOf(i, level, kMass * kG, push), level,
                                          Eigen::Vector3d::Zero(), kMass * kG);
      if (i > 20) {
        peak = std::max(peak, st.horizontal_residual_m_s2);
      }
    }
    return std::pair<double, std::uint64_t>(peak, d.state().events);
  };
  const auto [full, full_events] = peakOf(475.0, 20.0);
  const auto [hover, hover_events] = peakOf(140.0, 1.6);
  const auto [slow, slow_events] = peakOf(20.0, 20.0);
  std::printf(
      "vibration after the filter: 475 Hz 2 g -> %.2f m/s^2, 140 Hz 1.6 m/s^2 -> %.2f "
      "m/s^2, 20 Hz 2 g -> %.2f m/s^2\n",
      full, hover, slow);
  EXPECT_EQ(full_events, 0U);
  EXPECT_LT(full, 0.02 * kG);  // the bilinear stages' zero at 500 Hz
  EXPECT_EQ(hover_events, 0U);
  EXPECT_GT(slow, 1.8 * kG);
  EXPECT_EQ(slow_events, 1U);
}

TEST(CollisionDetector, BadTimeAndInputAreCountedAndSkipped) {
  CollisionDetector d;
  const Eigen::Quaterniond level = Eigen::Quaterniond::Identity();
  d.update(sampleOf(10, level, kMass * kG), level, Eigen::Vector3d::Zero(), kMass * kG);
  d.update(sampleOf(10, level, kMass * kG), level, Eigen::Vector3d::Zero(), kMass * kG);
  d.update(sampleOf(9, level, kMass * kG), level, Eigen::Vector3d::Zero(), kMass * kG);
  EXPECT_EQ(d.state().time_faults, 2U);
  EXPECT_EQ(d.state().time_ns, 10 * kDtNs);
  ImuSample bad = sampleOf(11, level, kMass * kG);
  bad.accel_m_s2.x() = std::numeric_limits<double>::quiet_NaN();
  d.update(bad, level, Eigen::Vector3d::Zero(), kMass * kG);
  d.update(sampleOf(11, level, kMass * kG), level, Eigen::Vector3d::Zero(),
           std::numeric_limits<double>::infinity());
  d.update(sampleOf(11, level, kMass * kG), Eigen::Quaterniond(0.0, 0.0, 0.0, 0.0),
           Eigen::Vector3d::Zero(), kMass * kG);
  EXPECT_EQ(d.state().invalid_inputs, 3U);
  EXPECT_EQ(d.state().samples, 6U);
  EXPECT_EQ(d.state().events, 0U);
  // A gap is counted and its rate step is no angular acceleration.
  d.update(sampleOf(200, level, kMass * kG), level, Eigen::Vector3d(5.0, 0.0, 0.0), kMass * kG);
  EXPECT_EQ(d.state().time_gaps, 1U);
  EXPECT_EQ(d.state().angular_accel_rad_s2, Eigen::Vector3d::Zero());
  EXPECT_EQ(d.state().time_ns, 200 * kDtNs);
  d.update(sampleOf(201, level, kMass * kG), level, Eigen::Vector3d(6.0, 0.0, 0.0), kMass * kG);
  EXPECT_NEAR(d.state().angular_accel_rad_s2.x(), 1000.0, 1e-6);
}

TEST(CollisionDetector, ResetEndsAnEventAndKeepsTheCounts) {
  CollisionDetector d;
  const Eigen::Quaterniond level = Eigen::Quaterniond::Identity();
  for (std::int64_t i = 0; i < 20; ++i) {
    d.update(sampleOf(i, level, kMass * kG, Eigen::Vector3d(0.0, 3.0 * kG, 0.0)), level,
             Eigen::Vector3d::Zero(), kMass * kG);
  }
  EXPECT_TRUE(d.active());
  d.reset();
  EXPECT_FALSE(d.active());
  EXPECT_EQ(d.state().events, 1U);
  // A sample older than before the reset is accepted: the time reference was forgotten too.
  const CollisionState& st =
      d.update(sampleOf(5, level, kMass * kG), level, Eigen::Vector3d::Zero(), kMass * kG);
  EXPECT_EQ(st.time_faults, 0U);
  EXPECT_FALSE(st.active);
  EXPECT_LT(st.horizontal_residual_m_s2, 1e-9);
}

}  // namespace
}  // namespace qrecover::estimation
