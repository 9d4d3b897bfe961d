#pragma once
// qrecover-recorder's command line. Every value is checked; an error names the option, the value
// and the allowed range, as qrecoverd's configuration errors do. Hand-written, not on CLI11 as the
// other tools are (tools/cli): it reports every bad value at once, in that format, where CLI11
// stops at the first.
#include <cstdint>
#include <string>
#include <vector>

#include "tools/recorder/FlightRecorder.hpp"

namespace qrecover::recorder {

struct RecorderOptions {
  RecorderLimits limits{.directory = "/var/lib/qrecover-recordings"};
  std::uint32_t domain_id = 0;   ///< [0, 232], as [dds] domain_id
  std::string interface = "lo";  ///< as [dds] interface; "" leaves it to CYCLONEDDS_URI
  std::string config_path;       ///< qrecoverd's configuration, whose hash names the daemon
  bool help = false;
};

struct ParsedOptions {
  RecorderOptions options;
  std::vector<std::string> errors;  ///< empty: valid
};

ParsedOptions parseRecorderOptions(const std::vector<std::string>& args);

extern const char* const kRecorderUsage;

}  // namespace qrecover::recorder
