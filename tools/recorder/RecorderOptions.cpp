#include "tools/recorder/RecorderOptions.hpp"

#include <charconv>

namespace qrecover::recorder {
namespace {

constexpr std::uint64_t kKiB = 1ULL << 10;

// `text` as an integer in [low, high]; else an error naming the option and the range.
bool integerIn(const std::string& option, const std::string& text, std::uint64_t low,
               std::uint64_t high, const char* unit, std::uint64_t& out,
               std::vector<std::string>& errors) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  if (ec != std::errc{} || ptr != end || out < low || out > high) {
    errors.push_back(option + ": '" + text + "' is not an integer in [" + std::to_string(low) +
                     ", " + std::to_string(high) + "]" + (*unit != '\0' ? " " : "") + unit);
    return false;
  }
  return true;
}

}  // namespace

const char* const kRecorderUsage =
    "usage: qrecover-recorder [--dir DIR] [--file-cap-kib N] [--total-cap-kib N]\n"
    "                         [--domain N] [--interface IF] [--config FILE]\n"
    "  --dir DIR           where the recordings go (default /var/lib/qrecover-recordings)\n"
    "  --file-cap-kib N    a file pair (cycles and events) at most N KiB, [64, 1073741824]\n"
    "                      (262144: 256 MiB)\n"
    "  --total-cap-kib N   the directory's recordings at most N KiB, [64, 17179869184] and at\n"
    "                      least the file cap (4194304: 4 GiB); the oldest are deleted first\n"
    "  --domain N          DDS domain id, [0, 232] (0), as [dds] domain_id\n"
    "  --interface IF      DDS network interface (lo); \"\" leaves it to CYCLONEDDS_URI\n"
    "  --config FILE       qrecoverd's configuration: only a writer whose Info_ carries its\n"
    "                      hash is recorded as the daemon (without: the first Info_'s writer)\n";

ParsedOptions parseRecorderOptions(const std::vector<std::string>& args) {
  ParsedOptions parsed;
  RecorderOptions& o = parsed.options;
  std::vector<std::string>& errors = parsed.errors;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "--help" || arg == "-h") {
      o.help = true;
      continue;
    }
    const bool takes_value = arg == "--dir" || arg == "--file-cap-kib" ||
                             arg == "--total-cap-kib" || arg == "--domain" ||
                             arg == "--interface" || arg == "--config";
    if (!takes_value) {
      errors.push_back(arg + ": unknown option");
      continue;
    }
    if (i + 1 >= args.size()) {
      errors.push_back(arg + ": needs a value");
      break;
    }
    const std::string& value = args[++i];
    std::uint64_t n = 0;
    if (arg == "--dir") {
      if (value.empty()) {
        errors.push_back("--dir: must not be empty");
      }
      o.limits.directory = value;
    } else if (arg == "--file-cap-kib") {
      if (integerIn(arg, value, 64, 1ULL << 30, "KiB", n, errors)) {
        o.limits.file_cap_bytes = n * kKiB;
      }
    } else if (arg == "--total-cap-kib") {
      if (integerIn(arg, value, 64, 1ULL << 34, "KiB", n, errors)) {
        o.limits.total_cap_bytes = n * kKiB;
      }
    } else if (arg == "--domain") {
      if (integerIn(arg, value, 0, 232, "", n, errors)) {
        o.domain_id = static_cast<std::uint32_t>(n);
      }
    } else if (arg == "--config") {
      o.config_path = value;
    } else {
      o.interface = value;
    }
  }
  if (errors.empty() && o.limits.total_cap_bytes < o.limits.file_cap_bytes) {
    errors.push_back("--total-cap-kib: " + std::to_string(o.limits.total_cap_bytes / kKiB) +
                     " is below the file cap (" + std::to_string(o.limits.file_cap_bytes / kKiB) +
                     " KiB): must be at least it");
  }
  return parsed;
}

}  // namespace qrecover::recorder
