// The hybrid collision-recovery automaton (control/FlightModes): every edge of the table, the
// guards, the timeouts, the target set's dwell, a second impact during recovery, and the tilt
// coordinates the guard works in.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "control/FlightModes.hpp"

namespace qrecover::control {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr std::int64_t kMs = 1'000'000;

/// A guard that holds or not, as the test says.
class FixedGuard final : public ReachabilityGuard {
 public:
  double value(const GuardState& /*state*/) const noexcept override { return value_; }
  bool covers(const GuardState& /*state*/) const noexcept override { return covers_; }
  double value_ = 1.0;
  bool covers_ = true;
};

GuardState level() {
  return GuardState{};
}
GuardState rolled(double tilt_deg, double rate_deg_s) {
  GuardState s;
  s.tilt_rad = {tilt_deg * kDeg, 0.0};
  s.rate_rad_s = {rate_deg_s * kDeg, 0.0};
  return s;
}

struct Rig {
  FixedGuard guard;
  FlightModes modes{FlightModesConfig{}, guard};
  std::int64_t t = 0;
  ModeTransition step(bool detected, bool contact, bool strong, const GuardState& s) {
    t += kMs;
    return modes.step({.now_ns = t,
                       .collision_detected = detected,
                       .contact_active = contact,
                       .strong_collision = strong,
                       .state = s});
  }
};

TEST(FlightModes, AWeakCollisionGoesStraightToRecoveryThenNormal) {
  Rig r;
  EXPECT_EQ(r.step(false, false, false, level()).cause, ModeCause::kNone);
  const ModeTransition hit = r.step(true, true, false, rolled(10, 200));
  EXPECT_EQ(hit.from, FlightMode::kNormal);
  EXPECT_EQ(hit.to, FlightMode::kCollision);
  EXPECT_EQ(hit.cause, ModeCause::kCollisionDetected);
  EXPECT_TRUE(r.modes.accelerometerUntrusted());
  EXPECT_EQ(r.step(false, true, false, rolled(20, 200)).cause, ModeCause::kNone);
  const ModeTransition ended = r.step(false, false, false, rolled(25, 200));
  EXPECT_EQ(ended.to, FlightMode::kRecovery);
  EXPECT_EQ(ended.cause, ModeCause::kContactEnded);
  // In the target set (3 deg, 15 deg/s) for the 50 ms dwell: NORMAL on the cycle 50 ms after
  // the first one inside.
  for (int i = 0; i < 50; ++i) {
    EXPECT_EQ(r.step(false, false, false, rolled(2, 10)).cause, ModeCause::kNone) << i;
  }
  const ModeTransition done = r.step(false, false, false, rolled(2, 10));
  EXPECT_EQ(done.to, FlightMode::kNormal);
  EXPECT_EQ(done.cause, ModeCause::kTargetReached);
  EXPECT_FALSE(r.modes.accelerometerUntrusted());
}

TEST(FlightModes, LeavingTheTargetSetRestartsTheDwell) {
  Rig r;
  r.step(true, true, false, level());
  r.step(false, false, false, level());
  ASSERT_EQ(r.modes.mode(), FlightMode::kRecovery);
  for (int i = 0; i < 40; ++i) {
    r.step(false, false, false, rolled(1, 5));
  }
  r.step(false, false, false, rolled(1, 20));  // 20 deg/s: out of the set
  for (int i = 0; i < 50; ++i) {
    r.step(false, false, false, rolled(1, 5));
  }
  EXPECT_EQ(r.modes.mode(), FlightMode::kRecovery);
  r.step(false, false, false, rolled(1, 5));
  EXPECT_EQ(r.modes.mode(), FlightMode::kNormal);
}

TEST(FlightModes, RecoveryEndsOnlyOnceTheDescentIsStopped) {
  Rig r;
  r.step(true, true, false, level());
  r.step(false, false, false, level());
  ASSERT_EQ(r.modes.mode(), FlightMode::kRecovery);
  const auto falling = [&](double descent_m_s) {
    r.t += kMs;
    return r.modes.step({.now_ns = r.t, .state = rolled(1, 5), .descent_m_s = descent_m_s});
  };
  for (int i = 0; i < 200; ++i) {
    falling(2.0);  // level and still, but falling at 2 m/s
  }
  EXPECT_EQ(r.modes.mode(), FlightMode::kRecovery);
  for (int i = 0; i < 50; ++i) {
    falling(0.4);
  }
  EXPECT_EQ(falling(0.4).to, FlightMode::kNormal);
}

TEST(FlightModes, AStrongCollisionIdlesUntilTheGuardHoldsAndContactEnded) {
  Rig r;
  r.step(true, true, true, level());
  const ModeTransition idle = r.step(false, false, true, rolled(60, 300));
  EXPECT_EQ(idle.to, FlightMode::kIdling);
  // The guard alone is not enough while contact goes on, nor contact's end without the guard.
  r.guard.value_ = -0.5;
  EXPECT_EQ(r.step(false, true, true, rolled(90, 200)).cause, ModeCause::kNone);
  r.guard.value_ = 0.5;
  EXPECT_EQ(r.step(false, false, true, rolled(100, 200)).cause, ModeCause::kNone);
  EXPECT_DOUBLE_EQ(r.modes.guardValue(), 0.5);
  r.guard.value_ = -0.25;
  const ModeTransition go = r.step(false, false, true, rolled(110, -180));
  EXPECT_EQ(go.from, FlightMode::kIdling);
  EXPECT_EQ(go.to, FlightMode::kRecovery);
  EXPECT_EQ(go.cause, ModeCause::kGuardHolds);
  EXPECT_DOUBLE_EQ(go.guard_value, -0.25);
}

TEST(FlightModes, IdlingTimesOutIntoRecovery) {
  Rig r;
  r.step(true, true, true, level());
  r.step(false, false, true, rolled(10, 300));
  ASSERT_EQ(r.modes.mode(), FlightMode::kIdling);
  int cycles = 0;
  ModeTransition t;
  while (r.modes.mode() == FlightMode::kIdling && cycles < 1000) {
    t = r.step(false, false, true, rolled(150, 300));
    ++cycles;
  }
  EXPECT_EQ(t.cause, ModeCause::kIdlingTimeout);
  EXPECT_EQ(cycles, 150);  // idling_timeout_s = 0.15 at 1 kHz
}

TEST(FlightModes, AStateBeyondTheGuardsGridEndsIdlingOnceContactEnded) {
  Rig r;
  r.step(true, true, true, level());
  r.step(false, false, true, rolled(20, 1100));
  ASSERT_EQ(r.modes.mode(), FlightMode::kIdling);
  r.guard.covers_ = false;  // the rate is off the table: its value says nothing
  EXPECT_EQ(r.step(false, true, true, rolled(40, 1100)).cause, ModeCause::kNone)
      << "still in contact";
  const ModeTransition go = r.step(false, false, true, rolled(45, 1100));
  EXPECT_EQ(go.to, FlightMode::kRecovery);
  EXPECT_EQ(go.cause, ModeCause::kBeyondGrid);
  EXPECT_STREQ(toString(go.cause), "beyond_grid");
}

TEST(FlightModes, AStrongHitThatDoesNotRotateKeepsTheThrustAndSkipsIdling) {
  Rig r;
  r.step(true, true, true, level());
  EXPECT_TRUE(r.modes.holdsThrust());
  r.step(false, true, true, rolled(0.5, 40));  // below no_rotation_rate (60 deg/s)
  EXPECT_TRUE(r.modes.holdsThrust());
  const ModeTransition ended = r.step(false, false, true, rolled(1, 30));
  EXPECT_EQ(ended.to, FlightMode::kRecovery) << "strong, but it did not turn the vehicle";
  EXPECT_EQ(ended.cause, ModeCause::kContactEnded);
  EXPECT_FALSE(r.modes.holdsThrust());
}

TEST(FlightModes, ARotationDuringContactCutsTheThrustForGoodAndIdles) {
  Rig r;
  r.step(true, true, true, level());
  r.step(false, true, true, rolled(2, 250));
  EXPECT_FALSE(r.modes.holdsThrust());
  r.step(false, true, true, rolled(3, 10));  // latched: the rate passing once is a rotation
  EXPECT_FALSE(r.modes.holdsThrust());
  EXPECT_EQ(r.step(false, false, true, rolled(3, 10)).to, FlightMode::kIdling);
  // A second impact starts a new judgement.
  r.guard.value_ = -1.0;
  r.step(false, false, true, level());
  ASSERT_EQ(r.modes.mode(), FlightMode::kRecovery);
  r.step(true, true, true, level());
  EXPECT_TRUE(r.modes.holdsThrust());
}

TEST(FlightModes, ContactThatGoesOnEndsCollisionAfterItsLimit) {
  Rig r;
  r.step(true, true, false, level());
  int cycles = 0;
  while (r.modes.mode() == FlightMode::kCollision && cycles < 1000) {
    r.step(false, true, false, level());
    ++cycles;
  }
  EXPECT_EQ(r.modes.mode(), FlightMode::kRecovery);
  EXPECT_EQ(cycles, 50);  // collision_max_s = 0.05
}

TEST(FlightModes, ASecondImpactDuringRecoveryIsACollisionAgain) {
  Rig r;
  r.step(true, true, false, level());
  r.step(false, false, false, rolled(40, 100));
  ASSERT_EQ(r.modes.mode(), FlightMode::kRecovery);
  const ModeTransition again = r.step(true, true, false, rolled(30, 100));
  EXPECT_EQ(again.from, FlightMode::kRecovery);
  EXPECT_EQ(again.to, FlightMode::kCollision);
  EXPECT_EQ(again.cause, ModeCause::kCollisionDetected);
}

// Pinned: the wall pushes the vehicle toward +y (the residual), its thrust axis leans toward the
// wall (-y) by lean_deg, the rates are still.
struct Pinned {
  double lean_deg = 86.0;
  double rate_deg_s = 0.0;
  bool contact = true;
  double push_m_s2 = 60.0;
};

ModeTransition stepPinned(Rig& r, const Pinned& p) {
  r.t += kMs;
  const double lean = p.lean_deg * kDeg;
  return r.modes.step({.now_ns = r.t,
                       .contact_active = p.contact,
                       .state = rolled(p.lean_deg, p.rate_deg_s),
                       .residual_xy_m_s2 = {0.0, p.push_m_s2},
                       .thrust_axis_world = {0.0, -std::sin(lean), -std::cos(lean)}});
}

void toRecovery(Rig& r) {
  r.step(true, true, false, level());
  r.step(false, false, false, rolled(40, 100));
  ASSERT_EQ(r.modes.mode(), FlightMode::kRecovery);
}

TEST(FlightModes, PinnedToTheWallLeversUntilTheLeanTowardItIsBelowTheRelease) {
  Rig r;
  toRecovery(r);
  for (int cycle = 0; cycle < 200; ++cycle) {  // pinned_dwell_s = 0.2 from the first
    ASSERT_EQ(stepPinned(r, {}).cause, ModeCause::kNone) << cycle;
  }
  const ModeTransition pinned = stepPinned(r, {});
  EXPECT_EQ(pinned.from, FlightMode::kRecovery);
  EXPECT_EQ(pinned.to, FlightMode::kRecovery);
  EXPECT_EQ(pinned.cause, ModeCause::kPinned);
  EXPECT_STREQ(toString(pinned.cause), "pinned");
  EXPECT_TRUE(r.modes.levering());
  // The lever turns the vehicle off the wall: the contact ends, the residual with it; the wall's
  // side was kept from the moment it was pinned.
  EXPECT_EQ(stepPinned(r, {.lean_deg = 60.0, .rate_deg_s = 200.0, .contact = false}).cause,
            ModeCause::kNone);
  EXPECT_EQ(stepPinned(r, {.lean_deg = 21.0, .rate_deg_s = 300.0, .push_m_s2 = 0.0}).cause,
            ModeCause::kNone);
  const ModeTransition off = stepPinned(r, {.lean_deg = 19.0, .rate_deg_s = 300.0});
  EXPECT_EQ(off.to, FlightMode::kRecovery);
  EXPECT_EQ(off.cause, ModeCause::kOffTheWall);
  EXPECT_STREQ(toString(off.cause), "off_the_wall");
  EXPECT_FALSE(r.modes.levering());
}

TEST(FlightModes, NotPinnedWhileTurningLeaningAwayOrOutOfContact) {
  const std::array<Pinned, 5> free_of_it{{
      {.rate_deg_s = 31.0},  // turning: the recovery is working
      {.lean_deg = 24.0},    // below pinned_tilt (25 deg)
      {.lean_deg = -60.0},   // leaning away from the contact
      {.contact = false},    // the detector sees no contact
      {.push_m_s2 = 0.0},    // no push to say where the wall is
  }};
  for (const Pinned& p : free_of_it) {
    Rig r;
    toRecovery(r);
    for (int cycle = 0; cycle < 500; ++cycle) {
      ASSERT_EQ(stepPinned(r, p).cause, ModeCause::kNone) << p.lean_deg << " " << p.rate_deg_s;
    }
    EXPECT_FALSE(r.modes.levering());
  }
}

TEST(FlightModes, ALeverEndsOnItsTimeoutOrOnAnotherImpact) {
  Rig r;
  toRecovery(r);
  while (stepPinned(r, {}).cause != ModeCause::kPinned) {
  }
  int cycles = 0;
  ModeTransition t;
  while ((t = stepPinned(r, {})).cause == ModeCause::kNone && cycles < 5000) {
    ++cycles;
  }
  EXPECT_EQ(cycles + 1, 1000);  // pinned_lever_max_s = 1
  EXPECT_EQ(t.cause, ModeCause::kLeverTimeout);
  EXPECT_STREQ(toString(t.cause), "lever_timeout");
  EXPECT_FALSE(r.modes.levering());
  while (stepPinned(r, {}).cause != ModeCause::kPinned) {  // still pinned: it levers again
  }
  EXPECT_TRUE(r.modes.levering());
  EXPECT_EQ(r.step(true, true, false, rolled(80, 0)).to, FlightMode::kCollision);
  EXPECT_FALSE(r.modes.levering());
}

TEST(FlightModes, ResetReturnsToNormalWithAnEventOnlyIfElsewhere) {
  Rig r;
  EXPECT_EQ(r.modes.reset(5).cause, ModeCause::kNone);
  r.step(true, true, false, level());
  const ModeTransition back = r.modes.reset(r.t);
  EXPECT_EQ(back.from, FlightMode::kCollision);
  EXPECT_EQ(back.to, FlightMode::kNormal);
  EXPECT_EQ(back.cause, ModeCause::kReset);
}

TEST(IdlingTargetBox, ThePapersBoxOnEitherAxis) {
  const IdlingTargetBox box;
  EXPECT_TRUE(box.inside(rolled(110, -180)));  // the centre: rolled, turning back
  EXPECT_TRUE(box.inside(rolled(-110, 180)));  // mirrored
  EXPECT_TRUE(box.inside(rolled(125, -100)));  // near the corner
  EXPECT_FALSE(box.inside(rolled(110, 180)));  // turning away from level
  EXPECT_FALSE(box.inside(rolled(60, -180)));  // not far enough round
  GuardState pitched;
  pitched.tilt_rad = {0.0, 100 * kDeg};
  pitched.rate_rad_s = {0.0, -150 * kDeg};
  EXPECT_TRUE(box.inside(pitched));
  pitched.tilt_rad.x() = 40 * kDeg;  // the other axis far from level
  EXPECT_FALSE(box.inside(pitched));
  EXPECT_LT(box.value(rolled(110, -180)), box.value(rolled(125, -100)));
}

TEST(TiltCoordinates, RollPitchAndUpsideDownReadAsRotationVectors) {
  const auto roll = [](double deg) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(deg * kDeg, Eigen::Vector3d::UnitX()));
  };
  const auto yaw = [](double deg) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(deg * kDeg, Eigen::Vector3d::UnitZ()));
  };
  const auto pitch = [](double deg) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(deg * kDeg, Eigen::Vector3d::UnitY()));
  };
  const Eigen::Vector3d w(0.1, -0.2, 0.3);
  GuardState s = tiltCoordinates(roll(110), w);
  EXPECT_NEAR(s.tilt_rad.x(), 110 * kDeg, 1e-9);
  EXPECT_NEAR(s.tilt_rad.y(), 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(s.rate_rad_s.x(), 0.1);
  EXPECT_DOUBLE_EQ(s.rate_rad_s.y(), -0.2);
  s = tiltCoordinates(pitch(-130), w);  // beyond the +-90 deg of Euler pitch
  EXPECT_NEAR(s.tilt_rad.y(), -130 * kDeg, 1e-9);
  EXPECT_NEAR(s.tilt_rad.x(), 0.0, 1e-9);
  s = tiltCoordinates(yaw(70) * roll(30), w);  // yaw does not enter
  EXPECT_NEAR(s.tilt_rad.x(), 30 * kDeg, 1e-9);
  EXPECT_NEAR(s.tilt_rad.y(), 0.0, 1e-9);
  s = tiltCoordinates(roll(180), w);
  EXPECT_NEAR(s.tilt_rad.norm(), 180 * kDeg, 1e-9);
  s = tiltCoordinates(Eigen::Quaterniond::Identity(), w);
  EXPECT_EQ(s.tilt_rad.norm(), 0.0);
}

}  // namespace
}  // namespace qrecover::control
