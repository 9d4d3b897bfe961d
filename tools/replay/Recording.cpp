#include "tools/replay/Recording.hpp"

#include <fstream>

#include "records/CycleCsvRecorder.hpp"

namespace qrecover::replay {

bool readRecordingFile(const std::filesystem::path& file, Recording& out, std::string& error) {
  std::ifstream in(file);
  if (!in) {
    error = file.string() + ": cannot open";
    return false;
  }
  const bool first_file = out.cycles.empty() && out.header.empty();
  daemon::CycleCsvReader reader;
  bool have_header = false;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty()) {
      continue;
    }
    if (line.front() == '#') {
      if (first_file) {
        out.header.push_back(line.substr(1));
      }
      continue;
    }
    const std::string problem =
        have_header ? reader.parse(line, out.cycles.emplace_back()) : reader.setHeader(line);
    if (!problem.empty()) {
      error = file.string() + ":" + std::to_string(number) + ": " + problem;
      return false;
    }
    have_header = true;
  }
  if (!have_header) {
    error = file.string() + ": no header line (not a cycle CSV)";
    return false;
  }
  return true;
}

}  // namespace qrecover::replay
