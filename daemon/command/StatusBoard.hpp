#pragma once
// Where the command socket learns what the loop did: the telemetry thread hands every record it
// drains from the loop's output ring to update(); the command server reads the latest cycle for
// `status` and takes here the reply event to each arm/disarm/kill it queued, when its listener
// says one came (the server never waits on the board, so that one client's reply cannot hold up
// the others).
//
// A mutex is fine: both sides run at normal priority, and the loop itself never touches the
// board.
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>

#include "records/Records.hpp"

namespace qrecover::daemon {

/// Where the DDS telemetry stands (`qrecoverctl status`: telemetry=off|starting|up|down).
enum class TelemetryStatus : std::uint8_t {
  kOff,       ///< dds.enabled = false
  kStarting,  ///< not tried yet
  kUp,
  kDown,  ///< Cyclone refused; the telemetry thread tries again
};

const char* toString(TelemetryStatus status) noexcept;

class StatusBoard {
 public:
  struct Latest {
    CycleRecord cycle;
    std::chrono::steady_clock::time_point received;  ///< when update() saw it
  };

  /// Replies kept for requests nobody waits for yet (or any more): the oldest go first.
  static constexpr std::size_t kDefaultReplyCapacity = 64;

  explicit StatusBoard(std::size_t reply_capacity = kDefaultReplyCapacity);

  /// Keeps a cycle record as the latest, or an event that answers a request (kCommandAccepted
  /// or kCommandRefused with a non-zero request_id) as a reply. Other events are ignored.
  void update(const Record& record);

  /// The latest cycle record; empty before the first.
  std::optional<Latest> latest() const;

  /// The reply to `request_id`, consumed; empty if it has not come (yet).
  std::optional<EventRecord> takeReply(std::uint32_t request_id);

  /// Called on the updating thread after each reply is kept; empty: nobody. Once this returns,
  /// the previous listener is no longer running and will not be called again. It must not call
  /// the board.
  void setReplyListener(std::function<void()> listener);

  /// Replies discarded because reply_capacity was exceeded.
  std::uint64_t repliesDropped() const;

  void setTelemetry(TelemetryStatus status) noexcept {
    telemetry_.store(status, std::memory_order_relaxed);
  }
  [[nodiscard]] TelemetryStatus telemetry() const noexcept {
    return telemetry_.load(std::memory_order_relaxed);
  }

 private:
  const std::size_t reply_capacity_;
  mutable std::mutex mutex_;
  std::function<void()> reply_listener_;
  std::optional<Latest> latest_;
  std::deque<EventRecord> replies_;
  std::uint64_t replies_dropped_ = 0;
  std::atomic<TelemetryStatus> telemetry_{TelemetryStatus::kOff};
};

}  // namespace qrecover::daemon
