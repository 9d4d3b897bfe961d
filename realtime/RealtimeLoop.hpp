#pragma once
// The real-time shell's cycle: sleep to an absolute deadline, step the loop
// core, account late and missed periods. Runs on the thread that calls run()
// (made real-time beforehand, see RealtimeSetup.hpp) until `stop` is set, then
// lets the core shut down (zero commands, then DISARMED).
//
// The only system calls here are clock_nanosleep and whatever the core's I/O
// ports make (SocketCAN sendto/recvmsg); clock_gettime is the vDSO. Tests
// prove it with a seccomp allow-list installed through Hooks::after_warmup.
#include <time.h>

#include <atomic>
#include <cerrno>
#include <cstdint>

#include "realtime/MonotonicClock.hpp"
#include "realtime/PeriodScheduler.hpp"
#include "realtime/TestFaults.hpp"

namespace qrecover::daemon {

struct LoopHooks {
  std::uint64_t warmup_cycles = 0;
  /// Called once on the loop thread after warmup_cycles (tests: seccomp, counters).
  void (*after_warmup)(void* context) = nullptr;
  void* context = nullptr;
};

/// A wake-up this much after its deadline counts as late: a quarter period.
inline constexpr std::int64_t lateThresholdFor(std::int64_t period_ns) noexcept {
  return period_ns / 4;
}

inline void sleepUntil(std::int64_t deadline_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

template <class Core>
class RealtimeLoop {
 public:
  RealtimeLoop(Core& core, std::int64_t period_ns, const TestFaults& faults = {},
               const LoopHooks& hooks = {}) noexcept
      : core_(core),
        scheduler_(period_ns, lateThresholdFor(period_ns)),
        faults_(faults),
        hooks_(hooks) {}

  void run(const std::atomic<bool>& stop) noexcept {
    scheduler_.start(monotonicNowNs());
    while (!stop.load(std::memory_order_relaxed)) {
      sleepUntil(scheduler_.deadline());
      scheduler_.onWake(monotonicNowNs());
      core_.setShellCounters(scheduler_.counters().late_wakeups,
                             scheduler_.counters().missed_periods);
      core_.step();
      if constexpr (kTestHooks) {
        injectFaults();
      }
      scheduler_.onCycleEnd(monotonicNowNs());
      publishCounters();
      if (scheduler_.counters().cycles == hooks_.warmup_cycles && hooks_.after_warmup) {
        hooks_.after_warmup(hooks_.context);
      }
    }
    core_.shutdown();
  }

  const PeriodCounters& counters() const noexcept { return scheduler_.counters(); }
  /// Cycles, late wake-ups and missed periods, readable from other threads.
  std::uint64_t cycles() const noexcept { return cycles_.load(std::memory_order_relaxed); }
  std::uint64_t lateWakeups() const noexcept { return late_.load(std::memory_order_relaxed); }
  std::uint64_t missedPeriods() const noexcept { return missed_.load(std::memory_order_relaxed); }

 private:
  void injectFaults() noexcept {
    if (faults_.burn_ns > 0) {
      const std::int64_t until = monotonicNowNs() + faults_.burn_ns;
      while (monotonicNowNs() < until) {
      }
    }
    if (faults_.stall_at_cycle != 0 && scheduler_.counters().cycles == faults_.stall_at_cycle) {
      sleepUntil(monotonicNowNs() + faults_.stall_ns);
    }
  }

  void publishCounters() noexcept {
    const PeriodCounters& c = scheduler_.counters();
    cycles_.store(c.cycles, std::memory_order_relaxed);
    late_.store(c.late_wakeups, std::memory_order_relaxed);
    missed_.store(c.missed_periods, std::memory_order_relaxed);
  }

  Core& core_;
  PeriodScheduler scheduler_;
  TestFaults faults_;
  LoopHooks hooks_;
  std::atomic<std::uint64_t> cycles_{0};
  std::atomic<std::uint64_t> late_{0};
  std::atomic<std::uint64_t> missed_{0};
};

}  // namespace qrecover::daemon
