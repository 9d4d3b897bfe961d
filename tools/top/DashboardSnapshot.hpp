#pragma once
// What qrecover-top knows at one instant: the newest sample of each topic it reads and when it
// arrived, and the last events. Filled by TopSubscriber from DDS, drawn by renderDashboard: a
// plain value, so the drawing is tested without DDS or a terminal.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "telemetry/RecordMapping.hpp"

namespace qrecover::top {

struct DashboardSnapshot {
  std::int64_t now_ns = 0;  ///< this host's CLOCK_MONOTONIC at the drawing
  std::string source;       ///< where the data comes from, e.g. "domain 0 on lo"

  std::optional<telemetry::CycleMsg> cycle;  ///< newest rt/qrecover/state_lite sample
  std::int64_t cycle_received_ns = 0;        ///< when it arrived (this host's clock)
  std::uint64_t cycles_received = 0;         ///< samples so far

  std::optional<telemetry::HealthMsg> health;
  std::int64_t health_received_ns = 0;
  std::optional<telemetry::InfoMsg> info;

  std::deque<telemetry::EventMsg> events;  ///< the newest last, at most max_events
  std::size_t max_events = 8;
  std::uint64_t events_received = 0;

  /// ESC speed at a full bar [rpm] (the airframe's speed at full command, roughly).
  double rpm_full_scale = 40000.0;
  /// A topic silent this long is drawn as "no data for X s" [s].
  double stale_after_s = 1.0;
};

}  // namespace qrecover::top
