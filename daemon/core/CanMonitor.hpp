#pragma once
// What the loop learns each cycle from the CAN transport's counters, turned into events: the
// interface going down and coming back (kCanLinkDown, kCanLinkUp), error frames on the bus
// (kCanErrorFrames), frames the transport dropped because the transmit queue was full
// (kCanTxDropped, a saturated bus). The link's edges are published as they happen; the two counts
// at most once a second each, carrying everything since the last report, so that a bus in
// trouble cannot flood the journal. The loop's reaction to the link coming back (a zero command
// owed to every ESC) reads linkReturned().
#include <cstdint>

#include "can/CanTransport.hpp"
#include "daemon/core/Ports.hpp"

namespace qrecover::daemon {

class CanMonitor {
 public:
  static constexpr std::int64_t kReportPeriodNs = 1'000'000'000;

  /// Reads the counters (after the link's poll); publishes the events to `sink`.
  void observe(const can::TransportCounters& counters, std::int64_t now_ns,
               OutputSink& sink) noexcept;

  /// The socket is open on an interface that was up.
  [[nodiscard]] bool linkUp() const noexcept { return link_up_; }
  /// The link came back in the last observe().
  [[nodiscard]] bool linkReturned() const noexcept { return link_returned_; }

 private:
  /// Reports `current - reported` as one event when it rose and the last report of this kind is
  /// a second old; the count goes on accumulating otherwise.
  void reportCount(EventKind kind, Reason reason, std::uint64_t current, std::uint64_t& reported,
                   std::int64_t& reported_ns, std::int64_t now_ns, OutputSink& sink) noexcept;

  bool link_up_ = true;
  bool link_returned_ = false;
  std::uint64_t error_frames_reported_ = 0;
  std::uint64_t bus_off_seen_ = 0;
  std::int64_t error_frames_reported_ns_ = 0;
  std::uint64_t tx_dropped_reported_ = 0;
  std::int64_t tx_dropped_reported_ns_ = 0;
};

}  // namespace qrecover::daemon
