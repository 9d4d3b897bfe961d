// qrecover-montecarlo: the collision-recovery envelope. Draws `--runs` wall hits (Envelope.hpp:
// speed 0.5-4 m/s, incidence 0-45 deg, hit height 5 cm below to 10 cm above the CG, heading, the
// dispersed contact, inertia, motor-lag and IMU-clock physics, and the vehicle's own errors: one
// motor at 0.75-1.0 of its thrust, mass +-15 %, CG offset +-1 cm), flies each on the loop core and
// the plant with the recovery strategy and with the PX4-like baseline, plus `--no-collision-runs`
// free-air flights for the detector's false-alarm rate, and prints the tables per strategy and
// band, speed x incidence per hit side, and dispersion, every failure classified. `--nominal`
// draws the nominal vehicle's envelope instead (0.5-3 m/s, rings in the rotor plane 2-6 cm above
// the CG, no motor, mass or CG error). Records the figures in bench/results.json (benchmark
// "monte_carlo_envelope", or "monte_carlo_envelope_nominal") from optimised builds only.
//
//   qrecover-montecarlo [--runs N] [--no-collision-runs N] [--seed S] [--threads N] [--nominal]
//                       [--markdown FILE] [--csv FILE] [--file RESULTS] [--no-record]
//                       [--shard K/N --shard-file FILE | --merge FILE...]
//
// A campaign over many machines (Shard.hpp, docs/OPERATIONS.md): `--shard K/N --shard-file F`
// flies the draws of shard K of N and writes them into F (no tables, nothing recorded);
// `--merge F...` reads every shard of a campaign and prints, writes and records what the
// unsharded run would have, bit for bit.

#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "tools/bench_results/BuildPaths.hpp"
#include "tools/bench_results/ResultsFile.hpp"
#include "tools/cli/CommandLine.hpp"
#include "tools/montecarlo/Shard.hpp"
#include "tools/montecarlo/Summary.hpp"
#include "tools/montecarlo/Sweep.hpp"

namespace {

using qrecover::montecarlo::EnvelopeSummary;
using qrecover::montecarlo::StrategyStats;
using qrecover::montecarlo::SweepResult;
using qrecover::montecarlo::SweepSpec;

struct Options {
  SweepSpec sweep;
  bool nominal = false;
  std::string markdown;
  std::string csv;
  std::string file = qrecover::bench::defaultResultsPath().string();
  bool record = true;
  std::string shard_file;                ///< with --shard: where its draws go
  std::vector<std::string> merge_files;  ///< --merge: the campaign's shard files
};

// Figures from a debug or sanitizer build are not recorded (bench/README.md): they would not
// differ here, but the wall time would, and the rule is the file's.
const char* unrepresentativeBuild() {
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
  return "a sanitizer build";
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer) || __has_feature(address_sanitizer)
  return "a sanitizer build";
#endif
#endif
#ifndef __OPTIMIZE__
  return "an unoptimised build (configure with -DCMAKE_BUILD_TYPE=Release)";
#else
  return nullptr;
#endif
}

const char* const kUsage =
    "usage: qrecover-montecarlo [--runs N] [--no-collision-runs N] [--seed S] [--threads N]\n"
    "                           [--nominal] [--markdown FILE] [--csv FILE] [--file RESULTS]\n"
    "                           [--no-record]\n"
    "                           [--shard K/N --shard-file FILE | --merge FILE...]\n";

// The command line into `options`; the exit status when the program is not to go on.
std::optional<int> parseCommandLine(int argc, char** argv, Options& options) {
  using qrecover::cli::atLeast;
  std::uint64_t threads = options.sweep.threads;
  bool no_record = false;
  CLI::App app{"qrecover-montecarlo"};
  app.add_flag("--no-record", no_record);
  app.add_flag("--nominal", options.nominal);
  app.add_option("--runs", options.sweep.runs)->check(atLeast(1));
  app.add_option("--no-collision-runs", options.sweep.free_air_runs)->check(atLeast(0));
  app.add_option("--seed", options.sweep.seed)->check(atLeast(0));
  app.add_option("--threads", threads)->check(atLeast(1));
  app.add_option("--markdown", options.markdown);
  app.add_option("--csv", options.csv);
  app.add_option("--file", options.file);
  std::string shard;
  CLI::Option* shard_option = app.add_option("--shard", shard)->check([](const std::string& text) {
    return qrecover::montecarlo::parseShard(text) ? std::string()
                                                  : text + " is not K/N with 0 <= K < N";
  });
  CLI::Option* shard_file = app.add_option("--shard-file", options.shard_file);
  shard_option->needs(shard_file);
  shard_file->needs(shard_option);
  CLI::Option* merge = app.add_option("--merge", options.merge_files)->expected(1, -1);
  merge->excludes(shard_option)->excludes("--runs")->excludes("--seed")->excludes("--nominal");
  merge->excludes("--no-collision-runs");
  const qrecover::cli::Parsed parsed = qrecover::cli::parse(app, argc, argv);
  if (const auto s = qrecover::montecarlo::parseShard(shard)) {
    options.sweep.shard = *s;
  }
  options.record = !no_record;
  options.sweep.threads = static_cast<unsigned>(std::min<std::uint64_t>(threads, 256));
  if (options.nominal) {
    options.sweep.ranges = qrecover::montecarlo::EnvelopeRanges::nominalVehicle();
  }
  return qrecover::cli::stopStatus(parsed, "qrecover-montecarlo", kUsage);
}

bool writeFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  out.close();
  if (!out) {
    std::fprintf(stderr, "qrecover-montecarlo: cannot write %s\n", path.c_str());
    return false;
  }
  return true;
}

// One line per collision sample: its draw and both outcomes (for looking into who wins where).
std::string csvOf(const SweepResult& sweep) {
  std::string text =
      "index,speed_m_s,incidence_deg,rotor_plane_z_m,yaw_deg,lead_s,k_n_m,e,mu,jxx_scale,"
      "jyy_scale,jzz_scale,tau_up_scale,tau_down_scale,odr_ppm,weak_motor,weak_motor_scale,"
      "mass_scale,cg_x_m,cg_y_m,cg_z_m,hit_height_m,"
      "rec_impact_s,rec_recovered,rec_crashed,rec_t_s,rec_alt_lost_m,rec_peak_tilt_deg,rec_peak_"
      "rate_deg_s,"
      "rec_detection_ms,rec_modes,"
      "base_recovered,base_crashed,base_t_s,base_alt_lost_m,base_peak_tilt_deg,"
      "base_peak_rate_deg_s,rec_wall_contacts,base_wall_contacts,base_modes,rec_end_tilt_deg,"
      "rec_end_rate_deg_s,base_end_tilt_deg,base_end_rate_deg_s\n";
  char line[1024];
  for (const auto& r : sweep.collisions) {
    const auto& s = r.sample;
    std::snprintf(
        line, sizeof line,
        "%llu,%.4f,%.3f,%.4f,%.2f,%.4f,%.0f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.0f,"
        "%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,"
        "%.4f,%d,%d,%.4f,%.4f,%.1f,%.0f,%.2f,%s,%d,%d,%.4f,%.4f,%.1f,%.0f,%d,%d,%s,%.2f,%.1f,%.2f,%"
        ".1f\n",
        static_cast<unsigned long long>(s.index), s.speed_m_s, s.incidence_deg, s.rotor_plane_z_m,
        s.yaw_deg, s.lead_s, s.stiffness_n_m, s.restitution, s.friction, s.inertia_scale[0],
        s.inertia_scale[1], s.inertia_scale[2], s.tau_up_scale, s.tau_down_scale,
        s.imu_odr_error_ppm, s.weak_motor, s.weak_motor_scale, s.mass_scale, s.cg_offset_m[0],
        s.cg_offset_m[1], s.cg_offset_m[2], s.hit_height_m, r.recovery.impact_s,
        r.recovery.recovered, r.recovery.crashed, r.recovery.time_to_target_s,
        r.recovery.altitude_lost_m, r.recovery.peak_tilt_deg, r.recovery.peak_rate_deg_s,
        r.recovery.detection_delay_s * 1e3, r.recovery.modes.c_str(), r.baseline.recovered,
        r.baseline.crashed, r.baseline.time_to_target_s, r.baseline.altitude_lost_m,
        r.baseline.peak_tilt_deg, r.baseline.peak_rate_deg_s, r.recovery.wall_contacts,
        r.baseline.wall_contacts, r.baseline.modes.c_str(), r.recovery.end_tilt_deg,
        r.recovery.end_rate_deg_s, r.baseline.end_tilt_deg, r.baseline.end_rate_deg_s);
    text += line;
  }
  return text;
}

double percentOf(double rate) {
  return std::round(rate * 1000.0) / 10.0;
}

// "weak motor thrust 0.75..0.80" -> "weak_motor_thrust_0p75_to_0p80": a figure name.
std::string slug(std::string text) {
  for (std::size_t at = text.find(".."); at != std::string::npos; at = text.find("..")) {
    text.replace(at, 2, " to ");
  }
  std::string out;
  for (const char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c)) != 0) {
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else if (c == '.' && !out.empty() && out.back() != '_') {
      out += 'p';
    } else if (c == '-' && (out.empty() || out.back() == '_')) {
      out += 'm';  // a minus sign
    } else if (!out.empty() && out.back() != '_') {
      out += '_';
    }
  }
  while (!out.empty() && (out.back() == '_' || out.back() == 'p')) {
    out.pop_back();
  }
  return out;
}

void recordStrategy(qrecover::bench::ResultsFile& results, const char* benchmark,
                    const std::string& prefix, const StrategyStats& s) {
  const auto round3 = [](double v) { return std::round(v * 1000.0) / 1000.0; };
  results.record(benchmark, prefix + "_success_rate", "%", percentOf(s.success_rate));
  results.record(benchmark, prefix + "_crash_rate", "%", percentOf(s.crash_rate));
  results.record(benchmark, prefix + "_t50_s", "s", round3(s.time_median_s));
  results.record(benchmark, prefix + "_t95_s", "s", round3(s.time_p95_s));
  results.record(benchmark, prefix + "_altitude_lost_median_m", "m",
                 round3(s.altitude_lost_median_m));
  results.record(benchmark, prefix + "_altitude_lost_p95_m", "m", round3(s.altitude_lost_p95_m));
  const auto count = [&](const char* what, std::size_t n) {
    results.record(benchmark, prefix + "_fail_" + what, "runs", static_cast<double>(n));
  };
  count("ground_after_level", s.ground_after_level);
  count("ground_unlevelled", s.ground_unlevelled);
  count("never_level", s.never_level);
  count("no_impact", s.no_impact);
}

// Success rates of both strategies for one subset, as <strategy>_success_rate_<name>.
void recordRates(qrecover::bench::ResultsFile& results, const char* benchmark,
                 const std::string& name, const StrategyStats& recovery,
                 const StrategyStats& baseline) {
  results.record(benchmark, "recovery_success_rate_" + name, "%", percentOf(recovery.success_rate));
  results.record(benchmark, "baseline_success_rate_" + name, "%", percentOf(baseline.success_rate));
}

void record(const Options& options, const EnvelopeSummary& summary, double wall_s) {
  const char* benchmark = options.nominal ? "monte_carlo_envelope_nominal" : "monte_carlo_envelope";
  auto results = qrecover::bench::ResultsFile::open(options.file);
  recordStrategy(results, benchmark, "recovery", summary.rows[0].recovery);
  recordStrategy(results, benchmark, "baseline", summary.rows[0].baseline);
  // The bands of standardBands(), in its order (rows[0] is "all", above).
  const char* band_names[] = {"",
                              "le1ms",
                              "1to2ms",
                              "2to3ms",
                              "le2ms_le30deg",
                              "3to4ms",
                              "0p5to3ms_at_above_cg",
                              "3to4ms_at_above_cg",
                              "0p5to3ms_below_cg",
                              "3to4ms_below_cg"};
  for (std::size_t i = 1; i < summary.rows.size() && i < std::size(band_names); ++i) {
    recordRates(results, benchmark, band_names[i], summary.rows[i].recovery,
                summary.rows[i].baseline);
  }
  for (const qrecover::montecarlo::DispersionRow& row : summary.dispersions) {
    if (row.recovery.runs > 0) {
      recordRates(results, benchmark, slug(row.bin.dimension + " " + row.bin.name), row.recovery,
                  row.baseline);
    }
  }
  results.record(benchmark, "false_alarm_rate", "%", percentOf(summary.free_air.false_alarm_rate));
  results.record(benchmark, "runs", "runs", static_cast<double>(options.sweep.runs));
  results.record(benchmark, "no_collision_runs", "runs",
                 static_cast<double>(options.sweep.free_air_runs));
  if (wall_s >= 0.0) {  // a merge has no wall time of its own: the shards' stays as it was
    results.record(benchmark, "wall_time_s", "s", std::round(wall_s * 10.0) / 10.0);
    results.record(benchmark, "threads", "threads", static_cast<double>(options.sweep.threads));
  }
  results.save();
  std::printf("recorded in %s (revision %s)\n", results.path().c_str(),
              results.context().gitRevision.c_str());
}

// The tables, the files and the figures of a whole campaign's sweep (flown here or merged);
// wall_s < 0: merged, no wall time of its own.
int report(const Options& options, const SweepResult& sweep, double wall_s) {
  const EnvelopeSummary summary = qrecover::montecarlo::summarise(sweep);
  std::printf("%s", qrecover::montecarlo::formatText(summary).c_str());
  if (wall_s >= 0.0) {
    std::printf("wall time %.1f s\n", wall_s);
  }
  bool ok = true;
  if (!options.markdown.empty()) {
    ok = writeFile(options.markdown, qrecover::montecarlo::formatMarkdown(summary)) && ok;
  }
  if (!options.csv.empty()) {
    ok = writeFile(options.csv, csvOf(sweep)) && ok;
  }
  if (options.record) {
    if (const char* why = unrepresentativeBuild()) {
      std::fprintf(stderr, "not recorded: this is %s\n", why);
    } else {
      record(options, summary, wall_s);
    }
  }
  return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}

// --merge: the campaign's shards into the sweep; the campaign sets what the figures say.
int mergeAndReport(Options& options) {
  std::vector<qrecover::montecarlo::ShardFile> shards;
  for (const std::string& path : options.merge_files) {
    shards.push_back(qrecover::montecarlo::readShard(path));
  }
  const SweepResult sweep = qrecover::montecarlo::mergeShards(shards);
  const qrecover::montecarlo::Campaign& c = shards.front().campaign;
  options.sweep.seed = c.seed;
  options.sweep.runs = c.runs;
  options.sweep.free_air_runs = c.free_air_runs;
  options.nominal = c.vehicle == "nominal";
  std::printf(
      "qrecover-montecarlo: %zu shards merged: %zu wall hits, %zu free-air runs, seed %llu, "
      "%s vehicle, %s\n",
      shards.size(), c.runs, c.free_air_runs, static_cast<unsigned long long>(c.seed),
      c.vehicle.c_str(), c.version.c_str());
  return report(options, sweep, -1.0);
}

int run(Options& options) {
  const bool terminal = isatty(STDERR_FILENO) != 0;
  std::size_t next_report = 0;
  options.sweep.progress = [&next_report, terminal](std::size_t done, std::size_t total) {
    if (terminal && done * 100 >= next_report * total) {
      std::fprintf(stderr, "\r%zu/%zu runs", done, total);
      next_report = done * 100 / total + 1;
    }
  };
  try {
    if (!options.merge_files.empty()) {
      return mergeAndReport(options);
    }
    const qrecover::montecarlo::Shard& shard = options.sweep.shard;
    std::printf(
        "qrecover-montecarlo: %zu wall hits x {recovery, baseline} + %zu free-air runs, "
        "seed %llu, %u threads, %s vehicle%s\n",
        options.sweep.runs, options.sweep.free_air_runs,
        static_cast<unsigned long long>(options.sweep.seed), options.sweep.threads,
        options.nominal ? "nominal" : "imperfect",
        options.shard_file.empty()
            ? ""
            : (", shard " + std::to_string(shard.index) + "/" + std::to_string(shard.count))
                  .c_str());
    const auto start = std::chrono::steady_clock::now();
    const SweepResult sweep = qrecover::montecarlo::runSweep(options.sweep);
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (terminal) {
      std::fprintf(stderr, "\n");
    }
    if (!options.shard_file.empty()) {
      const auto campaign = qrecover::montecarlo::campaignOf(options.sweep, options.nominal);
      const bool ok =
          writeFile(options.shard_file, qrecover::montecarlo::formatShard(campaign, shard, sweep));
      std::printf("%zu wall hits and %zu free-air runs into %s, wall time %.1f s\n",
                  sweep.collisions.size(), sweep.free_air.size(), options.shard_file.c_str(),
                  wall_s);
      return ok ? EXIT_SUCCESS : EXIT_FAILURE;
    }
    return report(options, sweep, wall_s);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "qrecover-montecarlo: %s\n", error.what());
    return EXIT_FAILURE;
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  return qrecover::cli::parseThenRun(argc, argv, parseCommandLine, run);
}
