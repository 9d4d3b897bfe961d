// qrecover-dds-latency: the delivery latency of qrecoverd's rt/qrecover/state to a subscriber on
// the same host, as a plain Cyclone DDS reader in its own process sees it. For every State_
// received, the newest cycle's time_ns (CLOCK_MONOTONIC of the loop's cycle start, the same clock
// on the same host) against CLOCK_MONOTONIC when the sample is taken: what the loop's ring, the
// telemetry thread's drain, the publisher's batching of that last cycle and DDS together add.
// tools/qrecover-bench runs it beside `qrecover-loop-bench --dds`. The first second after the
// first sample is not counted: discovery and the loop's warm-up are still settling.
//
//   qrecover-dds-latency --duration S [--domain N] [--interface NAME]
//
// Prints "dds delivery: N samples, min median p99 p99.9 max us: a b c d e" and exits 0 once
// it ran S seconds; 1 if it received nothing.
#include <dds/dds.h>
#include <time.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "qrecover_msgs.h"
#include "telemetry/DdsDomain.hpp"
#include "tools/bench_results/LoopBench.hpp"
#include "tools/cli/CommandLine.hpp"

namespace {

std::int64_t monotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

const char* const kUsage =
    "usage: qrecover-dds-latency --duration S [--domain N] [--interface NAME]\n";

struct Options {
  double duration_s = 0;
  unsigned domain = 0;
  std::string interface = "lo";
};

// The command line into `options`; the exit status when the program is not to go on.
std::optional<int> parseCommandLine(int argc, char** argv, Options& options) {
  CLI::App app{"qrecover-dds-latency"};
  app.add_option("--duration", options.duration_s)
      ->required()
      ->check(qrecover::cli::aboveUpTo(0, 3600));
  app.add_option("--domain", options.domain)->check(qrecover::cli::within(0, 232));
  app.add_option("--interface", options.interface);
  return qrecover::cli::stopStatus(qrecover::cli::parse(app, argc, argv), "qrecover-dds-latency",
                                   kUsage);
}

int run(Options& options) {
  const double duration_s = options.duration_s;
  const unsigned domain = options.domain;
  const std::string& interface = options.interface;
  qrecover::telemetry::DdsParticipant participant(domain, interface,
                                                  qrecover::telemetry::DdsRole::kReader);
  if (!participant.ok()) {
    std::fprintf(stderr, "qrecover-dds-latency: %s\n", participant.error().c_str());
    return 1;
  }
  const dds_entity_t pp = participant.handle();
  dds_qos_t* qos = qrecover::telemetry::stateQos();
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 64);
  const dds_entity_t topic = dds_create_topic(pp, &qrecover_msgs_msg_dds__State__desc,
                                              qrecover::telemetry::kStateTopic, nullptr, nullptr);
  const dds_entity_t reader = dds_create_reader(pp, topic, qos, nullptr);
  dds_delete_qos(qos);
  if (reader < 0) {
    std::fprintf(stderr, "qrecover-dds-latency: reader: %s\n", dds_strretcode(reader));
    return 1;
  }
  const dds_entity_t waitset = dds_create_waitset(pp);
  dds_set_status_mask(reader, DDS_DATA_AVAILABLE_STATUS);
  dds_waitset_attach(waitset, reader, reader);
  std::printf("listening\n");
  std::fflush(stdout);

  std::vector<std::int64_t> latencies;
  latencies.reserve(static_cast<std::size_t>(duration_s * 200) + 64);
  const std::int64_t end_ns = monotonicNs() + static_cast<std::int64_t>(duration_s * 1e9);
  constexpr std::int64_t kSettleNs = 1'000'000'000;
  std::int64_t count_from_ns = 0;  // set at the first sample
  constexpr std::size_t kMax = 64;
  void* samples[kMax] = {};
  dds_sample_info_t infos[kMax];
  while (monotonicNs() < end_ns) {
    dds_waitset_wait(waitset, nullptr, 0, DDS_MSECS(100));
    for (;;) {
      samples[0] = nullptr;
      const dds_return_t n = dds_take(reader, samples, infos, kMax, kMax);
      if (n <= 0) {
        break;
      }
      const std::int64_t now = monotonicNs();
      if (count_from_ns == 0) {
        count_from_ns = now + kSettleNs;
      }
      for (dds_return_t i = 0; i < n && now >= count_from_ns; ++i) {
        const auto& state = *static_cast<const qrecover_msgs_msg_dds__State_*>(samples[i]);
        if (infos[i].valid_data && state.cycles._length > 0) {
          latencies.push_back(now - state.cycles._buffer[state.cycles._length - 1].time_ns);
        }
      }
      dds_return_loan(reader, samples, n);
    }
  }
  if (latencies.empty()) {
    std::fprintf(stderr, "qrecover-dds-latency: no State_ received in %.0f s\n", duration_s);
    return 1;
  }
  const std::size_t count = latencies.size();
  const qrecover::bench::Percentiles p = qrecover::bench::percentilesOf(std::move(latencies));
  std::printf("dds delivery: %zu samples, min median p99 p99.9 max us: %.1f %.1f %.1f %.1f %.1f\n",
              count, p.min / 1e3, p.median / 1e3, p.p99 / 1e3, p.p999 / 1e3, p.max / 1e3);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return qrecover::cli::parseThenRun(argc, argv, parseCommandLine, run);
}
