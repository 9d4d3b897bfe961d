#pragma once
// Readers of other tools' benchmark output, so that their figures go into bench/results.json
// (qrecover-results import-gbench / import-ddsperf, driven by tools/qrecover-bench):
//   - Google Benchmark's JSON (--benchmark_out_format=json): one figure per benchmark;
//   - ddsperf ping's per-second latency lines: the run's figures.
// Bad input throws ExternalOutputError naming the source and what is wrong.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace qrecover::bench {

class ExternalOutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct GbenchFigure {
  std::string name;      ///< as the benchmark registered it ("estimatorStep")
  double real_ns = 0.0;  ///< wall time per iteration [ns]
  double cpu_ns = 0.0;   ///< CPU time per iteration [ns]
  std::int64_t iterations = 0;
};

/// The "benchmarks" of Google Benchmark's JSON output, times converted to ns. Aggregate rows
/// (run_type "aggregate", from --benchmark_repetitions) are kept only as their "median". `source`
/// names the input in errors.
std::vector<GbenchFigure> parseGbenchJson(const std::string& json, const std::string& source);

/// What ddsperf ping printed over a run: one line per second and peer, e.g.
///   [20510] 2.002  vm:20480 size 12 mean 24.409us min 10.635us 50% 17.994us 90% 23.324us
///   99% 46.544us max 5953.588us cnt 20136
struct DdsperfLatency {
  std::size_t seconds = 0;  ///< latency lines read
  std::uint64_t count = 0;  ///< round trips, all lines
  double min_us = 0.0;      ///< the smallest per-second min
  double median_us = 0.0;   ///< the median of the per-second medians
  double p99_us = 0.0;      ///< the largest per-second 99th percentile
  double max_us = 0.0;      ///< the largest per-second max
  double mean_us = 0.0;     ///< count-weighted mean of the per-second means
  std::uint32_t size_bytes = 0;
};

/// Throws when no latency line is there (ddsperf found no pong, say).
DdsperfLatency parseDdsperfPing(const std::string& output, const std::string& source);

}  // namespace qrecover::bench
