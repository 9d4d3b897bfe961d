// DdsTelemetry on the daemon's telemetry thread: while another process holds the publisher's
// ports, DDS cannot start, and the journal, the status board and --record (here: a collector)
// still get every record; the telemetry tries again with a backoff, says so once, and comes up
// once the ports are free, with its start's failures in Health_.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "daemon/rt/SpscRing.hpp"
#include "realtime/TelemetryThread.hpp"
#include "telemetry/DdsTelemetry.hpp"
#include "tests/telemetry/PortSquatter.hpp"

namespace {

using namespace std::chrono_literals;
using qrecover::daemon::CycleRecord;
using qrecover::daemon::Record;
using namespace qrecover::telemetry;

class Collector final : public qrecover::daemon::RecordConsumer {
 public:
  void consume(const Record& /*record*/) override { count.fetch_add(1); }
  std::atomic<std::uint64_t> count{0};
};

// Cycles 1 ms apart in the loop's time, pushed as the loop would, drained by the thread.
class Loop {
 public:
  explicit Loop(qrecover::rt::SpscRing<Record>& ring) : ring_(ring) {}
  void run(std::int64_t duration_ns) {
    for (const std::int64_t end = time_ns_ + duration_ns; time_ns_ < end; time_ns_ += 1'000'000) {
      CycleRecord r{};
      r.cycle = cycle_++;
      r.time_ns = time_ns_;
      while (!ring_.tryPush(Record::of(r))) {
        std::this_thread::sleep_for(1ms);
      }
    }
  }
  [[nodiscard]] std::uint64_t cycles() const { return cycle_; }

 private:
  qrecover::rt::SpscRing<Record>& ring_;
  std::int64_t time_ns_ = 1'000'000'000;
  std::uint64_t cycle_ = 0;
};

bool eventually(const std::function<bool()>& condition) {
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (!condition() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(5ms);
  }
  return condition();
}

TEST(DdsTelemetry, PortsHeldByAnotherProcessDelayTheTelemetryAndNothingElse) {
  const std::uint32_t domain = 100 + static_cast<std::uint32_t>(getpid()) % 100;
  const int port = loopbackPublisherPort(domain);
  // The publisher's ports are privileged: this test runs as root, as a second qrecoverd would.
  qrecover::testing::PortSquatter squatter({port, port + 1});
  ASSERT_EQ(squatter.held(), 2U) << "cannot bind " << port << " (not root?)";

  DdsPublisherOptions options;
  options.domain_id = domain;
  options.interface = "lo";
  std::vector<std::string> reports;
  DdsTelemetry dds(options, [&](bool up, std::uint32_t failures, const std::string& error) {
    reports.push_back(std::string(up ? "up" : "down") + " after " + std::to_string(failures) +
                      ": " + error);
  });
  Collector collector;
  qrecover::rt::SpscRing<Record> ring(4096);
  Loop loop(ring);
  {
    qrecover::daemon::TelemetryThread thread(ring, {&collector, &dds}, -1);
    loop.run(4'000'000'000);  // 4 s of the loop's time: tries at 0, 1 and 3 s
    ASSERT_TRUE(eventually([&] { return collector.count.load() == loop.cycles(); }));
    EXPECT_FALSE(dds.up());
    EXPECT_EQ(dds.failures(), 3U);
    squatter.release();
    loop.run(4'000'000'000);  // the next try, at 7 s, succeeds
    ASSERT_TRUE(eventually([&] { return collector.count.load() == loop.cycles(); }));
    EXPECT_TRUE(dds.up());
  }
  ASSERT_EQ(reports.size(), 2U);
  EXPECT_EQ(reports[0].rfind("down after 1: cannot create DDS domain", 0), 0U) << reports[0];
  EXPECT_EQ(reports[1], "up after 3: ");
  ASSERT_NE(dds.publisher(), nullptr);
  EXPECT_EQ(dds.publisher()->counters().cycles_received, 1000U);  // from 7 s to 8 s
}

}  // namespace
