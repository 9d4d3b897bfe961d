#include "daemon/core/CanMonitor.hpp"

#include <cstddef>

namespace qrecover::daemon {

void CanMonitor::reportCount(EventKind kind, Reason reason, std::uint64_t current,
                             std::uint64_t& reported, std::int64_t& reported_ns,
                             std::int64_t now_ns, OutputSink& sink) noexcept {
  const bool due = reported_ns == 0 || now_ns - reported_ns >= kReportPeriodNs;
  if (current <= reported || !due) {
    return;
  }
  sink.publish(Record::of(
      EventRecord{.time_ns = now_ns, .kind = kind, .reason = reason, .value = current - reported}));
  reported = current;
  reported_ns = now_ns;
}

void CanMonitor::observe(const can::TransportCounters& counters, std::int64_t now_ns,
                         OutputSink& sink) noexcept {
  // Every loss is followed by exactly one reopen once the interface is up again.
  const bool up = counters.reopens >= counters.link_losses;
  link_returned_ = up && !link_up_;
  if (up != link_up_) {
    link_up_ = up;
    sink.publish(
        Record::of(EventRecord{.time_ns = now_ns,
                               .kind = up ? EventKind::kCanLinkUp : EventKind::kCanLinkDown,
                               .reason = up ? Reason::kNone : Reason::kCanLinkDown,
                               .value = up ? counters.reopens : counters.link_losses}));
  }
  // A bus-off among the frames names the report: the controller left the bus.
  const std::uint64_t bus_off =
      counters.error_frames[static_cast<std::size_t>(can::CanErrorClass::kBusOff)];
  const Reason error_reason = bus_off > bus_off_seen_ ? Reason::kCanBusOff : Reason::kCanBusErrors;
  const std::uint64_t before = error_frames_reported_;
  reportCount(EventKind::kCanErrorFrames, error_reason, counters.error_frames_received,
              error_frames_reported_, error_frames_reported_ns_, now_ns, sink);
  if (error_frames_reported_ != before) {
    bus_off_seen_ = bus_off;
  }
  reportCount(EventKind::kCanTxDropped, Reason::kCanQueueFull, counters.tx_dropped_queue_full,
              tx_dropped_reported_, tx_dropped_reported_ns_, now_ns, sink);
}

}  // namespace qrecover::daemon
