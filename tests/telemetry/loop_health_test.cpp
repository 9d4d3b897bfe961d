// LoopHealth: periods between consecutive cycles, wake-up lateness against the shell's deadlines
// (first + (n + missed) periods, cycles from 0), the bins and the 99th percentile; RecordMapping's
// copies.
#include <gtest/gtest.h>

#include <numeric>

#include "telemetry/LoopHealth.hpp"
#include "telemetry/RecordMapping.hpp"

namespace {

using qrecover::daemon::CycleRecord;
using qrecover::daemon::EventKind;
using qrecover::daemon::EventRecord;
using qrecover::daemon::Reason;
using qrecover::telemetry::HealthMsg;
using qrecover::telemetry::LoopHealth;

constexpr std::int64_t kPeriod = 1'000'000;
constexpr std::int64_t kFirst = 5'000'000'000;

CycleRecord cycleAt(std::uint64_t n, std::int64_t lateness_ns, std::uint64_t missed = 0) {
  CycleRecord r{};
  r.cycle = n;
  r.missed_periods = missed;
  r.time_ns = kFirst + static_cast<std::int64_t>(n + missed) * kPeriod + lateness_ns;
  return r;
}

TEST(LoopHealth, LatenessIsMeasuredAgainstTheDeadlineAfterMissedPeriods) {
  LoopHealth health(kPeriod);
  health.onCycle(cycleAt(1, 5'000), kFirst);
  health.onCycle(cycleAt(2, 30'000), kFirst);
  // Cycle 2 overran two periods: cycle 3 wakes for deadline first + 4 periods.
  health.onCycle(cycleAt(3, 700'000, 2), kFirst);
  health.onCycle(cycleAt(4, 5'000, 2), kFirst);
  HealthMsg msg{};
  health.fillAndRestartWindow(msg);
  EXPECT_EQ(msg.lateness_max_ns, 700'000);
  EXPECT_EQ(msg.lateness_max_ns_run, 700'000);
  // < 10 us: 2, < 50 us: 1, < 1 ms: 1.
  EXPECT_EQ(msg.lateness_histogram[0], 2U);
  EXPECT_EQ(msg.lateness_histogram[2], 1U);
  EXPECT_EQ(msg.lateness_histogram[6], 1U);
  EXPECT_EQ(std::accumulate(std::begin(msg.lateness_histogram), std::end(msg.lateness_histogram),
                            std::uint64_t{0}),
            4U);
  EXPECT_EQ(msg.lateness_p99_ns, 1'000'000);
  EXPECT_EQ(msg.window_cycles, 4U);
  // Periods: 1.025 ms, 3.67 ms, 0.305 ms.
  EXPECT_EQ(msg.period_min_ns, kPeriod + 5'000 - 700'000);
  EXPECT_EQ(msg.period_max_ns, 3 * kPeriod + 700'000 - 30'000);
  EXPECT_EQ(msg.cycle, 4U);
  EXPECT_EQ(msg.missed_periods, 2U);
}

TEST(LoopHealth, AWindowStartsAfreshButTheRunKeepsItsWorst) {
  LoopHealth health(kPeriod);
  health.onCycle(cycleAt(1, 900'000), kFirst);
  HealthMsg first{};
  health.fillAndRestartWindow(first);
  health.onCycle(cycleAt(2, 1'000), kFirst);
  health.onCycle(cycleAt(3, 2'000), kFirst);
  HealthMsg second{};
  health.fillAndRestartWindow(second);
  EXPECT_EQ(second.window_cycles, 2U);
  EXPECT_EQ(second.lateness_max_ns, 2'000);
  EXPECT_EQ(second.lateness_max_ns_run, 900'000);
  // The window's first period reaches back to the previous window's last cycle.
  EXPECT_EQ(second.period_min_ns, kPeriod + 1'000 - 900'000);
  EXPECT_EQ(second.period_max_ns, kPeriod + 1'000);
  EXPECT_EQ(second.period_mean_ns, (2 * kPeriod + 2'000 - 900'000) / 2);
}

TEST(LoopHealth, NoPeriodAcrossACycleTheRingDropped) {
  LoopHealth health(kPeriod);
  health.onCycle(cycleAt(1, 0), kFirst);
  health.onCycle(cycleAt(5, 0), kFirst);  // 2..4 dropped
  HealthMsg msg{};
  health.fillAndRestartWindow(msg);
  EXPECT_EQ(msg.period_max_ns, 0);
  EXPECT_EQ(msg.window_cycles, 2U);
}

TEST(LoopHealth, WithoutTheFirstDeadlineNoLatenessIsBinned) {
  LoopHealth health(kPeriod);
  health.onCycle(cycleAt(1, 0), 0);
  HealthMsg msg{};
  health.fillAndRestartWindow(msg);
  EXPECT_EQ(std::accumulate(std::begin(msg.lateness_histogram), std::end(msg.lateness_histogram),
                            std::uint64_t{0}),
            0U);
}

TEST(RecordMapping, EventNamesAndCodesAreTheDaemons) {
  EventRecord e{};
  e.kind = EventKind::kCommandRefused;
  e.reason = Reason::kImuNotReady;
  e.request_id = 7;
  e.value = 3;
  e.seq = 42;
  qrecover::telemetry::EventMsg msg{};
  qrecover::telemetry::toEventMsg(e, msg);
  EXPECT_EQ(msg.seq, 42U);
  EXPECT_STREQ(msg.kind_name, "command_refused");
  EXPECT_STREQ(msg.reason_name, "imu_not_ready");
  EXPECT_EQ(msg.kind, static_cast<std::uint8_t>(EventKind::kCommandRefused));
  EXPECT_EQ(msg.request_id, 7U);
  EXPECT_EQ(msg.value, 3U);
}

TEST(RecordMapping, BoundedStringsAreCutAndTerminated) {
  char out[5];
  qrecover::telemetry::copyBounded(out, "collision");
  EXPECT_STREQ(out, "coll");
  qrecover::telemetry::copyBounded(out, nullptr);
  EXPECT_STREQ(out, "");
}

}  // namespace
