#include "realtime/TelemetryThread.hpp"

#include <pthread.h>
#include <sched.h>

#include <chrono>

namespace qrecover::daemon {

TelemetryThread::TelemetryThread(rt::SpscRing<Record>& ring, std::vector<RecordConsumer*> consumers,
                                 int cpu)
    : ring_(ring), consumers_(std::move(consumers)), cpu_(cpu), thread_([this] { run(); }) {}

TelemetryThread::~TelemetryThread() {
  stop();
}

void TelemetryThread::stop() {
  stop_.store(true, std::memory_order_relaxed);
  if (thread_.joinable()) {
    thread_.join();
  }
}

bool TelemetryThread::drainOnce() {
  Record record;
  bool any = false;
  while (ring_.tryPop(record)) {
    any = true;
    drained_.fetch_add(1, std::memory_order_relaxed);
    for (RecordConsumer* consumer : consumers_) {
      consumer->consume(record);
    }
  }
  return any;
}

void TelemetryThread::run() {
  if (cpu_ >= 0) {  // off the loop's CPU; a failure only costs latency
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<std::size_t>(cpu_), &set);
    pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  }
  while (!stop_.load(std::memory_order_relaxed)) {
    if (!drainOnce()) {
      // The ring holds 4096 records = 4 s of cycles: polling every 2 ms is ample.
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  drainOnce();
}

}  // namespace qrecover::daemon
