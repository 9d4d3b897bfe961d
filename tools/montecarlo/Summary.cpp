#include "tools/montecarlo/Summary.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <initializer_list>

namespace qrecover::montecarlo {
namespace {

double rate(std::size_t count, std::size_t of) {
  return of == 0 ? 0.0 : static_cast<double>(count) / static_cast<double>(of);
}

// printf into a std::string; the attribute lets the compiler check every call's arguments.
__attribute__((format(printf, 1, 2))) std::string format(const char* fmt, ...) {
  std::array<char, 512> buffer{};
  std::va_list args;
  va_start(args, fmt);
  const int n = std::vsnprintf(buffer.data(), buffer.size(), fmt, args);
  va_end(args);
  return std::string(buffer.data(), static_cast<std::size_t>(
                                        std::clamp(n, 0, static_cast<int>(buffer.size()) - 1)));
}

std::string seconds(double s) {
  return s < 0.0 ? std::string("-") : format("%.3f", s);
}

struct Line {
  std::string band;
  const char* strategy;
  const StrategyStats& stats;
  std::size_t only;
};

std::vector<Line> linesOf(const EnvelopeSummary& summary) {
  std::vector<Line> lines;
  for (const BandRow& row : summary.rows) {
    lines.push_back({row.band.name, "recovery", row.recovery, row.recovery_only});
    lines.push_back({row.band.name, "baseline", row.baseline, row.baseline_only});
  }
  return lines;
}

std::string freeAirLine(const FreeAirStats& f) {
  return format(
      "false alarms: %zu of %zu free-air runs (rate %.2f %%; %zu events), largest detector "
      "residual %.2f m/s^2 (threshold 1 g = 9.81), fastest rotation %.0f deg/s",
      f.runs_with_false_alarm, f.runs, 100.0 * f.false_alarm_rate, f.false_alarms,
      f.peak_residual_max_m_s2, f.peak_rate_max_deg_s);
}

// The target set's roll/pitch rate bound (sim::ExperimentResult::recovered).
constexpr double kTargetRateDegS = 15.0;

// The one class of a run that did not succeed.
void countFailure(const RunOutcome& r, StrategyStats& s) {
  const bool levelled = r.time_to_target_s >= 0.0;
  if (r.recovered) {
    return;
  }
  if (!r.impact) {
    ++s.no_impact;
  } else if (r.crashed) {
    ++(levelled ? s.ground_after_level : s.ground_unlevelled);
  } else {
    ++s.never_level;
    s.never_level_settled += r.end_rate_deg_s <= kTargetRateDegS ? 1U : 0U;
  }
}

}  // namespace

bool Band::contains(const EnvelopeSample& s) const {
  const double incidence = std::abs(s.incidence_deg);
  const bool side_ok =
      side == HitSide::kAny || (side == HitSide::kAtOrAbove) == (s.hit_height_m >= 0.0);
  return s.speed_m_s > min_speed_m_s && s.speed_m_s <= max_speed_m_s &&
         incidence <= max_incidence_deg &&
         (min_incidence_deg == 0.0 || incidence > min_incidence_deg) && side_ok;
}

std::vector<Band> standardBands() {
  return {{"all", 0.0, 1e9, 90.0},
          {"<= 1 m/s", 0.0, 1.0, 90.0},
          {"1-2 m/s", 1.0, 2.0, 90.0},
          {"2-3 m/s", 2.0, 3.0, 90.0},
          {"<= 2 m/s, <= 30 deg", 0.0, 2.0, 30.0},
          {"3-4 m/s", 3.0, 4.0, 90.0},
          {"0.5-3 m/s, at/above CG", 0.0, 3.0, 90.0, 0.0, HitSide::kAtOrAbove},
          {"3-4 m/s, at/above CG", 3.0, 4.0, 90.0, 0.0, HitSide::kAtOrAbove},
          {"0.5-3 m/s, below CG", 0.0, 3.0, 90.0, 0.0, HitSide::kBelow},
          {"3-4 m/s, below CG", 3.0, 4.0, 90.0, 0.0, HitSide::kBelow}};
}

std::vector<Band> gridBands() {
  static constexpr std::array<double, kGridSpeeds + 1> kSpeeds{0.0, 1.0, 2.0, 3.0, 4.0};
  static constexpr std::array<double, kGridIncidences + 1> kIncidences{0.0, 15.0, 30.0, 45.0};
  std::vector<Band> bands;
  for (const HitSide side : {HitSide::kAtOrAbove, HitSide::kBelow}) {
    for (std::size_t v = 0; v < kGridSpeeds; ++v) {
      for (std::size_t a = 0; a < kGridIncidences; ++a) {
        Band b;
        b.name = format("%s, %.0f-%.0f m/s, %.0f-%.0f deg",
                        side == HitSide::kBelow ? "below CG" : "at/above CG", kSpeeds[v],
                        kSpeeds[v + 1], kIncidences[a], kIncidences[a + 1]);
        b.min_speed_m_s = kSpeeds[v];
        b.max_speed_m_s = v + 1 == kGridSpeeds ? 1e9 : kSpeeds[v + 1];
        b.min_incidence_deg = kIncidences[a];
        b.max_incidence_deg = a + 1 == kGridIncidences ? 90.0 : kIncidences[a + 1];
        b.side = side;
        bands.push_back(b);
      }
    }
  }
  return bands;
}

bool DispersionBin::contains(const EnvelopeSample& s) const {
  const double v = value(s);
  return (first || v >= lo) && (last || v < hi);
}

namespace {

// The bins [edges[i], edges[i + 1]) of one dimension, named with `scale` and `digits`.
void addBins(std::vector<DispersionBin>& bins, const char* dimension,
             double (*value)(const EnvelopeSample&), std::initializer_list<double> edges,
             double scale, int digits) {
  const std::vector<double> e(edges);
  for (std::size_t i = 0; i + 1 < e.size(); ++i) {
    bins.push_back({dimension, format("%.*f..%.*f", digits, e[i] * scale, digits, e[i + 1] * scale),
                    e[i], e[i + 1], i == 0, i + 2 == e.size(), value});
  }
}

}  // namespace

std::vector<DispersionBin> dispersionBins() {
  std::vector<DispersionBin> bins;
  addBins(
      bins, "weak motor thrust", [](const EnvelopeSample& s) { return s.weak_motor_scale; },
      {0.75, 0.80, 0.85, 0.90, 0.95, 1.0}, 1.0, 2);
  bins.push_back({"weak motor", "1", 0.5, 1.5, true, false,
                  [](const EnvelopeSample& s) { return static_cast<double>(s.weak_motor); }});
  for (int m = 2; m <= 4; ++m) {
    bins.push_back(
        {"weak motor", std::to_string(m), m - 0.5, m + 0.5, false, m == 4, bins.back().value});
  }
  addBins(
      bins, "mass error %", [](const EnvelopeSample& s) { return s.mass_scale - 1.0; },
      {-0.15, -0.05, 0.05, 0.15}, 100.0, 0);
  addBins(
      bins, "CG offset, horizontal cm",
      [](const EnvelopeSample& s) { return std::hypot(s.cg_offset_m[0], s.cg_offset_m[1]); },
      {0.0, 0.005, 0.01, 0.015}, 100.0, 1);
  addBins(
      bins, "CG offset, z cm (+ down)", [](const EnvelopeSample& s) { return s.cg_offset_m[2]; },
      {-0.01, 0.0, 0.01}, 100.0, 1);
  addBins(
      bins, "hit height above CG cm", [](const EnvelopeSample& s) { return s.hit_height_m; },
      {-0.05, -0.025, 0.0, 0.025, 0.05, 0.075, 0.10}, 100.0, 1);
  return bins;
}

double percentile(std::vector<double> values, double p) {
  if (values.empty()) {
    return -1.0;
  }
  std::sort(values.begin(), values.end());
  const double position = std::clamp(p, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  const double fraction = position - static_cast<double>(below);
  return values[below] + fraction * (values[above] - values[below]);
}

StrategyStats summarise(const std::vector<const RunOutcome*>& runs) {
  StrategyStats s;
  std::vector<double> times;
  std::vector<double> altitudes;
  std::vector<double> delays;
  for (const RunOutcome* r : runs) {
    ++s.runs;
    s.successes += r->recovered ? 1U : 0U;
    s.crashes += r->crashed ? 1U : 0U;
    s.levelled += r->time_to_target_s >= 0.0 ? 1U : 0U;
    s.early_alarms += r->early_alarm ? 1U : 0U;
    if (r->recovered) {
      times.push_back(r->time_to_target_s);
    }
    if (r->impact) {
      ++s.impacts;
      altitudes.push_back(r->altitude_lost_m);
    }
    countFailure(*r, s);
    if (r->detected) {
      ++s.detected;
      delays.push_back(r->detection_delay_s);
    }
  }
  s.success_rate = rate(s.successes, s.runs);
  s.crash_rate = rate(s.crashes, s.runs);
  s.levelled_rate = rate(s.levelled, s.runs);
  s.time_median_s = percentile(times, 0.5);
  s.time_p95_s = percentile(times, 0.95);
  s.altitude_lost_median_m = std::max(0.0, percentile(altitudes, 0.5));
  s.altitude_lost_p95_m = std::max(0.0, percentile(altitudes, 0.95));
  s.detection_delay_p95_s = percentile(delays, 0.95);
  s.detection_delay_max_s = percentile(delays, 1.0);
  return s;
}

namespace {

// The samples of a subset (a band or a bin), in sweep order.
template <class Subset>
std::vector<const SampleRuns*> samplesIn(const Subset& subset, const SweepResult& sweep) {
  std::vector<const SampleRuns*> samples;
  for (const SampleRuns& runs : sweep.collisions) {
    if (subset.contains(runs.sample)) {
      samples.push_back(&runs);
    }
  }
  return samples;
}

// Both strategies' statistics over the same samples.
void summariseBoth(const std::vector<const SampleRuns*>& samples, StrategyStats& recovery,
                   StrategyStats& baseline) {
  std::vector<const RunOutcome*> rec;
  std::vector<const RunOutcome*> base;
  for (const SampleRuns* runs : samples) {
    rec.push_back(&runs->recovery);
    base.push_back(&runs->baseline);
  }
  recovery = summarise(rec);
  baseline = summarise(base);
}

BandRow rowOf(const Band& band, const SweepResult& sweep) {
  BandRow row;
  row.band = band;
  const std::vector<const SampleRuns*> samples = samplesIn(band, sweep);
  summariseBoth(samples, row.recovery, row.baseline);
  for (const SampleRuns* runs : samples) {
    row.recovery_only += runs->recovery.recovered && !runs->baseline.recovered ? 1U : 0U;
    row.baseline_only += runs->baseline.recovered && !runs->recovery.recovered ? 1U : 0U;
  }
  return row;
}

DispersionRow rowOf(const DispersionBin& bin, const SweepResult& sweep) {
  DispersionRow row;
  row.bin = bin;
  summariseBoth(samplesIn(bin, sweep), row.recovery, row.baseline);
  return row;
}

}  // namespace

EnvelopeSummary summarise(const SweepResult& sweep) {
  EnvelopeSummary summary;
  for (const Band& band : standardBands()) {
    summary.rows.push_back(rowOf(band, sweep));
  }
  for (const Band& band : gridBands()) {
    summary.grid.push_back(rowOf(band, sweep));
  }
  for (const DispersionBin& bin : dispersionBins()) {
    summary.dispersions.push_back(rowOf(bin, sweep));
  }
  FreeAirStats& f = summary.free_air;
  for (const FreeAirRun& run : sweep.free_air) {
    ++f.runs;
    f.false_alarms += static_cast<std::size_t>(run.result.false_alarms);
    f.collision_events += static_cast<std::size_t>(run.result.collision_events);
    f.runs_with_false_alarm += run.result.false_alarms > 0 ? 1U : 0U;
    f.peak_residual_max_m_s2 = std::max(f.peak_residual_max_m_s2, run.result.peak_residual_m_s2);
    f.peak_rate_max_deg_s = std::max(f.peak_rate_max_deg_s, run.result.peak_rate_deg_s);
  }
  f.false_alarm_rate = rate(f.runs_with_false_alarm, f.runs);
  return summary;
}

namespace {

const char* const kGridSides[] = {"at or above the CG", "below the CG"};
const char* const kGridSpeedNames[] = {"<= 1 m/s", "1-2 m/s", "2-3 m/s", "3-4 m/s"};
const char* const kGridIncidenceNames[] = {"0-15 deg", "15-30 deg", "30-45 deg"};

std::string percent(const StrategyStats& s) {
  return s.runs == 0 ? std::string("-") : format("%.1f", 100.0 * s.success_rate);
}

std::string cell(const BandRow& row) {
  return format("%s / %s (%zu)", percent(row.recovery).c_str(), percent(row.baseline).c_str(),
                row.recovery.runs);
}

std::string gridText(const EnvelopeSummary& summary, bool markdown) {
  std::string text;
  for (std::size_t side = 0; side < 2; ++side) {
    const std::size_t base = side * kGridSpeeds * kGridIncidences;
    if (base + kGridSpeeds * kGridIncidences > summary.grid.size()) {
      break;
    }
    text += format("\nsuccess %%, recovery / baseline (runs), hits %s:\n", kGridSides[side]);
    text += markdown
                ? "\n| speed | 0-15 deg | 15-30 deg | 30-45 deg |\n| --- | ---: | ---: | ---: |\n"
                : format("%-10s %-22s %-22s %-22s\n", "speed", kGridIncidenceNames[0],
                         kGridIncidenceNames[1], kGridIncidenceNames[2]);
    for (std::size_t v = 0; v < kGridSpeeds; ++v) {
      const std::size_t i = base + v * kGridIncidences;
      const std::string a = cell(summary.grid[i]);
      const std::string b = cell(summary.grid[i + 1]);
      const std::string c = cell(summary.grid[i + 2]);
      text += markdown ? format("| %s | %s | %s | %s |\n", kGridSpeedNames[v], a.c_str(), b.c_str(),
                                c.c_str())
                       : format("%-10s %-22s %-22s %-22s\n", kGridSpeedNames[v], a.c_str(),
                                b.c_str(), c.c_str());
    }
  }
  return text;
}

std::string failures(const StrategyStats& s) {
  return format("%zu / %zu / %zu (%zu) / %zu", s.ground_after_level, s.ground_unlevelled,
                s.never_level, s.never_level_settled, s.no_impact);
}

std::string dispersionText(const EnvelopeSummary& summary, bool markdown) {
  std::string text;
  std::string dimension;
  for (const DispersionRow& row : summary.dispersions) {
    if (row.bin.dimension != dimension) {
      dimension = row.bin.dimension;
      text += markdown ? format(
                             "\n| %s | runs | recovery | baseline | recovery fails: ground after "
                             "level / ground / never level (settled) / no hit | baseline fails |\n"
                             "| --- | ---: | ---: | ---: | ---: | ---: |\n",
                             dimension.c_str())
                       : format("\n%-26s %5s %8s %8s  %-24s %-24s\n", dimension.c_str(), "runs",
                                "recovery", "baseline", "rec fails (gl/g/n(s)/x)",
                                "base fails (gl/g/n(s)/x)");
    }
    const std::string rec = failures(row.recovery);
    const std::string base = failures(row.baseline);
    text += markdown ? format("| %s | %zu | %s %% | %s %% | %s | %s |\n", row.bin.name.c_str(),
                              row.recovery.runs, percent(row.recovery).c_str(),
                              percent(row.baseline).c_str(), rec.c_str(), base.c_str())
                     : format("  %-24s %5zu %7s%% %7s%%  %-24s %-24s\n", row.bin.name.c_str(),
                              row.recovery.runs, percent(row.recovery).c_str(),
                              percent(row.baseline).c_str(), rec.c_str(), base.c_str());
  }
  return text;
}

const char* const kFailureLegend =
    "failures: gl = the ground touched after levelling (still sinking), g = the ground touched "
    "before levelling, n = never in the target set, the ground not touched (in brackets: of those, "
    "settled off level at the end, the rates in the target set but the tilt above 3 deg: a steady "
    "attitude error), x = the wall never touched";

}  // namespace

std::string formatText(const EnvelopeSummary& summary) {
  std::string text = format("%-24s %-9s %5s %8s %8s %8s %8s %8s %7s %7s %5s %5s  %s\n", "band",
                            "strategy", "runs", "success", "t50 s", "t95 s", "alt50 m", "alt95 m",
                            "crash", "level", "only", "early", "fails gl/g/n(s)/x");
  for (const Line& l : linesOf(summary)) {
    text += format("%-24s %-9s %5zu %7.1f%% %8s %8s %8.2f %8.2f %6.1f%% %6.1f%% %5zu %5zu  %s\n",
                   l.band.c_str(), l.strategy, l.stats.runs, 100.0 * l.stats.success_rate,
                   seconds(l.stats.time_median_s).c_str(), seconds(l.stats.time_p95_s).c_str(),
                   l.stats.altitude_lost_median_m, l.stats.altitude_lost_p95_m,
                   100.0 * l.stats.crash_rate, 100.0 * l.stats.levelled_rate, l.only,
                   l.stats.early_alarms, failures(l.stats).c_str());
  }
  text += std::string(kFailureLegend) + "\n";
  text += gridText(summary, false);
  text += dispersionText(summary, false);
  text += "\n";
  const StrategyStats& all = summary.rows.front().recovery;
  text += format(
      "strategy detection: %zu of %zu impacts entered COLLISION, delay p95 %.1f ms, max %.1f ms\n",
      all.detected, all.impacts, all.detection_delay_p95_s * 1e3, all.detection_delay_max_s * 1e3);
  text += freeAirLine(summary.free_air) + "\n";
  return text;
}

std::string formatMarkdown(const EnvelopeSummary& summary) {
  std::string text =
      "| band | strategy | runs | success | time to recover, median | p95 | altitude "
      "lost, median | p95 | crashes | levelled | only this one recovered | fails gl / g / n (s) / "
      "x "
      "|\n"
      "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const Line& l : linesOf(summary)) {
    text += format(
        "| %s | %s | %zu | %.1f %% | %s s | %s s | %.2f m | %.2f m | %.1f %% | %.1f %% | %zu | "
        "%s |\n",
        l.band.c_str(), l.strategy, l.stats.runs, 100.0 * l.stats.success_rate,
        seconds(l.stats.time_median_s).c_str(), seconds(l.stats.time_p95_s).c_str(),
        l.stats.altitude_lost_median_m, l.stats.altitude_lost_p95_m, 100.0 * l.stats.crash_rate,
        100.0 * l.stats.levelled_rate, l.only, failures(l.stats).c_str());
  }
  text += "\n" + std::string(kFailureLegend) + ".\n";
  text += gridText(summary, true);
  text += dispersionText(summary, true);
  text += "\n" + freeAirLine(summary.free_air) + ".\n";
  return text;
}

}  // namespace qrecover::montecarlo
