#pragma once
// `qrecoverd --record FILE`: every CycleRecord as one CSV line, written by the telemetry thread
// (never the loop). What the hardware-in-the-loop tests compare with the emulator's ground truth,
// and a flight team's first look at a bench run; the DDS recorder of the telemetry issue supersedes
// it for flights. Columns: see kCycleCsvHeader.
#include <cstdio>
#include <string>

#include "daemon/shell/RecordConsumer.hpp"

namespace qrecover::daemon {

extern const char* const kCycleCsvHeader;

/// One CSV line (without the newline) for `record`, columns as kCycleCsvHeader.
std::string cycleCsvLine(const CycleRecord& record);

class CycleCsvRecorder final : public RecordConsumer {
 public:
  /// Writes to `file` (owned by the caller), header first.
  explicit CycleCsvRecorder(std::FILE* file);
  void consume(const Record& record) override;
  /// Lines written (cycle records).
  [[nodiscard]] std::uint64_t lines() const noexcept { return lines_; }

 private:
  std::FILE* file_;
  std::uint64_t lines_ = 0;
};

}  // namespace qrecover::daemon
