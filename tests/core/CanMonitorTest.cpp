// CanMonitor on hand-made transport counters: the link's edges, and the error-frame and
// queue-full counts reported at most once a second with everything since the last report.
#include <gtest/gtest.h>

#include "daemon/core/CanMonitor.hpp"
#include "tests/core/CollectingSink.hpp"

namespace qrecover::daemon {
namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(CanMonitor, TheLinkGoingDownAndComingBackIsOneEventEach) {
  test::CollectingSink sink;
  CanMonitor monitor;
  can::TransportCounters c;
  monitor.observe(c, 1 * kMs, sink);
  EXPECT_TRUE(sink.events().empty()) << "an open link is not news";
  c.link_losses = 1;
  monitor.observe(c, 2 * kMs, sink);
  monitor.observe(c, 3 * kMs, sink);
  EXPECT_FALSE(monitor.linkUp());
  c.reopens = 1;
  monitor.observe(c, 4 * kMs, sink);
  EXPECT_TRUE(monitor.linkReturned());
  monitor.observe(c, 5 * kMs, sink);
  EXPECT_FALSE(monitor.linkReturned()) << "an edge, for one cycle";
  const auto down = sink.events(EventKind::kCanLinkDown);
  const auto up = sink.events(EventKind::kCanLinkUp);
  ASSERT_EQ(down.size(), 1U);
  ASSERT_EQ(up.size(), 1U);
  EXPECT_EQ(down[0].time_ns, 2 * kMs);
  EXPECT_EQ(down[0].reason, Reason::kCanLinkDown);
  EXPECT_EQ(up[0].time_ns, 4 * kMs);
}

TEST(CanMonitor, CountsAreReportedAtMostOnceASecondAndNoneIsLost) {
  test::CollectingSink sink;
  CanMonitor monitor;
  can::TransportCounters c;
  for (int ms = 1; ms <= 2500; ++ms) {
    c.error_frames_received += 3;
    c.tx_dropped_queue_full += 1;
    monitor.observe(c, ms * kMs, sink);
  }
  const auto errors = sink.events(EventKind::kCanErrorFrames);
  const auto dropped = sink.events(EventKind::kCanTxDropped);
  ASSERT_EQ(errors.size(), 3U);  // at 1, 1001 and 2001 ms
  EXPECT_EQ(errors[0].value, 3U);
  EXPECT_EQ(errors[1].value, 3000U);
  EXPECT_EQ(errors[1].time_ns, 1001 * kMs);
  EXPECT_EQ(errors[0].reason, Reason::kCanBusErrors);
  ASSERT_EQ(dropped.size(), 3U);
  EXPECT_EQ(dropped[0].value + dropped[1].value + dropped[2].value, 2001U);
  EXPECT_EQ(dropped[0].reason, Reason::kCanQueueFull);
}

TEST(CanMonitor, ABusOffNamesTheReport) {
  test::CollectingSink sink;
  CanMonitor monitor;
  can::TransportCounters c;
  c.error_frames_received = 1;
  c.error_frames[static_cast<std::size_t>(can::CanErrorClass::kBusOff)] = 1;
  monitor.observe(c, 1 * kMs, sink);
  c.error_frames_received = 2;
  monitor.observe(c, 2000 * kMs, sink);
  const auto errors = sink.events(EventKind::kCanErrorFrames);
  ASSERT_EQ(errors.size(), 2U);
  EXPECT_EQ(errors[0].reason, Reason::kCanBusOff);
  EXPECT_EQ(errors[1].reason, Reason::kCanBusErrors) << "no new bus-off since";
}

}  // namespace
}  // namespace qrecover::daemon
