// qrecover-ring-bench: the cost of the SPSC ring that carries records out of
// the real-time loop (daemon/rt/SpscRing.hpp), recorded in bench/results.json.
//
//   push_pop_pair_64B_single_thread  ns per tryPush+tryPop of a 64-byte record
//                                    on one thread (256 pushed, then popped):
//                                    the bare cost of the code
//   throughput_64B_two_threads       records/s from a producer to a consumer
//                                    on two different CPUs (pinned when the
//                                    process may use two): the cost of moving
//                                    the cache lines between cores
//
// Each figure is the median of several timed runs after an untimed warm-up.
//
//   qrecover-ring-bench [--file F] [--no-record] [--runs N] [--pairs N] [--records N]

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "daemon/rt/SpscRing.hpp"
#include "tools/bench_results/BenchSupport.hpp"
#include "tools/bench_results/BuildPaths.hpp"
#include "tools/bench_results/OtherWorkMeter.hpp"
#include "tools/bench_results/ResultsFile.hpp"
#include "tools/cli/CommandLine.hpp"

namespace {

using Clock = std::chrono::steady_clock;

constexpr const char* kBenchmark = "spsc_ring";
constexpr std::size_t kCapacity = 1024;

// The size of a telemetry record: one cache line.
struct Record {
  std::uint64_t seq;
  std::uint64_t payload[7];
};
static_assert(sizeof(Record) == 64);

struct Options {
  std::string file = qrecover::bench::defaultResultsPath().string();
  bool record = true;
  int runs = 5;
  std::uint64_t pairs = 20'000'000;
  std::uint64_t records = 10'000'000;
};

// Keeps the compiler from discarding a value it could prove unused.
template <class T>
void keep(const T& value) {
  asm volatile("" : : "g"(&value) : "memory");
}

void cpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

double seconds(Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

double pushPopPairNs(std::uint64_t pairs) {
  // Pushes a batch, then pops it: popping each record right after pushing it
  // would mostly time a store-forwarding stall (the slot is written in 8-byte
  // and read in 16-byte pieces), which two threads never see.
  constexpr std::uint64_t kBatch = kCapacity / 4;
  qrecover::rt::SpscRing<Record> ring(kCapacity);
  Record in{};
  Record out{};
  const std::uint64_t batches = (pairs + kBatch - 1) / kBatch;
  std::uint64_t popped = 0;
  const auto start = Clock::now();
  for (std::uint64_t b = 0; b < batches; ++b) {
    for (std::uint64_t i = 0; i < kBatch; ++i) {
      in.seq = b * kBatch + i;
      ring.tryPush(in);
    }
    for (std::uint64_t i = 0; i < kBatch; ++i) {
      popped += ring.tryPop(out) ? 1U : 0U;
      keep(out);
    }
  }
  const auto elapsed = Clock::now() - start;
  if (popped != batches * kBatch || out.seq != popped - 1) {
    std::fprintf(stderr, "ring lost a record\n");
    std::exit(EXIT_FAILURE);
  }
  return seconds(elapsed) * 1e9 / static_cast<double>(batches * kBatch);
}

// The first two CPUs this process may run on, if there are two.
std::optional<std::pair<std::size_t, std::size_t>> twoCpus() {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof allowed, &allowed) != 0) {
    return std::nullopt;
  }
  std::vector<std::size_t> cpus;
  for (std::size_t cpu = 0; cpu < CPU_SETSIZE && cpus.size() < 2; ++cpu) {
    if (CPU_ISSET(cpu, &allowed)) {
      cpus.push_back(cpu);
    }
  }
  if (cpus.size() < 2) {
    return std::nullopt;
  }
  return std::pair{cpus[0], cpus[1]};
}

void pinTo(std::thread& thread, std::size_t cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (const int error = pthread_setaffinity_np(thread.native_handle(), sizeof set, &set)) {
    std::fprintf(stderr, "cannot pin to CPU %zu: %s\n", cpu, std::strerror(error));
  }
}

double twoThreadRecordsPerSecond(std::uint64_t records,
                                 std::optional<std::pair<std::size_t, std::size_t>> cpus) {
  qrecover::rt::SpscRing<Record> ring(kCapacity);
  std::atomic<int> ready{0};
  std::atomic<bool> go{false};
  std::atomic<bool> ordered{true};
  Clock::time_point end;

  auto waitForGo = [&] {
    ready.fetch_add(1);
    while (!go.load(std::memory_order_acquire)) {
      cpuRelax();
    }
  };
  std::thread producer([&] {
    waitForGo();
    Record r{};
    for (std::uint64_t i = 0; i < records; ++i) {
      r.seq = i;
      // Full speed: retry rather than drop, to measure what the ring carries.
      while (!ring.tryPush(r)) {
        cpuRelax();
      }
    }
  });
  std::thread consumer([&] {
    waitForGo();
    Record r{};
    for (std::uint64_t i = 0; i < records; ++i) {
      while (!ring.tryPop(r)) {
        cpuRelax();
      }
      if (r.seq != i) {
        ordered.store(false, std::memory_order_relaxed);
      }
    }
    end = Clock::now();
  });
  if (cpus) {
    pinTo(producer, cpus->first);
    pinTo(consumer, cpus->second);
  }
  while (ready.load() < 2) {
    std::this_thread::yield();
  }
  const auto start = Clock::now();
  go.store(true, std::memory_order_release);
  producer.join();
  consumer.join();
  if (!ordered.load()) {
    std::fprintf(stderr, "ring reordered records\n");
    std::exit(EXIT_FAILURE);
  }
  return static_cast<double>(records) / seconds(end - start);
}

template <class F>
double medianOfRuns(int runs, F&& run) {
  run();  // warm-up: caches, page faults, CPU frequency
  std::vector<double> values;
  for (int i = 0; i < runs; ++i) {
    values.push_back(run());
  }
  return median(values);
}

const char* const kUsage =
    "usage: qrecover-ring-bench [--file F] [--no-record] [--runs N] [--pairs N] [--records N]\n";

// The command line into `options`; the exit status when the program is not to go on.
std::optional<int> parseCommandLine(int argc, char** argv, Options& options) {
  using qrecover::cli::atLeast;
  std::uint64_t runs = static_cast<std::uint64_t>(options.runs);
  CLI::App app{"qrecover-ring-bench"};
  app.add_option("--file", options.file);
  app.add_flag("!--no-record", options.record);
  app.add_option("--runs", runs)->check(atLeast(1));
  app.add_option("--pairs", options.pairs)->check(atLeast(1));
  app.add_option("--records", options.records)->check(atLeast(1));
  const qrecover::cli::Parsed parsed = qrecover::cli::parse(app, argc, argv);
  options.runs = static_cast<int>(std::min<std::uint64_t>(runs, 1000));
  return qrecover::cli::stopStatus(parsed, "qrecover-ring-bench", kUsage);
}

int run(Options& options) {
  const auto cpus = twoCpus();
  const qrecover::bench::OtherWorkMeter otherWork;
  const auto runStart = Clock::now();

  const double pairNs = medianOfRuns(options.runs, [&] { return pushPopPairNs(options.pairs); });
  std::printf("push+pop pair, 64 B, single thread:  %8.2f ns\n", pairNs);

  const double perSecond =
      medianOfRuns(options.runs, [&] { return twoThreadRecordsPerSecond(options.records, cpus); });
  if (cpus) {
    std::printf("two threads, 64 B, CPUs %zu -> %zu:     %8.2f M records/s\n", cpus->first,
                cpus->second, perSecond / 1e6);
  } else {
    std::printf("two threads, 64 B, unpinned (one CPU): %8.2f M records/s\n", perSecond / 1e6);
  }

  otherWork.report(seconds(Clock::now() - runStart));

  if (!options.record) {
    return EXIT_SUCCESS;
  }
  if (const char* why = qrecover::bench::unrepresentativeBuild()) {
    std::fprintf(stderr, "not recorded: this is %s\n", why);
    return EXIT_SUCCESS;
  }
  try {
    auto results = qrecover::bench::ResultsFile::open(options.file);
    // Rounded: more digits than the run-to-run spread would be noise in diffs.
    results.record(kBenchmark, "push_pop_pair_64B_single_thread", "ns",
                   std::round(pairNs * 100.0) / 100.0);
    results.record(kBenchmark, "throughput_64B_two_threads", "records/s",
                   std::round(perSecond / 1000.0) * 1000.0);
    results.save();
    std::printf("recorded in %s (revision %s)\n", results.path().c_str(),
                results.context().gitRevision.c_str());
  } catch (const std::exception& error) {
    std::fprintf(stderr, "qrecover-ring-bench: %s\n", error.what());
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}

}  // namespace

int main(int argc, char** argv) {
  // Line-buffered even into a pipe, so figures and warnings stay in order.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  return qrecover::cli::parseThenRun(argc, argv, parseCommandLine, run);
}
