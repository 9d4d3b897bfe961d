// The real-time shell's deadline arithmetic, deterministic: late wake-ups
// counted, overrun deadlines skipped and counted, never a catch-up burst.
#include <gtest/gtest.h>

#include "realtime/PeriodScheduler.hpp"

namespace {

using qrecover::daemon::PeriodScheduler;
constexpr std::int64_t kP = 1'000'000;  // 1 kHz

TEST(PeriodScheduler, OnTimeCyclesMissNothing) {
  PeriodScheduler s(kP, kP / 4);
  s.start(0);
  for (int i = 1; i <= 100; ++i) {
    EXPECT_EQ(s.deadline(), i * kP);
    s.onWake(s.deadline() + 10'000);
    s.onCycleEnd(s.deadline() + 200'000);
  }
  EXPECT_EQ(s.counters().cycles, 100U);
  EXPECT_EQ(s.counters().late_wakeups, 0U);
  EXPECT_EQ(s.counters().missed_periods, 0U);
  EXPECT_EQ(s.counters().first_deadline_ns, kP);
}

TEST(PeriodScheduler, ALateWakeUpIsCountedButNotSkipped) {
  PeriodScheduler s(kP, kP / 4);
  s.start(0);
  EXPECT_EQ(s.onWake(kP + 300'000), 300'000);
  s.onCycleEnd(kP + 400'000);
  EXPECT_EQ(s.counters().late_wakeups, 1U);
  EXPECT_EQ(s.counters().missed_periods, 0U);
  EXPECT_EQ(s.deadline(), 2 * kP);
  EXPECT_EQ(s.counters().max_lateness_ns, 300'000);
}

TEST(PeriodScheduler, AnOverrunSkipsEveryPassedDeadlineAndCountsThem) {
  PeriodScheduler s(kP, kP / 4);
  s.start(0);
  s.onWake(kP);
  s.onCycleEnd(kP + 40 * kP + 500);             // a 40 ms stall in the cycle at deadline 1 ms
  EXPECT_EQ(s.counters().missed_periods, 40U);  // deadlines 2..41 ms had no cycle
  EXPECT_EQ(s.deadline(), 42 * kP);             // the next one still ahead, no burst
  s.onWake(42 * kP + 1000);
  EXPECT_EQ(s.counters().missed_before_last_wake, 40U);
  EXPECT_EQ(s.counters().last_lateness_ns, 1000);
  // Periods the last cycle overruns come after it: not "before the last wake".
  s.onCycleEnd(45 * kP);
  EXPECT_EQ(s.counters().missed_periods, 43U);
  EXPECT_EQ(s.counters().missed_before_last_wake, 40U);
}

TEST(PeriodScheduler, TheScheduleAccountsForTheTimeOfTheLastWake) {
  // first deadline + (cycles - 1 + missed before the last wake) periods +
  // the last lateness is exactly when the last cycle woke.
  PeriodScheduler s(kP, kP / 4);
  s.start(5 * kP);
  std::int64_t woke = 0;
  for (int i = 0; i < 50; ++i) {
    woke = s.deadline() + (i % 7) * 90'000;
    s.onWake(woke);
    s.onCycleEnd(woke + (i % 10 == 3 ? 3 * kP : 100'000));
  }
  const auto& c = s.counters();
  EXPECT_EQ(c.first_deadline_ns +
                static_cast<std::int64_t>(c.cycles - 1 + c.missed_before_last_wake) * kP +
                c.last_lateness_ns,
            woke);
}

}  // namespace
