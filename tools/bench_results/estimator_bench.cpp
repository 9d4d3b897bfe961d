// qrecover-estimator-bench: the cost per IMU sample of the estimation path that runs in the
// real-time loop (estimation/), recorded in bench/results.json.
//
//   update_fused_ns_per_sample     AttitudeEstimator::update for a sample whose accelerometer
//                                  passes the gate (integration, tilt correction, bias): the
//                                  common case in flight
//   update_gyro_only_ns_per_sample the same for a rejected accelerometer (a collision flagged):
//                                  pure gyro integration
//   to_body_sample_ns_per_sample   ImuMounting::toBodySample: offset, scale and rotation of one
//                                  raw sample
//
// The samples (a tumbling, noisy motion, 4096 of them) are made before the clock starts; each
// timed pass feeds them in order with advancing timestamps. Each figure is the median of several
// timed runs after an untimed warm-up.
//
//   qrecover-estimator-bench [--file F] [--no-record] [--runs N] [--samples N]

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "estimation/AttitudeEstimator.hpp"
#include "estimation/ImuMounting.hpp"
#include "tools/bench_results/BenchSupport.hpp"
#include "tools/bench_results/BuildPaths.hpp"
#include "tools/bench_results/OtherWorkMeter.hpp"
#include "tools/bench_results/ResultsFile.hpp"
#include "tools/cli/CommandLine.hpp"

namespace {

using Clock = qrecover::bench::BenchClock;
using qrecover::bench::keep;
using qrecover::bench::medianOfRuns;
using qrecover::bench::unrepresentativeBuild;
constexpr auto seconds = qrecover::bench::secondsOf;
using qrecover::estimation::AttitudeEstimator;
using qrecover::estimation::ImuMounting;
using qrecover::estimation::ImuMountingConfig;
using qrecover::estimation::ImuSample;
using qrecover::estimation::kGravity_m_s2;

constexpr const char* kBenchmark = "attitude_estimator";
constexpr std::size_t kTableSize = 4096;  // 256 KiB of samples: stays in L2
constexpr std::int64_t kPeriodNs = 1'000'000;

struct Options {
  std::string file = qrecover::bench::defaultResultsPath().string();
  bool record = true;
  int runs = 7;
  std::uint64_t samples = 5'000'000;
};

/// Raw samples of a body turning at up to 0.7 rad/s, with noise, in sensor axes.
struct RawSample {
  Eigen::Vector3d accel_m_s2;
  Eigen::Vector3d gyro_rad_s;
};

std::vector<RawSample> makeRawTable() {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<RawSample> table(kTableSize);
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (std::size_t i = 0; i < kTableSize; ++i) {
    const double t = static_cast<double>(i) * 1e-3;
    // Below the estimator's 1 rad/s accelerometer rate gate, as in steady flight.
    const Eigen::Vector3d rate(0.5 * std::sin(3.0 * t), 0.4 * std::cos(2.0 * t), 0.2);
    q = (q * Eigen::Quaterniond(Eigen::AngleAxisd(rate.norm() * 1e-3, rate.normalized())))
            .normalized();
    table[i].accel_m_s2 = q.conjugate() * Eigen::Vector3d(0.0, 0.0, -kGravity_m_s2) +
                          Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    table[i].gyro_rad_s = rate + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)) * 0.1;
  }
  return table;
}

std::vector<ImuSample> makeBodyTable(const std::vector<RawSample>& raw) {
  const ImuMounting mounting;
  std::vector<ImuSample> table;
  table.reserve(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) {
    table.push_back(mounting.toBodySample(0, raw[i].accel_m_s2, raw[i].gyro_rad_s, false, false));
  }
  return table;
}

double updateNsPerSample(const std::vector<ImuSample>& table, std::uint64_t samples,
                         bool collision_flagged) {
  AttitudeEstimator estimator;
  estimator.reset(Eigen::Quaterniond::Identity());
  std::uint64_t fused = 0;
  const auto start = Clock::now();
  for (std::uint64_t k = 0; k < samples; ++k) {
    ImuSample sample = table[k % kTableSize];
    sample.time_ns = static_cast<std::int64_t>(k + 1) * kPeriodNs;
    const auto& estimate = estimator.update(sample, collision_flagged);
    fused += estimate.accel_fused ? 1U : 0U;
    keep(estimate);
  }
  const auto elapsed = Clock::now() - start;
  const auto& e = estimator.estimate();
  // The path the figure names must be the one timed.
  const bool path_ok = collision_flagged ? fused == 0 : fused > samples * 9 / 10;
  if (!path_ok || !e.q_world_from_body.coeffs().allFinite()) {
    std::fprintf(stderr, "estimator took the wrong path (%llu of %llu fused)\n",
                 static_cast<unsigned long long>(fused), static_cast<unsigned long long>(samples));
    std::exit(EXIT_FAILURE);
  }
  return seconds(elapsed) * 1e9 / static_cast<double>(samples);
}

double toBodyNsPerSample(const std::vector<RawSample>& table, std::uint64_t samples) {
  ImuMountingConfig config;
  config.yaw_deg = 90.0;
  config.roll_deg = 180.0;
  config.accel_offset_m_s2 = Eigen::Vector3d(0.05, -0.02, 0.1);
  config.accel_scale = Eigen::Vector3d(1.01, 0.99, 1.02);
  const ImuMounting mounting(config);
  double sum = 0.0;
  const auto start = Clock::now();
  for (std::uint64_t k = 0; k < samples; ++k) {
    const RawSample& raw = table[k % kTableSize];
    const ImuSample sample = mounting.toBodySample(static_cast<std::int64_t>(k), raw.accel_m_s2,
                                                   raw.gyro_rad_s, false, false);
    keep(sample);
    sum += sample.accel_m_s2.z();
  }
  const auto elapsed = Clock::now() - start;
  keep(sum);
  return seconds(elapsed) * 1e9 / static_cast<double>(samples);
}

const char* const kUsage =
    "usage: qrecover-estimator-bench [--file F] [--no-record] [--runs N] [--samples N]\n";

// The command line into `options`; the exit status when the program is not to go on.
std::optional<int> parseCommandLine(int argc, char** argv, Options& options) {
  using qrecover::cli::atLeast;
  std::uint64_t runs = static_cast<std::uint64_t>(options.runs);
  CLI::App app{"qrecover-estimator-bench"};
  app.add_option("--file", options.file);
  app.add_flag("!--no-record", options.record);
  app.add_option("--runs", runs)->check(atLeast(1));
  app.add_option("--samples", options.samples)->check(atLeast(1));
  const qrecover::cli::Parsed parsed = qrecover::cli::parse(app, argc, argv);
  options.runs = static_cast<int>(std::min<std::uint64_t>(runs, 1000));
  return qrecover::cli::stopStatus(parsed, "qrecover-estimator-bench", kUsage);
}

int run(Options& options) {
  const std::vector<RawSample> raw = makeRawTable();
  const std::vector<ImuSample> body = makeBodyTable(raw);
  const qrecover::bench::OtherWorkMeter otherWork;
  const auto runStart = Clock::now();

  const double fusedNs =
      medianOfRuns(options.runs, [&] { return updateNsPerSample(body, options.samples, false); });
  std::printf("update, accelerometer fused:     %8.2f ns/sample\n", fusedNs);
  const double gyroOnlyNs =
      medianOfRuns(options.runs, [&] { return updateNsPerSample(body, options.samples, true); });
  std::printf("update, gyro only (collision):   %8.2f ns/sample\n", gyroOnlyNs);
  const double toBodyNs =
      medianOfRuns(options.runs, [&] { return toBodyNsPerSample(raw, options.samples); });
  std::printf("mounting toBodySample:           %8.2f ns/sample\n", toBodyNs);

  otherWork.report(seconds(Clock::now() - runStart));

  if (!options.record) {
    return EXIT_SUCCESS;
  }
  if (const char* why = unrepresentativeBuild()) {
    std::fprintf(stderr, "not recorded: this is %s\n", why);
    return EXIT_SUCCESS;
  }
  try {
    auto results = qrecover::bench::ResultsFile::open(options.file);
    // Rounded: more digits than the run-to-run spread would be noise in diffs.
    auto rounded = [](double ns) { return std::round(ns * 10.0) / 10.0; };
    results.record(kBenchmark, "update_fused_ns_per_sample", "ns", rounded(fusedNs));
    results.record(kBenchmark, "update_gyro_only_ns_per_sample", "ns", rounded(gyroOnlyNs));
    results.record(kBenchmark, "to_body_sample_ns_per_sample", "ns", rounded(toBodyNs));
    results.save();
    std::printf("recorded in %s (revision %s)\n", results.path().c_str(),
                results.context().gitRevision.c_str());
  } catch (const std::exception& error) {
    std::fprintf(stderr, "qrecover-estimator-bench: %s\n", error.what());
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
