#pragma once
// A recording as qrecover-replay reads it: one or more cycle CSV files (qrecoverd --record, or
// qrecover-recorder's flight files, whose '#' lines are the info header), their cycles in order.
#include <filesystem>
#include <string>
#include <vector>

#include "records/Records.hpp"

namespace qrecover::replay {

struct Recording {
  std::vector<daemon::CycleRecord> cycles;
  /// The '#' header lines (without the '#'), of the first file: version, config hash, clock.
  std::vector<std::string> header;
};

/// Appends the cycles of `file` to `out`; false with `error` naming the file and line.
bool readRecordingFile(const std::filesystem::path& file, Recording& out, std::string& error);

}  // namespace qrecover::replay
