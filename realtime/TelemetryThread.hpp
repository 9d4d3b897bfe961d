#pragma once
// The normal-priority thread on the other side of the loop's ring: drains
// every record and hands it to each consumer (journal, status board, later
// DDS). It may block, allocate and lock; the loop never waits for it.
#include <atomic>
#include <thread>
#include <vector>

#include "daemon/rt/SpscRing.hpp"
#include "records/RecordConsumer.hpp"
#include "records/Records.hpp"

namespace qrecover::daemon {

class TelemetryThread {
 public:
  TelemetryThread(rt::SpscRing<Record>& ring, std::vector<RecordConsumer*> consumers, int cpu);
  ~TelemetryThread();
  TelemetryThread(const TelemetryThread&) = delete;
  TelemetryThread& operator=(const TelemetryThread&) = delete;

  /// Drains what is left, then ends the thread.
  void stop();
  std::uint64_t recordsDrained() const { return drained_.load(std::memory_order_relaxed); }

 private:
  void run();
  bool drainOnce();

  rt::SpscRing<Record>& ring_;
  std::vector<RecordConsumer*> consumers_;
  int cpu_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> drained_{0};
  std::thread thread_;
};

}  // namespace qrecover::daemon
