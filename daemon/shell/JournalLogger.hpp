#pragma once
// Writes the loop's events to the systemd journal with structured fields
// (QRECOVER_EVENT, QRECOVER_REASON, QRECOVER_FROM, QRECOVER_TO, ...) and as a
// readable line to stderr. Runs on the telemetry thread, never in the loop.
#include <cstdio>
#include <string>

#include "records/RecordConsumer.hpp"

namespace qrecover::daemon {

class JournalLogger final : public RecordConsumer {
 public:
  explicit JournalLogger(std::FILE* also_to = stderr) : also_to_(also_to) {}
  void consume(const Record& record) override;

  /// A line for a person: "state armed -> failsafe (esc-stale, motor 3)".
  static std::string describe(const EventRecord& event);

 private:
  std::FILE* also_to_;
};

/// A line to the journal and stderr from outside the loop (start-up, faults).
void logMessage(int priority, const std::string& message);

}  // namespace qrecover::daemon
