// The vehicle's side of the qrecover-top test: qrecoverd's own DDS publisher (telemetry/
// DdsPublisher) fed, in real time at 1 kHz, the cycles of TopTestPattern.hpp and a mode change
// every second, on the loopback interface, until SIGTERM.
//
//   top_test_publisher DOMAIN
#include <signal.h>
#include <time.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>

#include "telemetry/DdsPublisher.hpp"
#include "tests/top/TopTestPattern.hpp"

namespace {

std::atomic<bool> g_stop{false};

void onSignal(int /*signal*/) {
  g_stop.store(true);
}

std::int64_t monotonicNs() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fputs("usage: top_test_publisher DOMAIN\n", stderr);
    return 2;
  }
  signal(SIGTERM, onSignal);
  signal(SIGINT, onSignal);
  qrecover::telemetry::DdsPublisherOptions options;
  options.domain_id = static_cast<std::uint32_t>(std::atoi(argv[1]));
  options.interface = "lo";
  std::string error;
  auto publisher = qrecover::telemetry::DdsPublisher::create(options, error);
  if (!publisher) {
    std::fprintf(stderr, "top_test_publisher: %s\n", error.c_str());
    return 1;
  }
  std::printf("publishing on domain %u\n", options.domain_id);
  std::fflush(stdout);
  using qrecover::daemon::EventKind;
  using qrecover::daemon::EventRecord;
  using qrecover::daemon::Record;
  qrecover::daemon::EventRecord armed{};
  armed.kind = EventKind::kStateChanged;
  armed.to = qrecover::daemon::VehicleState::kArmed;
  armed.reason = qrecover::daemon::Reason::kOperator;
  armed.time_ns = monotonicNs();
  publisher->consume(Record::of(armed));
  std::uint64_t n = 0;
  const std::int64_t start = monotonicNs();
  while (!g_stop.load()) {
    // Every cycle due by now, stamped with its own time (1 ms apart).
    const std::int64_t now = monotonicNs();
    for (; start + static_cast<std::int64_t>(n) * 1'000'000 <= now; ++n) {
      const std::int64_t t = start + static_cast<std::int64_t>(n) * 1'000'000;
      const auto cycle = qrecover::testing::patternCycle(n, t);
      if (n > 0 && n % 1000 == 0) {
        EventRecord e{};
        e.kind = EventKind::kModeChanged;
        e.time_ns = t;
        e.mode_from = qrecover::testing::patternCycle(n - 1, t).mode;
        e.mode_to = cycle.mode;
        e.mode_cause = cycle.mode == qrecover::control::FlightMode::kRecovery
                           ? qrecover::control::ModeCause::kGuardHolds
                           : qrecover::control::ModeCause::kTargetReached;
        publisher->consume(Record::of(e));
      }
      publisher->consume(Record::of(cycle));
    }
    timespec pause{0, 2'000'000};
    nanosleep(&pause, nullptr);
  }
  publisher->finish(200'000'000);
  return 0;
}
