#include "tools/montecarlo/Summary.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdarg>
#include <cstdio>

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

}  // namespace

bool Band::contains(const EnvelopeSample& s) const {
  return s.speed_m_s > min_speed_m_s && s.speed_m_s <= max_speed_m_s &&
         std::abs(s.incidence_deg) <= max_incidence_deg;
}

std::vector<Band> standardBands() {
  return {{"all", 0.0, 1e9, 90.0},
          {"<= 1 m/s", 0.0, 1.0, 90.0},
          {"1-2 m/s", 1.0, 2.0, 90.0},
          {"2-3 m/s", 2.0, 3.0, 90.0},
          {"<= 2 m/s, <= 30 deg", 0.0, 2.0, 30.0}};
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

EnvelopeSummary summarise(const SweepResult& sweep) {
  EnvelopeSummary summary;
  for (const Band& band : standardBands()) {
    BandRow row;
    row.band = band;
    std::vector<const RunOutcome*> recovery;
    std::vector<const RunOutcome*> baseline;
    for (const SampleRuns& runs : sweep.collisions) {
      if (!band.contains(runs.sample)) {
        continue;
      }
      recovery.push_back(&runs.recovery);
      baseline.push_back(&runs.baseline);
      row.recovery_only += runs.recovery.recovered && !runs.baseline.recovered ? 1U : 0U;
      row.baseline_only += runs.baseline.recovered && !runs.recovery.recovered ? 1U : 0U;
    }
    row.recovery = summarise(recovery);
    row.baseline = summarise(baseline);
    summary.rows.push_back(row);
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

std::string formatText(const EnvelopeSummary& summary) {
  std::string text =
      format("%-20s %-9s %5s %8s %8s %8s %8s %8s %7s %7s %5s %5s\n", "band", "strategy", "runs",
             "success", "t50 s", "t95 s", "alt50 m", "alt95 m", "crash", "level", "only", "early");
  for (const Line& l : linesOf(summary)) {
    text += format("%-20s %-9s %5zu %7.1f%% %8s %8s %8.2f %8.2f %6.1f%% %6.1f%% %5zu %5zu\n",
                   l.band.c_str(), l.strategy, l.stats.runs, 100.0 * l.stats.success_rate,
                   seconds(l.stats.time_median_s).c_str(), seconds(l.stats.time_p95_s).c_str(),
                   l.stats.altitude_lost_median_m, l.stats.altitude_lost_p95_m,
                   100.0 * l.stats.crash_rate, 100.0 * l.stats.levelled_rate, l.only,
                   l.stats.early_alarms);
  }
  const StrategyStats& all = summary.rows.front().recovery;
  text += format(
      "strategy detection: %zu of %zu impacts entered COLLISION, delay p95 %.1f ms, max %.1f ms\n",
      all.detected, all.impacts, all.detection_delay_p95_s * 1e3, all.detection_delay_max_s * 1e3);
  text += freeAirLine(summary.free_air) + "\n";
  return text;
}

std::string formatMarkdown(const EnvelopeSummary& summary) {
  std::string text =
      "| speed band | strategy | runs | success | time to recover, median | p95 | altitude "
      "lost, median | p95 | crashes | levelled | only this one recovered |\n"
      "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const Line& l : linesOf(summary)) {
    text += format(
        "| %s | %s | %zu | %.1f %% | %s s | %s s | %.2f m | %.2f m | %.1f %% | %.1f %% | %zu |\n",
        l.band.c_str(), l.strategy, l.stats.runs, 100.0 * l.stats.success_rate,
        seconds(l.stats.time_median_s).c_str(), seconds(l.stats.time_p95_s).c_str(),
        l.stats.altitude_lost_median_m, l.stats.altitude_lost_p95_m, 100.0 * l.stats.crash_rate,
        100.0 * l.stats.levelled_rate, l.only);
  }
  text += "\n" + freeAirLine(summary.free_air) + ".\n";
  return text;
}

}  // namespace qrecover::montecarlo
