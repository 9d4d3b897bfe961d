#include "daemon/command/CommandDispatcher.hpp"

namespace qrecover::daemon {
namespace {

using std::chrono::duration_cast;
using std::chrono::milliseconds;
using std::chrono::steady_clock;

void bump(std::atomic<std::uint64_t>& counter) {
  counter.fetch_add(1, std::memory_order_relaxed);
}

CommandKind commandKind(RequestKind kind) {
  switch (kind) {
    case RequestKind::kArm:
      return CommandKind::kArm;
    case RequestKind::kKill:
      return CommandKind::kKill;
    case RequestKind::kSetpoint:
      return CommandKind::kSetpoint;
    case RequestKind::kDisarm:
    case RequestKind::kStatus:
      break;
  }
  return CommandKind::kDisarm;
}

}  // namespace

CommandDispatcher::CommandDispatcher(rt::SpscRing<Command>& to_loop, StatusBoard& board,
                                     DispatcherSettings settings)
    : to_loop_(to_loop), board_(board), settings_(settings) {}

std::string CommandDispatcher::handle(std::string_view line) {
  bump(counters_.requests);
  ParseResult parsed = parseRequest(line);
  if (!parsed.request) {
    bump(counters_.bad_requests);
    return "error " + parsed.error;
  }
  switch (parsed.request->kind) {
    case RequestKind::kStatus:
      return status();
    case RequestKind::kSetpoint:
      return setpoint(*parsed.request);
    case RequestKind::kArm:
    case RequestKind::kDisarm:
    case RequestKind::kKill:
      break;
  }
  return command(*parsed.request);
}

std::string CommandDispatcher::status() const {
  const std::optional<StatusBoard::Latest> latest = board_.latest();
  if (!latest) {
    return "error no status yet: the loop has not reported a cycle";
  }
  const steady_clock::time_point now = steady_clock::now();
  StatusView view;
  view.cycle = latest->cycle;
  view.age_ms = duration_cast<milliseconds>(now - latest->received).count();
  view.telemetry = toString(board_.telemetry());
  if (last_setpoint_) {
    view.setpoint_age_ms = duration_cast<milliseconds>(now - *last_setpoint_).count();
  }
  return formatStatus(view);
}

std::string CommandDispatcher::command(const Request& request) {
  Command cmd;
  cmd.kind = commandKind(request.kind);
  cmd.request_id = nextRequestId();
  if (!to_loop_.tryPush(cmd)) {
    bump(counters_.busy);
    return "error busy";
  }
  const std::optional<EventRecord> reply =
      board_.waitReply(cmd.request_id, settings_.reply_timeout);
  if (!reply) {
    bump(counters_.timeouts);
    return "error timeout";
  }
  if (reply->kind == EventKind::kCommandRefused) {
    bump(counters_.refused);
  }
  const std::optional<StatusBoard::Latest> latest = board_.latest();
  return formatCommandReply(request.kind, *reply, latest ? latest->cycle.esc_stale_mask : 0);
}

std::string CommandDispatcher::setpoint(const Request& request) {
  Command cmd;
  cmd.kind = CommandKind::kSetpoint;
  cmd.request_id = nextRequestId();
  cmd.attitude_wxyz = request.attitude_wxyz;
  cmd.collective_thrust = request.collective_thrust;
  if (!to_loop_.tryPush(cmd)) {
    bump(counters_.busy);
    return "error busy";
  }
  last_setpoint_ = steady_clock::now();
  return "ok";
}

std::uint32_t CommandDispatcher::nextRequestId() {
  // 0 means "no request" in an EventRecord, so the ids skip it when they wrap.
  if (++last_request_id_ == 0) {
    ++last_request_id_;
  }
  return last_request_id_;
}

DispatcherStats CommandDispatcher::stats() const {
  const auto get = [](const std::atomic<std::uint64_t>& c) {
    return c.load(std::memory_order_relaxed);
  };
  return DispatcherStats{get(counters_.requests), get(counters_.bad_requests), get(counters_.busy),
                         get(counters_.timeouts), get(counters_.refused)};
}

}  // namespace qrecover::daemon
