// The command protocol as a pure function: every request, every malformed form, and the reply
// lines the daemon formats and the client classifies.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "daemon/command/CommandProtocol.hpp"

namespace qrecover::daemon {
namespace {

std::string errorOf(std::string_view line) {
  const ParseResult result = parseRequest(line);
  EXPECT_FALSE(result.request.has_value()) << "'" << line << "' parsed";
  return result.error;
}

Request requestOf(std::string_view line) {
  const ParseResult result = parseRequest(line);
  EXPECT_TRUE(result.request.has_value()) << "'" << line << "': " << result.error;
  return result.request.value_or(Request{});
}

TEST(CommandProtocol, ParsesEachSimpleRequest) {
  EXPECT_EQ(requestOf("status").kind, RequestKind::kStatus);
  EXPECT_EQ(requestOf("arm").kind, RequestKind::kArm);
  EXPECT_EQ(requestOf("disarm").kind, RequestKind::kDisarm);
  EXPECT_EQ(requestOf("kill").kind, RequestKind::kKill);
}

TEST(CommandProtocol, ToleratesSurroundingBlanksAndOneCarriageReturn) {
  EXPECT_EQ(requestOf("  arm\t ").kind, RequestKind::kArm);
  EXPECT_EQ(requestOf("kill\r").kind, RequestKind::kKill);
  EXPECT_EQ(requestOf("setpoint\t1  0 0 0\t0.5\r").kind, RequestKind::kSetpoint);
}

TEST(CommandProtocol, ParsesASetpoint) {
  const Request r = requestOf("setpoint 0.70710678 0.70710678 0 0 0.25");
  EXPECT_EQ(r.kind, RequestKind::kSetpoint);
  EXPECT_NEAR(r.attitude_wxyz[0], 0.70710678F, 1e-7F);
  EXPECT_NEAR(r.attitude_wxyz[1], 0.70710678F, 1e-7F);
  EXPECT_EQ(r.attitude_wxyz[2], 0.0F);
  EXPECT_EQ(r.attitude_wxyz[3], 0.0F);
  EXPECT_EQ(r.collective_thrust, 0.25F);
}

TEST(CommandProtocol, AcceptsExponentsNegativesAndTheThrustBounds) {
  EXPECT_EQ(requestOf("setpoint -1 0 0 0 0").attitude_wxyz[0], -1.0F);
  EXPECT_EQ(requestOf("setpoint 1e0 0e5 -0 0 1").collective_thrust, 1.0F);
  EXPECT_NEAR(requestOf("setpoint 1 0 0 0 2.5e-1").collective_thrust, 0.25F, 1e-7F);
  // -0 thrust is stored as +0.
  EXPECT_FALSE(std::signbit(requestOf("setpoint 1 0 0 0 -0").collective_thrust));
}

// The policy: a quaternion within 1 % of unit norm (printing rounds) is normalised; one
// further off is refused, since it means the client computed something wrong.
TEST(CommandProtocol, NormalisesANearlyUnitQuaternion) {
  const Request r = requestOf("setpoint 1.005 0 0 0 0.5");
  EXPECT_FLOAT_EQ(r.attitude_wxyz[0], 1.0F);
  const Request s = requestOf("setpoint 0.5 0.5 0.5 0.497 0.5");
  const double norm = std::hypot(std::hypot(s.attitude_wxyz[0], s.attitude_wxyz[1]),
                                 std::hypot(s.attitude_wxyz[2], s.attitude_wxyz[3]));
  EXPECT_NEAR(norm, 1.0, 1e-6);
}

TEST(CommandProtocol, RefusesAQuaternionFarFromUnit) {
  EXPECT_EQ(errorOf("setpoint 0.5 0 0 0 0.5"),
            "setpoint: quaternion norm 0.5 is not 1 (tolerance 0.01)");
  EXPECT_EQ(errorOf("setpoint 0 0 0 0 0.5"),
            "setpoint: quaternion norm 0 is not 1 (tolerance 0.01)");
  EXPECT_EQ(errorOf("setpoint 1.02 0 0 0 0.5"),
            "setpoint: quaternion norm 1.02 is not 1 (tolerance 0.01)");
  // Finite components whose squares overflow a double.
  EXPECT_EQ(errorOf("setpoint 1e200 1e200 0 0 0.5"),
            "setpoint: quaternion norm 1.414e+200 is not 1 (tolerance 0.01)");
}

TEST(CommandProtocol, RefusesThrustOutsideZeroToOne) {
  EXPECT_EQ(errorOf("setpoint 1 0 0 0 1.5"), "setpoint: thrust '1.5' is outside [0, 1]");
  EXPECT_EQ(errorOf("setpoint 1 0 0 0 -0.01"), "setpoint: thrust '-0.01' is outside [0, 1]");
}

TEST(CommandProtocol, RefusesBadNumbers) {
  EXPECT_EQ(errorOf("setpoint 1 0 0 0 abc"), "setpoint: 'abc' is not a number");
  EXPECT_EQ(errorOf("setpoint 1 0 0 0 0.5x"), "setpoint: '0.5x' is not a number");
  EXPECT_EQ(errorOf("setpoint 1 0 0 0 +0.5"), "setpoint: '+0.5' is not a number");
  EXPECT_EQ(errorOf("setpoint 1 0 0 0 0x1p-1"), "setpoint: '0x1p-1' is not a number");
  EXPECT_EQ(errorOf("setpoint 1 0 0 0 1,5"), "setpoint: '1,5' is not a number");
  EXPECT_EQ(errorOf("setpoint 1 0 0 0 ."), "setpoint: '.' is not a number");
  EXPECT_EQ(errorOf("setpoint 1 0 0 0 1e999"), "setpoint: '1e999' is out of range");
  EXPECT_EQ(errorOf("setpoint 1 0 0 0 1e-999"), "setpoint: '1e-999' is out of range");
}

TEST(CommandProtocol, RefusesNanAndInfinity) {
  EXPECT_EQ(errorOf("setpoint nan 0 0 0 0.5"), "setpoint: 'nan' is not finite");
  EXPECT_EQ(errorOf("setpoint 1 0 0 0 NaN"), "setpoint: 'NaN' is not finite");
  EXPECT_EQ(errorOf("setpoint 1 -nan 0 0 0.5"), "setpoint: '-nan' is not finite");
  EXPECT_EQ(errorOf("setpoint inf 0 0 0 0.5"), "setpoint: 'inf' is not finite");
  EXPECT_EQ(errorOf("setpoint 1 0 0 -infinity 0.5"), "setpoint: '-infinity' is not finite");
}

TEST(CommandProtocol, RefusesAWrongNumberOfSetpointValues) {
  EXPECT_EQ(errorOf("setpoint"), "setpoint needs 5 numbers: W X Y Z THRUST (got 0)");
  EXPECT_EQ(errorOf("setpoint 1 0 0"), "setpoint needs 5 numbers: W X Y Z THRUST (got 3)");
  EXPECT_EQ(errorOf("setpoint 1 0 0 0 0.5 7"), "setpoint needs 5 numbers: W X Y Z THRUST (got 6)");
  EXPECT_EQ(errorOf("setpoint 1 2 3 4 5 6 7 8 9 10 11 12"),
            "setpoint needs 5 numbers: W X Y Z THRUST (got 12)");
}

TEST(CommandProtocol, RefusesArgumentsToSimpleRequests) {
  EXPECT_EQ(errorOf("arm now"), "arm takes no arguments");
  EXPECT_EQ(errorOf("status 1"), "status takes no arguments");
  EXPECT_EQ(errorOf("kill -9"), "kill takes no arguments");
  EXPECT_EQ(errorOf("disarm x y"), "disarm takes no arguments");
}

TEST(CommandProtocol, RefusesUnknownVerbsAndOtherCase) {
  const std::string expected = " (expected status, arm, disarm, kill or setpoint)";
  EXPECT_EQ(errorOf("launch"), "unknown request 'launch'" + expected);
  EXPECT_EQ(errorOf("ARM"), "unknown request 'ARM'" + expected);
  EXPECT_EQ(errorOf("armed"), "unknown request 'armed'" + expected);
  EXPECT_EQ(errorOf("abcdefghijklmnopqrstuvwxyz0123456789"),
            "unknown request 'abcdefghijklmnopqrstuvwx...'" + expected);
}

TEST(CommandProtocol, RefusesEmptyLines) {
  EXPECT_EQ(errorOf(""), "empty request");
  EXPECT_EQ(errorOf(" \t "), "empty request");
  EXPECT_EQ(errorOf("\r"), "empty request");
}

TEST(CommandProtocol, RefusesControlAndNonAsciiBytes) {
  EXPECT_EQ(errorOf(std::string("arm\0", 4)), "invalid byte 0x00 at column 4");
  EXPECT_EQ(errorOf("ar\x1bm"), "invalid byte 0x1b at column 3");
  EXPECT_EQ(errorOf("arm\x7f"), "invalid byte 0x7f at column 4");
  EXPECT_EQ(errorOf("st\xc3\xa4tus"), "invalid byte 0xc3 at column 3");
  EXPECT_EQ(errorOf("arm\r\r"), "invalid byte 0x0d at column 4");
  EXPECT_EQ(errorOf("arm\n"), "invalid byte 0x0a at column 4");
}

TEST(CommandProtocol, BoundsTheLineLength) {
  EXPECT_EQ(requestOf("arm" + std::string(kMaxLineLength - 3, ' ')).kind, RequestKind::kArm);
  EXPECT_EQ(errorOf("arm" + std::string(kMaxLineLength - 2, ' ')), "line too long (max 128 bytes)");
  EXPECT_EQ(errorOf(std::string(100000, 'x')), "line too long (max 128 bytes)");
}

// Deterministic junk, to check the promise the fuzzer will hold the parser to: any bytes give a
// request or an error, never a crash.
TEST(CommandProtocol, AnyBytesGiveARequestOrAnError) {
  std::uint32_t state = 12345;
  const std::string alphabet = "setpoint armdisk 0123456789.-+eE naif\t\r\x01\xff";
  for (int i = 0; i < 20000; ++i) {
    std::string line;
    const std::size_t length = (state = state * 1664525U + 1013904223U) % 140;
    for (std::size_t j = 0; j < length; ++j) {
      state = state * 1664525U + 1013904223U;
      line += (state >> 28U) == 0 ? static_cast<char>(state >> 8U)
                                  : alphabet[(state >> 8U) % alphabet.size()];
    }
    const ParseResult result = parseRequest(line);
    EXPECT_NE(result.request.has_value(), !result.error.empty()) << line;
    EXPECT_EQ(result.error.find('\n'), std::string::npos);
  }
}

TEST(CommandProtocol, FormatsSetpointsThatParseBackExactly) {
  const std::array<float, 4> q = quaternionFromEulerDeg(10.0, -20.0, 30.0);
  const std::string line = formatSetpoint(q, 0.123456789F);
  const Request r = requestOf(line);
  const double norm = std::hypot(std::hypot(q[0], q[1]), std::hypot(q[2], q[3]));
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(r.attitude_wxyz[i], q[i], 1e-7) << line;
  }
  EXPECT_NEAR(norm, 1.0, 1e-6);
  EXPECT_EQ(r.collective_thrust, 0.123456789F);
  EXPECT_EQ(formatSetpoint({1.0F, 0.0F, 0.0F, 0.0F}, 0.5F), "setpoint 1 0 0 0 0.5");
}

TEST(CommandProtocol, ConvertsEulerAnglesZyx) {
  const auto near = [](const std::array<float, 4>& q, std::array<double, 4> expected) {
    for (std::size_t i = 0; i < 4; ++i) {
      EXPECT_NEAR(q[i], expected[i], 1e-6) << "component " << i;
    }
  };
  const double c = std::cos(std::numbers::pi / 12);  // half of 30 degrees
  const double s = std::sin(std::numbers::pi / 12);
  near(quaternionFromEulerDeg(0, 0, 0), {1, 0, 0, 0});
  near(quaternionFromEulerDeg(30, 0, 0), {c, s, 0, 0});
  near(quaternionFromEulerDeg(0, 30, 0), {c, 0, s, 0});
  near(quaternionFromEulerDeg(0, 0, 30), {c, 0, 0, s});
  // Yaw first, then pitch: q_z * q_y.
  near(quaternionFromEulerDeg(0, 90, 90), {0.5, -0.5, 0.5, 0.5});
}

TEST(CommandProtocol, FormatsAcceptedCommands) {
  EventRecord accepted{.kind = EventKind::kCommandAccepted, .request_id = 5};
  EXPECT_EQ(formatCommandReply(RequestKind::kArm, accepted, 0), "ok armed");
  EXPECT_EQ(formatCommandReply(RequestKind::kDisarm, accepted, 0), "ok disarmed");
  EXPECT_EQ(formatCommandReply(RequestKind::kKill, accepted, 0), "ok killed");
}

TEST(CommandProtocol, FormatsRefusalsWithTheReason) {
  EventRecord refused{.kind = EventKind::kCommandRefused, .reason = Reason::kEscStale, .motor = 3};
  EXPECT_EQ(formatCommandReply(RequestKind::kArm, refused, 0),
            "refused esc-stale: motor 3 reports no status");
  refused.motor = 0;
  EXPECT_EQ(formatCommandReply(RequestKind::kArm, refused, 0b0101),
            "refused esc-stale: motors 1, 3 report no status");
  EXPECT_EQ(formatCommandReply(RequestKind::kArm, refused, 0),
            "refused esc-stale: an ESC reports no status");
  refused.reason = Reason::kKilled;
  EXPECT_EQ(formatCommandReply(RequestKind::kArm, refused, 0),
            "refused killed: kill is latched: disarm first");
  refused.reason = Reason::kForeignMaster;
  EXPECT_EQ(formatCommandReply(RequestKind::kArm, refused, 0),
            "refused foreign-master: another node sends RawCommand or ArmingStatus on the bus");
  refused.reason = Reason::kBusListening;
  EXPECT_EQ(formatCommandReply(RequestKind::kArm, refused, 0),
            "refused bus-listening: listening to the ESC bus for another master first");
  refused.reason = static_cast<Reason>(200);
  EXPECT_EQ(formatCommandReply(RequestKind::kArm, refused, 0), "refused unknown: reason 200");
}

TEST(CommandProtocol, NamesEveryReasonAndState) {
  for (int r = 0; r <= static_cast<int>(Reason::kInvalidSetpoint); ++r) {
    EXPECT_NE(reasonToken(static_cast<Reason>(r)), "unknown") << r;
  }
  for (int s = 0; s <= static_cast<int>(VehicleState::kKilled); ++s) {
    EXPECT_NE(stateToken(static_cast<VehicleState>(s)), "unknown") << s;
  }
}

TEST(CommandProtocol, FormatsStatusAsKeyValuePairs) {
  StatusView view;
  view.cycle.cycle = 42;
  view.cycle.state = VehicleState::kFailsafe;
  view.cycle.esc_stale_mask = 0x0c;
  view.cycle.esc_rpm = {1, 2, 3, -4};
  view.cycle.command = {10, 20, 30, 40};
  view.cycle.setpoint_from_stream = true;
  view.cycle.setpoint_attitude_wxyz = {1.0F, 0.0F, 0.0F, 0.0F};
  view.cycle.setpoint_collective_thrust = 0.5F;
  view.cycle.late_wakeups = 7;
  view.cycle.missed_periods = 2;
  view.cycle.can_tx_dropped = 1;
  view.cycle.imu_status = ImuStatus::kReady;
  view.cycle.imu_samples_total = 1234;
  view.cycle.imu_fifo_overflows = 1;
  view.cycle.imu_errors = 2;
  view.cycle.attitude_wxyz = {0.5F, 0.5F, -0.5F, 0.5F};
  view.age_ms = 3;
  view.setpoint_age_ms = 12;
  view.telemetry = "down";
  EXPECT_EQ(formatStatus(view),
            "ok state=failsafe armed=yes cycle=42 age_ms=3 esc_stale_mask=0x0c rpm=1,2,3,-4 "
            "command=10,20,30,40 setpoint=active attitude=1,0,0,0 thrust=0.5 setpoint_age_ms=12 "
            "late=7 missed=2 can_tx_dropped=1 imu=ready imu_samples=1234 imu_overflows=1 "
            "imu_errors=2 estimate=0.5,0.5,-0.5,0.5 telemetry=down");
  view.cycle.state = VehicleState::kDisarmed;
  view.cycle.setpoint_from_stream = false;
  view.setpoint_age_ms = -1;
  const std::string line = formatStatus(view);
  EXPECT_NE(line.find("state=disarmed armed=no"), std::string::npos) << line;
  EXPECT_NE(line.find("setpoint=none"), std::string::npos) << line;
  EXPECT_NE(line.find("setpoint_age_ms=-"), std::string::npos) << line;
}

TEST(CommandProtocol, ClassifiesReplies) {
  EXPECT_EQ(classifyReply("ok").status, ReplyStatus::kOk);
  EXPECT_EQ(classifyReply("ok armed").text, "armed");
  EXPECT_EQ(classifyReply("refused esc-stale: motor 3 reports no status").status,
            ReplyStatus::kRefused);
  EXPECT_EQ(classifyReply("refused esc-stale: x").text, "esc-stale: x");
  EXPECT_EQ(classifyReply("error busy").status, ReplyStatus::kError);
  EXPECT_EQ(classifyReply("error busy").text, "busy");
  EXPECT_EQ(classifyReply("okay").status, ReplyStatus::kMalformed);
  EXPECT_EQ(classifyReply("").status, ReplyStatus::kMalformed);
  EXPECT_EQ(classifyReply("errors x").status, ReplyStatus::kMalformed);
}

}  // namespace
}  // namespace qrecover::daemon
