#pragma once
// The daemon's command socket: the only way to arm the vehicle (there is no network path).
//
// One normal-priority thread polls the listening socket and every client; each request line
// becomes a Command with a fresh request_id pushed into the SPSC ring to the loop, and the reply
// is the loop's answer as it shows up on the StatusBoard (fed by the telemetry thread). The
// thread handles one request at a time, so a request that waits for the loop (at most
// reply_timeout, and only if the loop has stopped answering) delays the other clients: simpler
// than per-request state, and the loop answers within a cycle or two when it runs.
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
  std::chrono::milliseconds reply_timeout{500};
  std::size_t max_clients = 16;
  WarnFn warn;  ///< warnings (group missing, denied peers); empty: stderr
};

struct CommandServerStats {
  std::uint64_t connections = 0;           ///< accepted and allowed
  std::uint64_t denied = 0;                ///< failed the SO_PEERCRED check
  std::uint64_t rejected_too_many = 0;     ///< max_clients were already connected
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
  /// Wakes and joins the thread (after the request in hand, so within reply_timeout), closes
  /// every connection and removes the socket file if it is still ours. Idempotent.
  void stop();

  /// False when the group did not exist and the socket fell back to mode 0600.
  bool groupAccess() const { return socket_.group.has_value(); }
  CommandServerStats stats() const;

 private:
  struct Client {
    Fd fd;
    LineAssembler lines;
    bool closing = false;
  };

  void run();
  void acceptClients();
  void serviceClient(Client& client);
  void handleLines(Client& client);
  void reply(Client& client, const std::string& line);
  void refuse(Fd fd, const char* line);

  const config::Command config_;
  CommandServerOptions options_;
  CommandDispatcher dispatcher_;
  ControlSocket socket_;
  std::optional<PeerAccess> access_;
  Fd wake_;  ///< eventfd: stop() writes it to end the poll
  std::vector<std::unique_ptr<Client>> clients_;
  std::thread thread_;

  std::atomic<std::uint64_t> connections_{0};
  std::atomic<std::uint64_t> denied_{0};
  std::atomic<std::uint64_t> rejected_too_many_{0};
  std::atomic<std::uint64_t> dropped_slow_readers_{0};
};

}  // namespace qrecover::daemon
