#include "daemon/core/EscMonitor.hpp"

namespace qrecover::daemon {

EscMonitor::EscMonitor(std::int64_t foreign_master_holdoff_ns,
                       std::int64_t error_holdoff_ns) noexcept
    : foreign_master_holdoff_ns_(foreign_master_holdoff_ns), error_holdoff_ns_(error_holdoff_ns) {
  observation_.stale_mask = stale_mask_;
}

bool EscMonitor::errorEventDue(std::size_t motor, const can::EscReport& report,
                               std::int64_t now_ns) noexcept {
  const auto bit = static_cast<std::uint8_t>(1U << motor);
  bool due = false;
  // Only a new esc.Status can say something new; a count that went down is an ESC that restarted
  // (AM32 clears it), which the reboot edge reports.
  if (report.status_count != error_statuses_[motor]) {
    error_statuses_[motor] = report.status_count;
    const bool rose = report.error_count > error_counts_[motor];
    error_counts_[motor] = report.error_count;
    if (rose) {
      last_error_rise_ns_[motor] = now_ns;
      if ((error_mask_ & bit) == 0 || now_ns - last_error_event_ns_[motor] >= error_holdoff_ns_) {
        last_error_event_ns_[motor] = now_ns;
        due = true;
      }
      error_mask_ = static_cast<std::uint8_t>(error_mask_ | bit);
    }
  }
  if ((error_mask_ & bit) != 0 && now_ns - last_error_rise_ns_[motor] > error_holdoff_ns_) {
    error_mask_ = static_cast<std::uint8_t>(error_mask_ & ~bit);
  }
  return due;
}

const EscObservation& EscMonitor::observe(const can::EscLink& esc, std::int64_t now_ns,
                                          OutputSink& sink) noexcept {
  const auto event = [&](EventKind kind, std::size_t motor, std::uint64_t value) {
    sink.publish(Record::of(EventRecord{.time_ns = now_ns,
                                        .kind = kind,
                                        .motor = static_cast<std::uint8_t>(motor + 1),
                                        .value = value}));
  };

  observation_.rebooted_mask = 0;
  for (std::size_t motor = 0; motor < can::kMotorCount; ++motor) {
    const auto bit = static_cast<std::uint8_t>(1U << motor);
    const can::EscReport& report = esc.report(motor);
    const bool stale = esc.stale(motor, now_ns);
    if (stale != ((stale_mask_ & bit) != 0)) {
      stale_mask_ = static_cast<std::uint8_t>(stale_mask_ ^ bit);
      event(stale ? EventKind::kEscStale : EventKind::kEscFresh, motor, 0);
    }
    if (report.reboots != reboots_[motor]) {
      reboots_[motor] = report.reboots;
      observation_.rebooted_mask = static_cast<std::uint8_t>(observation_.rebooted_mask | bit);
      event(EventKind::kEscRebooted, motor, report.reboots);
    }
    if (errorEventDue(motor, report, now_ns)) {
      event(EventKind::kEscErrors, motor, report.error_count);
    }
    observation_.rpm[motor] = report.rpm;
  }
  observation_.stale_mask = stale_mask_;
  observation_.error_mask = error_mask_;

  // The count, not the time, says whether a new foreign RawCommand or ArmingStatus arrived: a
  // time of 0 is both "never" and a valid stamp on a clock that starts at 0.
  const std::uint64_t foreign = esc.foreignMasterTransfers();
  if (foreign != foreign_master_transfers_) {
    foreign_master_transfers_ = foreign;
    last_foreign_ns_ = esc.lastForeignMasterNs();
    observation_.foreign_master_heard = true;
    observation_.last_foreign_master_ns = last_foreign_ns_;
    if (!foreign_episode_) {
      foreign_episode_ = true;
      sink.publish(Record::of(EventRecord{.time_ns = now_ns,
                                          .kind = EventKind::kForeignMaster,
                                          .reason = Reason::kForeignMaster,
                                          .value = foreign}));
    }
  } else if (foreign_episode_ && now_ns - last_foreign_ns_ > foreign_master_holdoff_ns_) {
    foreign_episode_ = false;
  }
  observation_.foreign_master_recent = foreign_episode_;
  return observation_;
}

}  // namespace qrecover::daemon
