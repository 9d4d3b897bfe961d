#pragma once
// Where the command socket learns what the loop did: the telemetry thread hands every record it
// drains from the loop's output ring to update(); the command server reads the latest cycle for
// `status` and waits here for the reply event to each arm/disarm/kill it queued.
//
// A mutex and a condition variable are fine: both sides run at normal priority, and the loop
// itself never touches the board.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>

#include "daemon/core/Records.hpp"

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

  /// The reply to `request_id`, consumed; empty if none came within `timeout`. A reply that
  /// arrived before the call is found too.
  std::optional<EventRecord> waitReply(std::uint32_t request_id, std::chrono::milliseconds timeout);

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
  std::condition_variable reply_arrived_;
  std::optional<Latest> latest_;
  std::deque<EventRecord> replies_;
  std::uint64_t replies_dropped_ = 0;
  std::atomic<TelemetryStatus> telemetry_{TelemetryStatus::kOff};
};

}  // namespace qrecover::daemon
