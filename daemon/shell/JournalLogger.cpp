#include "daemon/shell/JournalLogger.hpp"

#include <syslog.h>
#include <systemd/sd-journal.h>

#include <cstdio>
#include <string>

namespace qrecover::daemon {
namespace {

int priorityOf(const EventRecord& event) {
  switch (event.kind) {
    case EventKind::kEscStale:
    case EventKind::kEscRebooted:
    case EventKind::kEscErrors:
    case EventKind::kSetpointTimeout:
    case EventKind::kForeignMaster:
    case EventKind::kOverrun:
    case EventKind::kImuFault:
    case EventKind::kCollision:
    case EventKind::kCanLinkDown:
    case EventKind::kCanErrorFrames:
    case EventKind::kCanTxDropped:
      return LOG_WARNING;
    case EventKind::kImuStatusChanged:
      return static_cast<ImuStatus>(event.value) == ImuStatus::kLost ? LOG_WARNING : LOG_INFO;
    case EventKind::kCommandRefused:
      return LOG_NOTICE;
    default:
      return LOG_INFO;
  }
}

}  // namespace

std::string JournalLogger::describe(const EventRecord& event) {
  std::string text = toString(event.kind);
  if (event.kind == EventKind::kStateChanged) {
    text += std::string(" ") + toString(event.from) + " -> " + toString(event.to);
  }
  if (event.kind == EventKind::kModeChanged) {
    text += std::string(" ") + control::toString(event.mode_from) + " -> " +
            control::toString(event.mode_to) + " (" + control::toString(event.mode_cause) + ")";
    return text;
  }
  if (event.kind == EventKind::kCollision) {
    char figures[96];
    std::snprintf(figures, sizeof figures, " %llu: peak %.1f m/s^2, delta_v %.2f m/s so far",
                  static_cast<unsigned long long>(event.value), double{event.peak_m_s2},
                  double{event.delta_v_m_s});
    return text + figures;
  }
  if (event.reason != Reason::kNone) {
    text += std::string(" (") + toString(event.reason) + ")";
  }
  if (event.motor != 0) {
    text += " motor " + std::to_string(event.motor);
  }
  if (event.request_id != 0) {
    text += " request " + std::to_string(event.request_id);
  }
  if (event.kind == EventKind::kImuStatusChanged) {
    text += std::string(" ") + toString(static_cast<ImuStatus>(event.value));
  } else if (event.value != 0) {
    text += " value " + std::to_string(event.value);
  }
  return text;
}

void JournalLogger::consume(const Record& record) {
  if (record.kind != Record::Kind::kEvent) {
    return;
  }
  const EventRecord& event = record.event;
  const std::string message = describe(event);
  sd_journal_send(
      "MESSAGE=%s", message.c_str(), "PRIORITY=%d", priorityOf(event), "QRECOVER_EVENT=%s",
      toString(event.kind), "QRECOVER_REASON=%s", toString(event.reason), "QRECOVER_FROM=%s",
      toString(event.from), "QRECOVER_TO=%s", toString(event.to), "QRECOVER_MOTOR=%u",
      static_cast<unsigned>(event.motor), "QRECOVER_REQUEST_ID=%u",
      static_cast<unsigned>(event.request_id), "QRECOVER_MODE_FROM=%s",
      control::toString(event.mode_from), "QRECOVER_MODE_TO=%s", control::toString(event.mode_to),
      "QRECOVER_MODE_CAUSE=%s", control::toString(event.mode_cause), "QRECOVER_TIME_NS=%lld",
      static_cast<long long>(event.time_ns), nullptr);
  if (also_to_ != nullptr) {
    std::fprintf(also_to_, "qrecoverd: %s\n", message.c_str());
    std::fflush(also_to_);
  }
}

void logMessage(int priority, const std::string& message) {
  sd_journal_send("MESSAGE=%s", message.c_str(), "PRIORITY=%d", priority, nullptr);
  std::fprintf(stderr, "qrecoverd: %s\n", message.c_str());
  std::fflush(stderr);
}

}  // namespace qrecover::daemon
