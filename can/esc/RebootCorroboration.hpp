#pragma once
// Whether one ESC rebooted, from two independent things it says of itself: a NodeStatus uptime that
// went backwards alone is only a candidate, since any node on the bus can send a NodeStatus with
// the ESC's node id. A candidate becomes a reboot when
//   - fast: the ESC's esc.Status stream restarted too: an esc.Status with transfer id 0 that does
//     not follow the one before (a node counts its transfer ids from 0 at boot and AM32 sends its
//     first esc.Status and NodeStatus right after start-up), at a time that fits the boot the low
//     uptime says; or
//   - slow: a later NodeStatus, at least half a period after the candidate, counts on from it (a
//     higher uptime that fits the same boot) and not from the old count. This catches the reboot
//     whose first esc.Status happened to follow the last one (transfer id 31 before it: one in 32)
//     and the one whose first frames were lost, one NodeStatus period later.
// A NodeStatus that goes on with the old count drops the candidate: a single spoofed frame, or any
// number of them between the ESC's own heartbeats, never counts a reboot. The same holds for an
// uptime that jumps forward: it replaces the count only when corroborated the slow way.
//
// Each NodeStatus's uptime u received at time t says the node booted in (t - u - 1 s, t - u];
// two NodeStatus belong to one count when their boot intervals overlap (with kSlackNs for the
// receive stamps). Pure: no clock, no allocation; times are receive stamps [ns, monotonic].
#include <cstdint>

namespace qrecover::can {

class RebootCorroboration {
 public:
  /// A candidate waits this long at most for its corroboration [ns].
  static constexpr std::int64_t kCandidateLifetimeNs = 3'000'000'000;
  /// The slow corroboration comes at least this long after the candidate [ns].
  static constexpr std::int64_t kMinCountingGapNs = 500'000'000;
  /// Receive stamps may be late by this much (the loop's poll, the bus) [ns].
  static constexpr std::int64_t kSlackNs = 100'000'000;
  /// An ESC sends its first esc.Status within this long of its boot [ns].
  static constexpr std::int64_t kFirstStatusWithinNs = 100'000'000;

  /// A NodeStatus from the ESC; true when it completes a reboot (corroborated).
  bool onNodeStatus(std::uint32_t uptime_s, std::int64_t time_ns) noexcept;
  /// An esc.Status transfer from the ESC; true when it completes a reboot (corroborated).
  bool onEscStatus(std::uint8_t transfer_id, std::int64_t time_ns) noexcept;

  /// A falling (or jumping) uptime is waiting for its corroboration.
  [[nodiscard]] bool candidatePending() const noexcept { return candidate_.valid; }

 private:
  /// The boot time a count implies: in (earliest_ns, latest_ns].
  struct Boot {
    bool valid = false;
    std::int64_t earliest_ns = 0;
    std::int64_t latest_ns = 0;
    std::uint32_t uptime_s = 0;  ///< of the NodeStatus that gave it
    std::int64_t seen_ns = 0;    ///< its receive time
  };

  static Boot bootOf(std::uint32_t uptime_s, std::int64_t time_ns) noexcept;
  static bool sameCount(const Boot& a, const Boot& b) noexcept;
  /// A restart of the esc.Status stream at restart_ns fits the boot `boot` implies.
  static bool restartFits(const Boot& boot, std::int64_t restart_ns) noexcept;
  bool adopt(const Boot& boot) noexcept;  ///< the candidate is the count now; true: a reboot

  Boot count_;      // the count the ESC's heartbeats follow
  Boot candidate_;  // a count one NodeStatus claimed, not yet corroborated
  bool status_seen_ = false;
  std::uint8_t last_transfer_id_ = 0;
  bool restart_seen_ = false;
  std::int64_t restart_ns_ = 0;  // the latest esc.Status restart
};

}  // namespace qrecover::can
