// The in-flight resume (CommandKind::kResumeInFlight): what a daemon restarted by systemd does when
// its predecessor died armed in flight. It waits for the IMU and the ESCs, arms straight into
// RECOVERY (FAILSAFE for a predecessor in FAILSAFE), gives every ESC its zero command first,
// starts the setpoint timeout, and never arms after its window or against an operator's command.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdint>

#include "can/dronecan/FrameId.hpp"
#include "tests/core/CollectingSink.hpp"
#include "tests/core/LoopHarness.hpp"
#include "tests/core/ModelImu.hpp"

namespace qrecover::daemon::test {
namespace {

using Harness = LoopHarness<CollectingSink>;

Command resumeCommand() {
  return Command{.kind = CommandKind::kResumeInFlight, .request_id = 0};
}

std::vector<EventRecord> stateChanges(Harness& h) {
  return h.sink().events(EventKind::kStateChanged);
}

TEST(LoopResume, WaitsForTheEscsThenArmsStraightIntoRecovery) {
  Harness h;
  // Sent before the first cycle, as the shell does; motor 3 has not reported yet.
  h.esc(2).setSilent(true);
  ASSERT_TRUE(h.push(resumeCommand()));
  h.steps(100);
  EXPECT_EQ(h.core().state(), VehicleState::kDisarmed);
  EXPECT_EQ(h.sink().lastCycle().esc_stale_mask, 0b0100U);
  // Waiting is silent: no refusal while the ESCs come up.
  h.esc(2).setSilent(false);
  int cycles = 0;
  while (h.core().state() == VehicleState::kDisarmed && cycles < 500) {
    h.step();
    ++cycles;
  }
  ASSERT_EQ(h.core().state(), VehicleState::kArmed);
  EXPECT_TRUE(h.sink().events(EventKind::kCommandRefused).empty());

  const auto changes = stateChanges(h);
  ASSERT_EQ(changes.size(), 1U);
  EXPECT_EQ(changes[0].from, VehicleState::kDisarmed);
  EXPECT_EQ(changes[0].reason, Reason::kResumedInFlight);
  const auto accepted = h.sink().events(EventKind::kCommandAccepted);
  ASSERT_EQ(accepted.size(), 1U);
  EXPECT_EQ(accepted[0].reason, Reason::kResumedInFlight);
  const auto modes = h.sink().events(EventKind::kModeChanged);
  ASSERT_EQ(modes.size(), 1U);
  EXPECT_EQ(modes[0].mode_from, control::FlightMode::kNormal);
  EXPECT_EQ(modes[0].mode_to, control::FlightMode::kRecovery);
  EXPECT_EQ(modes[0].mode_cause, control::ModeCause::kResumed);
  EXPECT_EQ(h.core().mode(), control::FlightMode::kRecovery);

  // The ESCs spin only after ArmingStatus 255 and a zero command (AM32 stopped on its timeout
  // when the old daemon died); then the recovery controller flies them.
  h.steps(3);
  for (std::size_t motor = 0; motor < 4; ++motor) {
    EXPECT_TRUE(h.esc(motor).armed()) << motor;
    EXPECT_EQ(h.esc(motor).ignoredCommands(), 0U) << motor;
  }
  EXPECT_GT(h.sink().lastCycle().collective_setpoint_n, 0.0F);
  // Level and still (ReadyImu): the target set is reached, and NORMAL then holds level hover
  // under control rather than idling as on the ground (until the setpoint timeout, below).
  h.steps(150);
  EXPECT_EQ(h.core().mode(), control::FlightMode::kNormal);
  EXPECT_EQ(h.core().state(), VehicleState::kArmed);
  EXPECT_GT(h.sink().lastCycle().collective_setpoint_n, 0.0F);
  for (std::size_t motor = 0; motor < 4; ++motor) {
    EXPECT_TRUE(h.esc(motor).spinning()) << motor;
  }
}

// The predecessor's stream died with it: a resumed vehicle that gets no new stream times out
// into FAILSAFE after command.setpoint_timeout_ms, as a stream that stopped would; one that
// gets a stream flies on.
TEST(LoopResume, WithoutANewStreamTheSetpointTimeoutEndsInFailsafe) {
  Harness h;
  const std::int64_t timeout_ms = benchConfig().command.setpoint_timeout_ms;
  ASSERT_TRUE(h.push(resumeCommand()));
  h.step();
  ASSERT_EQ(h.core().state(), VehicleState::kArmed);
  h.steps(static_cast<int>(timeout_ms) - 1);
  EXPECT_EQ(h.core().state(), VehicleState::kArmed) << "within the timeout of the resume";
  h.steps(2);
  EXPECT_EQ(h.core().state(), VehicleState::kFailsafe);
  const auto timeouts = h.sink().events(EventKind::kSetpointTimeout);
  ASSERT_EQ(timeouts.size(), 1U);
  const auto changes = stateChanges(h);
  ASSERT_EQ(changes.size(), 2U);
  EXPECT_EQ(changes[1].to, VehicleState::kFailsafe);
  EXPECT_EQ(changes[1].reason, Reason::kSetpointTimeout);
  // FAILSAFE in the air: the level descent at 0.9 of the hover thrust, not idle.
  h.steps(5);
  EXPECT_NEAR(h.sink().lastCycle().collective_setpoint_n, 0.9 * 0.536 * 9.80665, 0.01);

  Harness streamed;
  ASSERT_TRUE(streamed.push(resumeCommand()));
  for (int ms = 0; ms < 3 * timeout_ms; ++ms) {
    if (ms % 20 == 0) {
      ASSERT_TRUE(streamed.push(
          Command{.kind = CommandKind::kSetpoint, .request_id = 9, .collective_thrust = 0.08F}));
    }
    streamed.step();
  }
  EXPECT_EQ(streamed.core().state(), VehicleState::kArmed) << "the operator's new stream";
  EXPECT_TRUE(streamed.sink().events(EventKind::kSetpointTimeout).empty());
}

// A predecessor that died in FAILSAFE: its successor flies FAILSAFE's level descent, never ARMED,
// after the zero commands the stopped ESCs need.
TEST(LoopResume, AFailsafePredecessorResumesInFailsafe) {
  Harness h;
  ASSERT_TRUE(h.push(Command{.kind = CommandKind::kResumeInFailsafe, .request_id = 0}));
  h.steps(3);
  ASSERT_EQ(h.core().state(), VehicleState::kFailsafe);
  const auto changes = stateChanges(h);
  ASSERT_EQ(changes.size(), 1U);
  EXPECT_EQ(changes[0].from, VehicleState::kDisarmed);
  EXPECT_EQ(changes[0].reason, Reason::kResumedInFlight);
  EXPECT_TRUE(h.sink().events(EventKind::kModeChanged).empty()) << "no RECOVERY in FAILSAFE";
  const auto& first = h.sink().cycles().front();
  EXPECT_EQ(first.command, (std::array<std::int16_t, 4>{})) << "a zero command first";
  h.steps(1000);
  EXPECT_EQ(h.core().state(), VehicleState::kFailsafe);
  EXPECT_NEAR(h.sink().lastCycle().collective_setpoint_n, 0.9 * 0.536 * 9.80665, 0.01);
  for (std::size_t motor = 0; motor < 4; ++motor) {
    EXPECT_TRUE(h.esc(motor).armed()) << motor;
    EXPECT_TRUE(h.esc(motor).spinning()) << motor;
    EXPECT_EQ(h.esc(motor).ignoredCommands(), 0U) << motor;
  }
  for (const CycleRecord& cycle : h.sink().cycles()) {
    EXPECT_NE(cycle.state, VehicleState::kArmed) << cycle.cycle;
  }
}

TEST(LoopResume, RefusedAfterItsWindowAndNeverArmsLater) {
  Harness h;
  h.imu().setReady(false);
  ASSERT_TRUE(h.push(resumeCommand()));
  h.steps(999);  // the window is 1 s
  EXPECT_TRUE(h.sink().events(EventKind::kCommandRefused).empty());
  h.steps(2);
  const auto refused = h.sink().events(EventKind::kCommandRefused);
  ASSERT_EQ(refused.size(), 1U);
  EXPECT_EQ(refused[0].reason, Reason::kImuNotReady);
  h.imu().setReady(true);
  h.steps(500);
  EXPECT_EQ(h.core().state(), VehicleState::kDisarmed);
  EXPECT_TRUE(stateChanges(h).empty());
  for (const CycleRecord& cycle : h.sink().cycles()) {
    EXPECT_EQ(cycle.command, (std::array<std::int16_t, 4>{})) << cycle.cycle;
  }
}

TEST(LoopResume, AnOperatorCommandFirstCancelsIt) {
  Harness h;
  h.imu().setReady(false);
  ASSERT_TRUE(h.push(resumeCommand()));
  h.steps(10);
  h.send(CommandKind::kDisarm, 5);
  h.step();
  h.imu().setReady(true);
  h.steps(100);
  EXPECT_EQ(h.core().state(), VehicleState::kDisarmed);
  const auto refused = h.sink().events(EventKind::kCommandRefused);
  ASSERT_EQ(refused.size(), 2U);
  EXPECT_EQ(refused[0].reason, Reason::kOperator);  // the resume, overruled
  EXPECT_EQ(refused[0].request_id, 0U);
  EXPECT_EQ(refused[1].reason, Reason::kNotArmed);  // the disarm itself
  EXPECT_EQ(refused[1].request_id, 5U);
}

TEST(LoopResume, WithRecoveryOffItResumesInNormalFlight) {
  config::Config config = benchConfig();
  config.recovery.enabled = false;
  Harness h(config);
  ASSERT_TRUE(h.push(resumeCommand()));
  h.steps(200);
  EXPECT_EQ(h.core().state(), VehicleState::kArmed);
  EXPECT_EQ(h.core().mode(), control::FlightMode::kNormal);
  EXPECT_TRUE(h.sink().events(EventKind::kModeChanged).empty());
  EXPECT_GT(h.sink().lastCycle().collective_setpoint_n, 0.0F);
}

TEST(LoopResume, ListensOnlyBrieflyThenTakesOverAndNeverTalksBefore) {
  Harness h(benchConfig(), /*listen_first=*/true);
  h.bus().record(true);
  ASSERT_TRUE(h.push(resumeCommand()));
  int cycles = 0;
  while (h.core().state() == VehicleState::kDisarmed && cycles < 1'000) {
    h.step();
    ++cycles;
  }
  ASSERT_EQ(h.core().state(), VehicleState::kArmed);
  // The resume's listen window (300 ms: longer than the ESCs' command timeout), not the 1.1 s
  // of a start on the ground.
  EXPECT_EQ(cycles, 301);
  std::size_t frames_before = 0;
  for (const can::CanFrame& frame : h.bus().recorded()) {
    const auto id = dronecan::parseMessageFrameId(frame.id);
    frames_before += id && id->source_node_id == h.config().can.node_id &&
                             frame.timestamp_ns < h.clock().nowNs() - kMs
                         ? 1U
                         : 0U;
  }
  EXPECT_EQ(frames_before, 0U);
  EXPECT_EQ(h.core().mode(), control::FlightMode::kRecovery);
}

TEST(LoopResume, RefusedWhenAnotherMasterIsHeardWhileItListens) {
  Harness h(benchConfig(), /*listen_first=*/true);
  ASSERT_TRUE(h.push(resumeCommand()));
  for (int i = 0; i < 1'100; ++i) {
    if (i % 100 == 0) {
      h.bus().setTime(h.clock().nowNs());
      h.foreign().sendRawCommand();
    }
    h.step();
  }
  EXPECT_EQ(h.core().state(), VehicleState::kDisarmed);
  const auto refused = h.sink().events(EventKind::kCommandRefused);
  ASSERT_EQ(refused.size(), 1U);
  EXPECT_EQ(refused[0].reason, Reason::kForeignMaster);
  EXPECT_EQ(h.link().counters().raw_commands_sent, 0U);
}

TEST(LoopResume, ASeededImuIsReadyWithoutTheWindowAtRest) {
  config::Config config = benchConfig();
  config.imu.gyro_calibration_s = 2.0;
  LoopHarness<CollectingSink, ModelImu> h(config);
  const Eigen::Quaterniond tilted(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()));
  h.imu().pipeline().seed(tilted, Eigen::Vector3d(0.01, -0.02, 0.005));
  ASSERT_TRUE(h.push(resumeCommand()));
  int cycles = 0;
  while (h.core().imu().status != ImuStatus::kReady && cycles < 3000) {
    h.step();
    ++cycles;
  }
  // The driver's bring-up only (reset, power-up, configure), not the 2 s window.
  EXPECT_LT(cycles, 200);
  for (const EventRecord& e : h.sink().events(EventKind::kImuStatusChanged)) {
    EXPECT_NE(static_cast<ImuStatus>(e.value), ImuStatus::kCalibrating);
  }
  EXPECT_NEAR(h.core().imu().gyro_bias_rad_s.x(), 0.01, 1e-6);
  EXPECT_NEAR(h.core().imu().gyro_bias_rad_s.y(), -0.02, 1e-6);
  // The predecessor's attitude, not the level one a window at rest would give.
  EXPECT_NEAR(h.core().imu().attitude.angularDistance(tilted), 0.0, 0.01);
  h.steps(200);
  EXPECT_EQ(h.core().state(), VehicleState::kArmed);
}

}  // namespace
}  // namespace qrecover::daemon::test
