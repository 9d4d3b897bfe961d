#pragma once
// The loop's timing and fault counters as rt/qrecover/health reports them, accumulated from the
// cycle records on the telemetry thread: the start-to-start period of consecutive cycles over a
// window, and each cycle's wake-up lateness, binned over the whole run.
//
// Lateness is the cycle record's start time minus its deadline. The shell sleeps to absolute
// deadlines one period apart from the first (realtime/PeriodScheduler.hpp) and skips the ones
// an overrun passed, so cycle n (numbered from 0) woke for deadline first + (n + missed_n)
// periods, missed_n being the missed periods its record carries. The record's time is read a few
// hundred nanoseconds after the wake-up, which the lateness includes.
#include <array>
#include <cstdint>

#include "records/Records.hpp"
#include "telemetry/RecordMapping.hpp"

namespace qrecover::telemetry {

class LoopHealth {
 public:
  /// Upper edges of the lateness bins [ns]; the last bin holds everything above.
  static constexpr std::array<std::int64_t, 7> kLatenessEdgesNs{10'000,  20'000,  50'000,   100'000,
                                                                250'000, 500'000, 1'000'000};
  static constexpr std::size_t kBins = kLatenessEdgesNs.size() + 1;

  explicit LoopHealth(std::int64_t period_ns) noexcept : period_ns_(period_ns) {}

  /// Accounts one cycle. `first_deadline_ns` is the shell's first deadline [CLOCK_MONOTONIC ns];
  /// 0 when unknown (no lateness is then binned).
  void onCycle(const daemon::CycleRecord& record, std::int64_t first_deadline_ns) noexcept;

  /// Writes the timing and the latest cycle's counters into `out` and starts a new window.
  void fillAndRestartWindow(HealthMsg& out) noexcept;

  [[nodiscard]] const std::array<std::uint64_t, kBins>& histogram() const noexcept {
    return histogram_;
  }

 private:
  std::int64_t period_ns_;
  daemon::CycleRecord latest_{};
  bool any_ = false;
  std::int64_t previous_time_ns_ = 0;
  std::uint64_t previous_cycle_ = 0;
  // The window.
  std::uint32_t window_cycles_ = 0;
  std::uint32_t window_periods_ = 0;
  std::int64_t period_min_ns_ = 0;
  std::int64_t period_max_ns_ = 0;
  std::int64_t period_sum_ns_ = 0;
  std::int64_t lateness_max_ns_ = 0;
  // The run.
  std::int64_t lateness_max_run_ns_ = 0;
  std::array<std::uint64_t, kBins> histogram_{};
};

}  // namespace qrecover::telemetry
