#pragma once
// One request line in, one reply line out: parses the line and queues the Command to the loop;
// an arm, disarm or kill is answered later, when the loop's answer is on the StatusBoard
// (collect), so that the server never waits for it. Lives on the command server's thread, which
// is therefore the command ring's single producer; the counters may be read from any thread.
//
// Kill has the ring to itself beyond queue_budget: the other commands may fill the ring only up
// to what the loop takes in one cycle, so a kill is never behind more than one cycle's worth of
// commands, and never finds the ring full of setpoints.
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "daemon/command/CommandProtocol.hpp"
#include "daemon/command/StatusBoard.hpp"
#include "daemon/rt/SpscRing.hpp"
#include "records/Command.hpp"

namespace qrecover::daemon {

struct DispatcherSettings {
  /// Commands other than kill queued only while the ring holds fewer than this: the loop's
  /// LoopCore::kMaxCommandsPerCycle (CommandDispatcher.cpp checks that the two agree).
  std::size_t queue_budget = 16;
};

/// An arm, disarm or kill queued to the loop, whose reply is still to come.
struct PendingCommand {
  RequestKind kind = RequestKind::kArm;
  std::uint32_t request_id = 0;
};

/// What a request line came to: a reply now, or a command whose reply comes from collect().
struct Dispatched {
  std::string reply;  ///< without '\n'; empty when `pending`
  std::optional<PendingCommand> pending;
};

struct DispatcherStats {
  std::uint64_t requests = 0;
  std::uint64_t bad_requests = 0;  ///< did not parse
  std::uint64_t busy = 0;          ///< no room in the ring to the loop (or past the budget)
  std::uint64_t timeouts = 0;      ///< no reply event in time
  std::uint64_t refused = 0;
};

class CommandDispatcher {
 public:
  CommandDispatcher(rt::SpscRing<Command>& to_loop, StatusBoard& board,
                    DispatcherSettings settings);

  /// Handles `line` (one request, without '\n'). Never blocks.
  Dispatched dispatch(std::string_view line);

  /// The reply to `pending` once the loop's answer is on the board, else empty.
  std::optional<std::string> collect(const PendingCommand& pending);

  /// The reply to a pending command the loop did not answer in time (counted).
  std::string timedOut();

  DispatcherStats stats() const;

 private:
  std::string status() const;
  Dispatched command(const Request& request);
  bool admits(CommandKind kind) const;
  std::string setpoint(const Request& request);
  std::uint32_t nextRequestId();

  rt::SpscRing<Command>& to_loop_;
  StatusBoard& board_;
  const DispatcherSettings settings_;
  std::uint32_t last_request_id_ = 0;
  std::optional<std::chrono::steady_clock::time_point> last_setpoint_;

  struct Counters {
    std::atomic<std::uint64_t> requests{0};
    std::atomic<std::uint64_t> bad_requests{0};
    std::atomic<std::uint64_t> busy{0};
    std::atomic<std::uint64_t> timeouts{0};
    std::atomic<std::uint64_t> refused{0};
  } counters_;
};

}  // namespace qrecover::daemon
