#pragma once
// The command socket's text protocol, spoken by qrecoverctl (or `socat - UNIX:PATH`).
//
// Framing: one request per line, terminated by '\n'. A line holds at most kMaxLineLength bytes
// before the '\n' (one trailing '\r' is ignored), printable ASCII only; words are separated by
// spaces or tabs; verbs are lower case. Every request, valid or not, gets exactly one reply line,
// in request order. A reply starts with one of three words:
//
//   ok [TEXT]              the request was carried out
//   refused TOKEN: TEXT    the loop declined it; TOKEN is a Reason (reasonToken), e.g.
//                          `refused esc-stale: motor 3 reports no status`
//   error TEXT             the request never reached the loop, or no answer came
//
// Requests and their ok replies:
//
//   status                    ok state=armed armed=yes cycle=N age_ms=N esc_stale_mask=0x00
//                                rpm=R1,R2,R3,R4 command=C1,C2,C3,C4 setpoint=active|none
//                                attitude=W,X,Y,Z thrust=T setpoint_age_ms=N|- late=N missed=N
//                                can_tx_dropped=N
//   arm                       ok armed
//   disarm                    ok disarmed
//   kill                      ok killed
//   setpoint W X Y Z THRUST   ok
//
// `status` is answered from the latest cycle record, without asking the loop; before the first
// record it is `error no status yet: ...`. age_ms: how long ago that record was received;
// armed=yes in armed and failsafe (the motors are armed); esc_stale_mask: bit i is motor i+1;
// setpoint=active while the loop flies a setpoint stream, none while it holds level hover;
// attitude/thrust: the setpoint in force; setpoint_age_ms: since this daemon last queued a
// setpoint (- if never); late/missed: the loop's late wake-ups and missed periods.
// arm/disarm/kill wait for the loop's reply event (kCommandAccepted or kCommandRefused with the
// request's id); without one in time the reply is `error timeout`.
// A setpoint's `ok` only means "queued to the loop": the stream is not answered by the loop, so
// a client may pipeline setpoints and read the acks as they come (more than the loop takes in
// one cycle, 16, waiting in the queue gives `error busy`). W X Y Z is the attitude
// quaternion (world from body), THRUST the collective thrust fraction in [0, 1]. The numbers are
// decimal (`-0.25`, `1e-3`); nan/inf are refused. A quaternion within kQuaternionNormTolerance
// of unit norm is normalised; one further off is refused (a client bug, not rounding).
//
// Errors that the server, not the parser, produces: `error busy` (one loop cycle's worth of
// commands is queued already; never for kill, which has the rest of the ring), `error timeout`,
// `error permission denied` (then the connection is closed), `error too many clients` (ditto).
// Lines that answer no request, each followed by the end of the connection: `error closed:
// idle, and a new connection needed the slot`, `error closed: idle too long`. A client that
// stops reading its replies until they no longer fit its socket buffer is disconnected: the
// server never blocks on one client. Requests are read one at a time: the next line of a client
// only once its arm, disarm or kill has been answered.
//
// Everything here is a pure function of its arguments: the parser will be fuzzed.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "records/Records.hpp"

namespace qrecover::daemon {

inline constexpr std::size_t kMaxLineLength = 128;
inline constexpr double kQuaternionNormTolerance = 0.01;

enum class RequestKind : std::uint8_t { kStatus, kArm, kDisarm, kKill, kSetpoint };

struct Request {
  RequestKind kind = RequestKind::kStatus;
  std::array<float, 4> attitude_wxyz{1.0F, 0.0F, 0.0F, 0.0F};  ///< kSetpoint: unit norm
  float collective_thrust = 0.0F;                              ///< kSetpoint: [0, 1]
};

/// Either a request or the text of the `error` reply (without the word "error").
struct ParseResult {
  std::optional<Request> request;
  std::string error;
};

/// `line` is one line without its '\n'. Never throws for any input.
ParseResult parseRequest(std::string_view line);

/// The request line for a setpoint; floats printed so that they parse back exactly (the parser
/// then re-normalises the quaternion, which may move a component by a float ulp).
std::string formatSetpoint(const std::array<float, 4>& attitude_wxyz, float collective_thrust);

/// Attitude from Z-Y-X Euler angles in degrees (yaw, then pitch, then roll), world from body.
std::array<float, 4> quaternionFromEulerDeg(double roll_deg, double pitch_deg, double yaw_deg);

/// Protocol names: "disarmed", "armed", "failsafe", "killed"; "esc-stale", "not-armed", ...
/// Kept here rather than in Records.cpp because they are part of the wire format.
std::string stateToken(VehicleState state);
std::string reasonToken(Reason reason);

/// The reply line (no '\n') to an arm/disarm/kill once the loop's reply event came.
/// `esc_stale_mask` (from the latest cycle) names the motors when the event does not.
std::string formatCommandReply(RequestKind kind, const EventRecord& reply,
                               std::uint8_t esc_stale_mask);

struct StatusView {
  CycleRecord cycle;
  std::int64_t age_ms = 0;            ///< since the cycle record was received
  std::int64_t setpoint_age_ms = -1;  ///< since the last setpoint was queued, -1: never
  const char* telemetry = "off";      ///< the DDS telemetry (TelemetryStatus)
};

std::string formatStatus(const StatusView& status);

enum class ReplyStatus : std::uint8_t { kOk, kRefused, kError, kMalformed };

struct Reply {
  ReplyStatus status = ReplyStatus::kMalformed;
  std::string_view text;  ///< what follows the status word, a view into the line
};

/// The client's side: splits a reply line (without '\n') into status and text.
Reply classifyReply(std::string_view line) noexcept;

}  // namespace qrecover::daemon
