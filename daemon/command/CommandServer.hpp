#pragma once
// The daemon's command socket: the only way to arm the vehicle (there is no network path).
//
// One normal-priority thread polls the listening socket and every client; each request line
// becomes a Command with a fresh request_id pushed into the SPSC ring to the loop, and the reply
// is the loop's answer as it shows up on the StatusBoard (fed by the telemetry thread, whose
// listener wakes this thread). Nothing here waits for the loop, so that a kill always gets
// through:
// - one request in flight per client: a client's next line is read only once its arm, disarm or
//   kill has been answered (or timed out), so a client that pipelines waits for its own
//   replies and cannot make others wait;
// - the ring keeps room for kill (CommandDispatcher), so a kill is taken within two loop
//   cycles of its arrival whatever the other clients have queued;
// - a client that is idle gives its slot up: when every slot is taken, the one idle longest
//   makes room for the new connection, and any client idle for idle_timeout is closed.
//
// The loop's side of the contract: for every kArm, kDisarm and kKill it pushes exactly one
// EventRecord kCommandAccepted or kCommandRefused carrying the command's request_id (refused:
// with a Reason, and the motor for kEscStale). Setpoints are not answered.
#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "config/Config.hpp"
#include "daemon/command/CommandDispatcher.hpp"
#include "daemon/command/ControlSocket.hpp"
#include "daemon/command/LineAssembler.hpp"
#include "daemon/command/PeerAccess.hpp"

namespace qrecover::daemon {

struct CommandServerOptions {
  /// How long an arm, disarm or kill waits for the loop's reply before `error timeout`.
  std::chrono::milliseconds reply_timeout{500};
  std::size_t max_clients = 16;
  /// A client with no request in flight that sends nothing for this long is closed.
  std::chrono::milliseconds idle_timeout{60000};
  WarnFn warn;  ///< warnings (group missing, denied peers); empty: stderr
};

struct CommandServerStats {
  std::uint64_t connections = 0;           ///< accepted and allowed
  std::uint64_t denied = 0;                ///< failed the SO_PEERCRED check
  std::uint64_t rejected_too_many = 0;     ///< max_clients connected, each with a request
  std::uint64_t evicted_idle = 0;          ///< gave their slot up to a new connection
  std::uint64_t closed_idle = 0;           ///< idle for idle_timeout
  std::uint64_t dropped_slow_readers = 0;  ///< did not read their replies
  DispatcherStats requests;
};

class CommandServer {
 public:
  CommandServer(const config::Command& config, rt::SpscRing<Command>& to_loop, StatusBoard& board,
                CommandServerOptions options = {});
  ~CommandServer();
  CommandServer(const CommandServer&) = delete;
  CommandServer& operator=(const CommandServer&) = delete;

  /// Creates the socket (see openControlSocket) and starts the thread. Throws
  /// std::runtime_error, naming the path, if the socket cannot be created.
  void start();
  /// Wakes and joins the thread, closes every connection (requests in flight get no reply) and
  /// removes the socket file if it is still ours. Idempotent.
  void stop();

  /// False when the group did not exist and the socket fell back to mode 0600.
  bool groupAccess() const { return socket_.group.has_value(); }
  CommandServerStats stats() const;

 private:
  using Clock = std::chrono::steady_clock;

  struct InFlight {
    PendingCommand command;
    Clock::time_point deadline;
  };

  struct Client {
    Fd fd;
    LineAssembler lines;
    std::optional<InFlight> in_flight;  ///< while set, its next lines wait unread
    Clock::time_point last_active;      ///< connected, last bytes read or last reply
    bool input_ended = false;           ///< end of file read
    bool closing = false;
  };

  void run();
  int pollTimeoutMs(Clock::time_point now) const;
  void acceptClients(Clock::time_point now);
  bool makeRoom();
  void serviceClient(Client& client, Clock::time_point now);
  void advance(Client& client);
  void collectReply(Client& client, Clock::time_point now);
  void closeIdleClients(Clock::time_point now);
  void reply(Client& client, const std::string& line);
  void refuse(Fd fd, const char* line);

  const config::Command config_;
  CommandServerOptions options_;
  CommandDispatcher dispatcher_;
  ControlSocket socket_;
  StatusBoard& board_;
  std::optional<PeerAccess> access_;
  Fd wake_;     ///< eventfd: stop() writes it to end the poll
  Fd replies_;  ///< eventfd: the board's listener writes it when a reply came
  std::vector<std::unique_ptr<Client>> clients_;
  std::thread thread_;

  std::atomic<std::uint64_t> connections_{0};
  std::atomic<std::uint64_t> denied_{0};
  std::atomic<std::uint64_t> rejected_too_many_{0};
  std::atomic<std::uint64_t> evicted_idle_{0};
  std::atomic<std::uint64_t> closed_idle_{0};
  std::atomic<std::uint64_t> dropped_slow_readers_{0};
};

}  // namespace qrecover::daemon
