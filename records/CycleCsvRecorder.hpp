#pragma once
// `qrecoverd --record FILE` and qrecover-recorder: every CycleRecord as one CSV line, written by
// the telemetry thread (never the loop) or the recorder's process. What the hardware-in-the-loop
// tests compare with the emulator's ground truth, what qrecover-plot draws and what
// qrecover-replay feeds back through the loop core. Columns: the field table's
// (records/CycleFields.hpp), in its order: the original 38 (names and formats unchanged),
// then the exact outputs and the cycle's inputs (raw IMU samples, commands, ESC feedback) at full
// precision (docs/TELEMETRY.md).
// Events have their own line format (kEventCsvHeader), for the recorder's events file.
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "records/RecordConsumer.hpp"

namespace qrecover::daemon {

extern const char* const kCycleCsvHeader;
extern const char* const kEventCsvHeader;

/// One CSV line (without the newline) for `record`, columns as kCycleCsvHeader.
std::string cycleCsvLine(const CycleRecord& record);
/// One CSV line (without the newline) for `event`, columns as kEventCsvHeader; seq as received
/// (Event_.seq), or the count of events the consumer saw.
std::string eventCsvLine(const EventRecord& event, std::uint64_t seq);

/// Reads cycle lines back: the columns are found by name in a header line, so a file from an
/// older or newer writer with extra or reordered columns still reads.
class CycleCsvReader {
 public:
  /// Error: the header lacks a column this reader needs (names it), else empty.
  std::string setHeader(std::string_view header_line);
  /// Parses `line` into `out`; the error names the column and the bad text, else empty.
  std::string parse(std::string_view line, CycleRecord& out) const;

 private:
  std::vector<int> cell_of_column_;  // per kCycleCsvHeader column, its cell index in the file
};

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
