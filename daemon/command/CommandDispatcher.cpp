#include "daemon/command/CommandDispatcher.hpp"

#include "daemon/core/LoopCore.hpp"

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

static_assert(DispatcherSettings{}.queue_budget == LoopCore::kMaxCommandsPerCycle,
              "a kill must be at most one loop cycle behind the commands queued before it");

}  // namespace

CommandDispatcher::CommandDispatcher(rt::SpscRing<Command>& to_loop, StatusBoard& board,
                                     DispatcherSettings settings)
    : to_loop_(to_loop), board_(board), settings_(settings) {}

Dispatched CommandDispatcher::dispatch(std::string_view line) {
  bump(counters_.requests);
  ParseResult parsed = parseRequest(line);
  if (!parsed.request) {
    bump(counters_.bad_requests);
    return {"error " + parsed.error, std::nullopt};
  }
  switch (parsed.request->kind) {
    case RequestKind::kStatus:
      return {status(), std::nullopt};
    case RequestKind::kSetpoint:
      return {setpoint(*parsed.request), std::nullopt};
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

bool CommandDispatcher::admits(CommandKind kind) const {
  return kind == CommandKind::kKill || to_loop_.producerFill() < settings_.queue_budget;
}

Dispatched CommandDispatcher::command(const Request& request) {
  Command cmd;
  cmd.kind = commandKind(request.kind);
  cmd.request_id = nextRequestId();
  if (!admits(cmd.kind) || !to_loop_.tryPush(cmd)) {
    bump(counters_.busy);
    return {"error busy", std::nullopt};
  }
  return {"", PendingCommand{request.kind, cmd.request_id}};
}

std::optional<std::string> CommandDispatcher::collect(const PendingCommand& pending) {
  const std::optional<EventRecord> reply = board_.takeReply(pending.request_id);
  if (!reply) {
    return std::nullopt;
  }
  if (reply->kind == EventKind::kCommandRefused) {
    bump(counters_.refused);
  }
  const std::optional<StatusBoard::Latest> latest = board_.latest();
  return formatCommandReply(pending.kind, *reply, latest ? latest->cycle.esc_stale_mask : 0);
}

std::string CommandDispatcher::timedOut() {
  bump(counters_.timeouts);
  return "error timeout";
}

std::string CommandDispatcher::setpoint(const Request& request) {
  Command cmd;
  cmd.kind = CommandKind::kSetpoint;
  cmd.request_id = nextRequestId();
  cmd.attitude_wxyz = request.attitude_wxyz;
  cmd.collective_thrust = request.collective_thrust;
  if (!admits(cmd.kind) || !to_loop_.tryPush(cmd)) {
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
