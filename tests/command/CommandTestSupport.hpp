#pragma once
// What the command tests share: a temp dir, a fake loop answering through the StatusBoard, a raw
// line client, a subprocess runner (for qrecoverctl) and a forked client with another identity.
#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "daemon/command/Fd.hpp"
#include "daemon/command/StatusBoard.hpp"
#include "daemon/rt/SpscRing.hpp"
#include "records/Command.hpp"

namespace qrecover::daemon::testing {

/// A fresh directory under /tmp (short: sun_path has 108 bytes), mode 0755 so that a child
/// running as nobody can reach a socket inside; removed with its contents.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// Stands in for the real-time loop: pops Commands from the ring and answers arm/disarm/kill
/// with the events the real loop publishes (a cycle record first, then the reply), straight
/// into the StatusBoard where the telemetry thread would put them.
class FakeLoop {
 public:
  FakeLoop(rt::SpscRing<Command>& ring, StatusBoard& board) : ring_(ring), board_(board) {}
  ~FakeLoop() { stop(); }
  FakeLoop(const FakeLoop&) = delete;
  FakeLoop& operator=(const FakeLoop&) = delete;

  /// Publishes a first cycle record (unless told not to) and starts popping.
  void start(bool publish_first_cycle = true);
  /// Runs as LoopCore does: one cycle every `period`, taking at most kMaxCommandsPerCycle
  /// commands from the ring in each, so that tests can count cycles instead of time.
  void startPeriodic(std::chrono::milliseconds period);
  void stop();

  void setEscStaleMask(std::uint8_t mask) { stale_mask_.store(mask); }
  /// false: commands are still popped, but never answered (the server must time out).
  void setAnswering(bool answering) { answering_.store(answering); }

  std::vector<Command> received() const;
  /// Periodic only: the cycles completed so far, and the cycle that carried out the first kill.
  std::uint64_t cycles() const { return cycles_.load(); }
  std::optional<std::uint64_t> killedInCycle() const;
  /// Waits until `count` commands have been popped; false on timeout.
  bool waitForCommands(std::size_t count, std::chrono::milliseconds timeout) const;

 private:
  void run();
  void runPeriodic(std::chrono::milliseconds period);
  void handle(const Command& command);
  void publishCycle();

  rt::SpscRing<Command>& ring_;
  StatusBoard& board_;
  std::atomic<std::uint8_t> stale_mask_{0};
  std::atomic<bool> answering_{true};
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> cycles_{0};
  std::thread thread_;
  // Only the loop thread touches the state and the cycle counter.
  VehicleState state_ = VehicleState::kDisarmed;
  std::uint64_t cycle_ = 0;
  std::optional<Command> last_setpoint_;
  mutable std::mutex mutex_;
  std::vector<Command> received_;
  std::optional<std::uint64_t> killed_in_cycle_;
};

/// A plain client of the socket, speaking raw bytes.
class RawClient {
 public:
  /// Connects or fails the current test (ADD_FAILURE) and stays unconnected.
  explicit RawClient(const std::filesystem::path& socket);
  bool connected() const { return static_cast<bool>(fd_); }
  void send(const std::string& bytes);
  void shutdownWrite();
  /// The next line without '\n'; empty optional at end of file or after `timeout`.
  std::optional<std::string> readLine(
      std::chrono::milliseconds timeout = std::chrono::milliseconds(3000));

 private:
  Fd fd_;
  std::string input_;
};

/// A client that writes `arm` lines as fast as the socket takes them, and reads its replies so
/// that it is never dropped as a slow reader, on a thread of its own until destroyed.
class Pipeliner {
 public:
  explicit Pipeliner(const std::filesystem::path& socket);
  ~Pipeliner();
  Pipeliner(const Pipeliner&) = delete;
  Pipeliner& operator=(const Pipeliner&) = delete;

  std::size_t replies() const { return replies_.load(); }
  /// The first reply line, or empty before it.
  std::string firstReply() const;

 private:
  void run();

  Fd fd_;
  std::atomic<bool> stop_{false};
  std::atomic<std::size_t> replies_{0};
  mutable std::mutex mutex_;
  std::string first_reply_;
  std::thread thread_;
};

/// Polls `done` every millisecond until it holds or `timeout` passes; its last value.
bool waitUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout);

/// One request, one reply, on a connection of its own.
std::string requestLine(const std::filesystem::path& socket, const std::string& line);

struct ProcessResult {
  int exit_code = -1;  ///< -1: killed by a signal or not started
  std::string out;
  std::string err;
};

/// Runs argv[0] with `input` on stdin; killed after 30 s.
ProcessResult runProcess(const std::vector<std::string>& argv, const std::string& input = "");

/// qrecoverctl (built with the tests) with `args`.
ProcessResult runCtl(const std::vector<std::string>& args, const std::string& input = "");

/// In a forked child with uid `uid`, gid `gid` and the supplementary groups `groups` (none by
/// default): connects to `socket`, sends `request`, half-closes and returns everything read up
/// to end of file, or "connect failed: errno N". Requires root.
std::string requestAs(const std::filesystem::path& socket, uid_t uid, gid_t gid,
                      const std::string& request, const std::vector<gid_t>& groups = {});

/// The uid and primary gid of the user `nobody` (65534 if the database has none).
uid_t nobodyUid();
gid_t nobodyGid();

}  // namespace qrecover::daemon::testing
