#include "telemetry/LoopHealth.hpp"

#include <algorithm>

namespace qrecover::telemetry {

void LoopHealth::onCycle(const daemon::CycleRecord& record,
                         std::int64_t first_deadline_ns) noexcept {
  // A period only between consecutive cycles: a cycle the ring dropped would double it.
  if (any_ && record.cycle == previous_cycle_ + 1) {
    const std::int64_t period = record.time_ns - previous_time_ns_;
    if (window_periods_ == 0) {
      period_min_ns_ = period;
      period_max_ns_ = period;
    } else {
      period_min_ns_ = std::min(period_min_ns_, period);
      period_max_ns_ = std::max(period_max_ns_, period);
    }
    period_sum_ns_ += period;
    ++window_periods_;
  }
  if (first_deadline_ns != 0) {
    const auto periods = static_cast<std::int64_t>(record.cycle + record.missed_periods);
    const std::int64_t lateness =
        std::max<std::int64_t>(0, record.time_ns - (first_deadline_ns + periods * period_ns_));
    const auto edge = std::lower_bound(kLatenessEdgesNs.begin(), kLatenessEdgesNs.end(), lateness);
    ++histogram_[static_cast<std::size_t>(edge - kLatenessEdgesNs.begin())];
    lateness_max_ns_ = std::max(lateness_max_ns_, lateness);
    lateness_max_run_ns_ = std::max(lateness_max_run_ns_, lateness);
  }
  ++window_cycles_;
  previous_time_ns_ = record.time_ns;
  previous_cycle_ = record.cycle;
  latest_ = record;
  any_ = true;
}

void LoopHealth::fillAndRestartWindow(HealthMsg& out) noexcept {
  out.time_ns = latest_.time_ns;
  out.cycle = latest_.cycle;
  out.vehicle_state = static_cast<std::uint8_t>(latest_.state);
  out.mode = static_cast<std::uint8_t>(latest_.mode);
  out.imu_status = static_cast<std::uint8_t>(latest_.imu_status);
  out.esc_stale_mask = latest_.esc_stale_mask;
  out.esc_error_mask = latest_.esc_error_mask;
  out.window_cycles = window_cycles_;
  out.period_min_ns = period_min_ns_;
  out.period_max_ns = period_max_ns_;
  out.period_mean_ns = window_periods_ == 0 ? 0 : period_sum_ns_ / window_periods_;
  out.lateness_max_ns = lateness_max_ns_;
  out.lateness_max_ns_run = lateness_max_run_ns_;
  std::copy(histogram_.begin(), histogram_.end(), out.lateness_histogram);
  // The 99th percentile's bin: the first whose cumulative count reaches 99 % of all.
  std::uint64_t total = 0;
  for (const std::uint64_t n : histogram_) {
    total += n;
  }
  out.lateness_p99_ns = 0;
  std::uint64_t below = 0;
  for (std::size_t bin = 0; bin < kBins && total > 0; ++bin) {
    below += histogram_[bin];
    if (below * 100 >= total * 99) {
      out.lateness_p99_ns =
          bin < kLatenessEdgesNs.size() ? kLatenessEdgesNs[bin] : lateness_max_run_ns_;
      break;
    }
  }
  out.late_wakeups = latest_.late_wakeups;
  out.missed_periods = latest_.missed_periods;
  out.can_tx_dropped = latest_.can_tx_dropped;
  out.imu_samples_total = latest_.imu_samples_total;
  out.imu_fifo_overflows = latest_.imu_fifo_overflows;
  out.imu_samples_lost = latest_.imu_samples_lost;
  out.imu_errors = latest_.imu_errors;

  window_cycles_ = 0;
  window_periods_ = 0;
  period_min_ns_ = 0;
  period_max_ns_ = 0;
  period_sum_ns_ = 0;
  lateness_max_ns_ = 0;
}

}  // namespace qrecover::telemetry
