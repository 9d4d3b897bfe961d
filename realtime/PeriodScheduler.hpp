#pragma once
// The arithmetic of a fixed-rate loop on absolute deadlines, apart from the
// sleeping, so it can be tested deterministically. A late wake-up is counted;
// periods whose deadline already passed are counted as missed and skipped,
// never run as a burst of catch-up cycles (which would send the ESCs a burst
// of stale commands).
#include <cstdint>

namespace qrecover::daemon {

struct PeriodCounters {
  std::uint64_t cycles = 0;
  std::uint64_t late_wakeups = 0;    ///< woke more than late_threshold_ns after the deadline
  std::uint64_t missed_periods = 0;  ///< deadlines skipped because a cycle overran them
  std::int64_t max_lateness_ns = 0;
  /// The first deadline [ns, CLOCK_MONOTONIC] and the lateness of the latest
  /// cycle: the latest cycle woke at first_deadline_ns + (cycles - 1 +
  /// missed_before_last_wake) periods + last_lateness_ns, which tests check
  /// against the kernel timestamps of a bus capture.
  std::int64_t first_deadline_ns = 0;
  std::int64_t last_lateness_ns = 0;
  /// missed_periods as the latest cycle woke: periods the last cycle overran
  /// come after its traffic and must not be counted against it.
  std::uint64_t missed_before_last_wake = 0;
};

class PeriodScheduler {
 public:
  /// `late_threshold_ns`: a wake-up this much after its deadline counts as late.
  PeriodScheduler(std::int64_t period_ns, std::int64_t late_threshold_ns) noexcept
      : period_ns_(period_ns), late_threshold_ns_(late_threshold_ns) {}

  /// Starts the schedule: the first deadline is one period after `now_ns`.
  void start(std::int64_t now_ns) noexcept {
    deadline_ns_ = now_ns + period_ns_;
    counters_.first_deadline_ns = deadline_ns_;
  }

  /// The absolute time to sleep until [ns, CLOCK_MONOTONIC].
  std::int64_t deadline() const noexcept { return deadline_ns_; }

  /// The loop woke at `now_ns` for the current deadline: accounts lateness.
  /// Returns the lateness [ns].
  std::int64_t onWake(std::int64_t now_ns) noexcept {
    const std::int64_t lateness = now_ns - deadline_ns_;
    counters_.last_lateness_ns = lateness;
    counters_.missed_before_last_wake = counters_.missed_periods;
    ++counters_.cycles;
    if (lateness > late_threshold_ns_) {
      ++counters_.late_wakeups;
    }
    if (lateness > counters_.max_lateness_ns) {
      counters_.max_lateness_ns = lateness;
    }
    return lateness;
  }

  /// The cycle's work ended at `now_ns`: moves to the next deadline still in
  /// the future, counting every one skipped on the way.
  void onCycleEnd(std::int64_t now_ns) noexcept {
    deadline_ns_ += period_ns_;
    if (now_ns >= deadline_ns_) {
      const std::int64_t skipped = (now_ns - deadline_ns_) / period_ns_ + 1;
      counters_.missed_periods += static_cast<std::uint64_t>(skipped);
      deadline_ns_ += skipped * period_ns_;
    }
  }

  const PeriodCounters& counters() const noexcept { return counters_; }
  std::int64_t period() const noexcept { return period_ns_; }

 private:
  std::int64_t period_ns_;
  std::int64_t late_threshold_ns_;
  std::int64_t deadline_ns_ = 0;
  PeriodCounters counters_{};
};

}  // namespace qrecover::daemon
