#include "tools/recorder/FlightRecorder.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstring>
#include <system_error>

#include "records/CycleCsvRecorder.hpp"

namespace qrecover::recorder {
namespace {

constexpr const char* kPrefix = "qrecover-";

bool armed(daemon::VehicleState state) noexcept {
  return state == daemon::VehicleState::kArmed || state == daemon::VehicleState::kFailsafe;
}

std::string pairName(std::uint64_t number, const char* suffix) {
  char name[64];
  std::snprintf(name, sizeof name, "%s%06" PRIu64 "%s", kPrefix, number, suffix);
  return name;
}

// The number of a recorder file name ("qrecover-000012.csv", "qrecover-000012.events.csv").
bool numberOf(const std::string& name, std::uint64_t& number) {
  const std::string prefix = kPrefix;
  if (name.rfind(prefix, 0) != 0 || name.size() < prefix.size() + 6 + 4) {
    return false;
  }
  const std::string digits = name.substr(prefix.size(), 6);
  const std::string rest = name.substr(prefix.size() + 6);
  if (rest != ".csv" && rest != ".events.csv") {
    return false;
  }
  number = 0;
  for (const char c : digits) {
    if (c < '0' || c > '9') {
      return false;
    }
    number = number * 10 + static_cast<std::uint64_t>(c - '0');
  }
  return true;
}

}  // namespace

std::vector<std::pair<std::uint64_t, std::uint64_t>> recordingPairs(
    const std::filesystem::path& directory) {
  std::vector<std::pair<std::uint64_t, std::uint64_t>> pairs;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(directory, ec)) {
    std::uint64_t number = 0;
    if (!entry.is_regular_file(ec) || !numberOf(entry.path().filename().string(), number)) {
      continue;
    }
    const std::uint64_t size = entry.file_size(ec);
    auto it = std::find_if(pairs.begin(), pairs.end(),
                           [number](const auto& p) { return p.first == number; });
    if (it == pairs.end()) {
      pairs.emplace_back(number, ec ? 0 : size);
    } else {
      it->second += ec ? 0 : size;
    }
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

FlightRecorder::FlightRecorder(RecorderLimits limits) : limits_(std::move(limits)) {
  const auto pairs = recordingPairs(limits_.directory);
  number_ = pairs.empty() ? 0 : pairs.back().first;  // the next pair is number_ + 1
}

FlightRecorder::~FlightRecorder() {
  close();
}

void FlightRecorder::setInfo(std::vector<std::string> lines) {
  info_ = std::move(lines);
  have_event_seq_ = false;  // a new daemon run numbers its events from 0
  if (cycles_file_ != nullptr) {
    std::string note;
    for (const std::string& line : info_) {
      note += "# info " + line + "\n";
    }
    bytes_ += note.size() * 2;
    put(cycles_file_, note);
    put(events_file_, note);
  }
}

std::string FlightRecorder::header(const char* kind, const char* why, std::int64_t time_ns) const {
  std::string text = "# qrecover recording (qrecover-recorder): " + std::string(kind) + "\n";
  char line[256];
  std::snprintf(line, sizeof line,
                "# file %06" PRIu64 ", flight %" PRIu64 " part %" PRIu64
                ", opened at cycle time %" PRId64 " ns: %s\n",
                number_, flight_, part_, time_ns, why);
  text += line;
  if (info_.empty()) {
    text += "# info not received yet (it follows as '# info' lines when it arrives)\n";
  }
  for (const std::string& info : info_) {
    text += "# " + info + "\n";
  }
  return text;
}

void FlightRecorder::open(const char* why, std::int64_t time_ns) {
  closeFiles();
  ++number_;
  std::error_code ec;
  std::filesystem::create_directories(limits_.directory, ec);
  enforceTotalCap();
  cycles_path_ = limits_.directory / pairName(number_, ".csv");
  events_path_ = limits_.directory / pairName(number_, ".events.csv");
  cycles_file_ = std::fopen(cycles_path_.c_str(), "w");
  events_file_ = std::fopen(events_path_.c_str(), "w");
  bytes_ = 0;
  write_failure_said_ = false;
  if (cycles_file_ == nullptr || events_file_ == nullptr) {
    ++stats_.write_errors;
    std::fprintf(stderr, "qrecover-recorder: cannot create %s: %s\n", cycles_path_.c_str(),
                 std::strerror(errno));
    return;
  }
  syncDirectory();  // the new names (and the deleted ones) survive a power cut
  ++stats_.files_opened;
  const std::string cycles_head =
      header("cycles", why, time_ns) + std::string(daemon::kCycleCsvHeader) + "\n";
  const std::string events_head =
      header("events", why, time_ns) + std::string(daemon::kEventCsvHeader) + "\n";
  bytes_ = cycles_head.size() + events_head.size();
  put(cycles_file_, cycles_head);
  put(events_file_, events_head);
}

void FlightRecorder::closeFiles() {
  syncFiles();
  for (std::FILE** file : {&cycles_file_, &events_file_}) {
    if (*file != nullptr && std::fclose(*file) != 0) {
      writeFailed(*file);
    }
    *file = nullptr;
  }
}

void FlightRecorder::syncFiles() {
  bool any = false;
  for (std::FILE* file : {cycles_file_, events_file_}) {
    if (file != nullptr) {
      any = true;
      if (std::fflush(file) != 0 || ::fsync(::fileno(file)) != 0) {
        writeFailed(file);
      }
    }
  }
  stats_.syncs += any ? 1 : 0;
}

void FlightRecorder::syncDirectory() {
  const int fd = ::open(limits_.directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    ++stats_.write_errors;
    std::fprintf(stderr, "qrecover-recorder: cannot sync the directory %s: %s\n",
                 limits_.directory.c_str(), std::strerror(errno));
  } else {
    ++stats_.directory_syncs;
  }
  if (fd >= 0) {
    ::close(fd);
  }
}

void FlightRecorder::writeFailed(std::FILE* file) {
  ++stats_.write_errors;
  if (!write_failure_said_) {
    write_failure_said_ = true;
    const std::filesystem::path& path = file == cycles_file_ ? cycles_path_ : events_path_;
    std::fprintf(stderr,
                 "qrecover-recorder: cannot write %s: %s (said once per file pair; counted)\n",
                 path.c_str(), std::strerror(errno));
  }
}

void FlightRecorder::enforceTotalCap() {
  // Room for the pair about to open (up to the file cap) under the total cap: the oldest go.
  auto pairs = recordingPairs(limits_.directory);
  std::uint64_t total = 0;
  for (const auto& [number, bytes] : pairs) {
    total += bytes;
  }
  for (const auto& [number, bytes] : pairs) {
    if (total + limits_.file_cap_bytes <= limits_.total_cap_bytes) {
      break;
    }
    std::error_code ec;
    std::filesystem::remove(limits_.directory / pairName(number, ".csv"), ec);
    std::filesystem::remove(limits_.directory / pairName(number, ".events.csv"), ec);
    total -= bytes;
    ++stats_.files_deleted;
  }
}

bool FlightRecorder::put(std::FILE* file, const std::string& text) {
  if (file == nullptr) {
    ++stats_.write_errors;  // the pair could not be created (said then)
    return false;
  }
  if (std::fwrite(text.data(), 1, text.size(), file) != text.size()) {
    writeFailed(file);
    return false;
  }
  return true;
}

void FlightRecorder::writeCycleLine(const std::string& line) {
  put(cycles_file_, line);
  bytes_ += line.size();
}

void FlightRecorder::cycles(std::uint64_t batch_seq, std::uint64_t ring_dropped_cycles,
                            const std::vector<daemon::CycleRecord>& records) {
  for (const daemon::CycleRecord& r : records) {
    const std::string line = daemon::cycleCsvLine(r) + "\n";
    const bool flight_starts = armed(r.state) && (!have_cycle_ || !armed(last_cycle_.state));
    if (cycles_file_ == nullptr) {
      flight_ += flight_starts ? 1 : 0;
      part_ = 1;
      open(flight_starts ? "arming" : "start", r.time_ns);
    } else if (flight_starts) {
      ++flight_;
      part_ = 1;
      writeEventsUpTo(r.time_ns - 1, false);  // the last flight's events stay with it
      open("arming", r.time_ns);
    } else if (bytes_ + line.size() > limits_.file_cap_bytes) {
      ++part_;
      writeEventsUpTo(r.time_ns - 1, false);
      open("file cap", r.time_ns);
    }
    if (have_cycle_ && r.cycle != last_cycle_.cycle + 1 && r.cycle > last_cycle_.cycle) {
      const std::uint64_t missing = r.cycle - last_cycle_.cycle - 1;
      char note[256];
      std::snprintf(note, sizeof note,
                    "# gap: %" PRIu64 " cycles missing after cycle %" PRIu64
                    " (the daemon's ring dropped %" PRIu64 " since; batch_seq %" PRIu64
                    " -> %" PRIu64 ")\n",
                    missing, last_cycle_.cycle, ring_dropped_cycles - last_ring_dropped_,
                    last_batch_seq_, batch_seq);
      writeCycleLine(note);
      ++stats_.gaps;
      stats_.missing_cycles += missing;
    }
    writeCycleLine(line);
    ++stats_.cycles;
    have_cycle_ = true;
    last_cycle_ = r;
    last_ring_dropped_ = ring_dropped_cycles;
    last_batch_seq_ = batch_seq;
    writeEventsUpTo(r.time_ns, false);
  }
  // To the kernel after every sample (a crash of the recorder loses nothing written); to the
  // disk by syncFiles.
  for (std::FILE* file : {cycles_file_, events_file_}) {
    if (file != nullptr && std::fflush(file) != 0) {
      writeFailed(file);
    }
  }
}

void FlightRecorder::event(const daemon::EventRecord& event, std::uint64_t seq) {
  held_events_.emplace_back(event, seq);
  if (have_cycle_) {
    writeEventsUpTo(last_cycle_.time_ns, false);
  }
}

void FlightRecorder::writeEventsUpTo(std::int64_t time_ns, bool all) {
  while (!held_events_.empty() && (all || held_events_.front().first.time_ns <= time_ns)) {
    const auto [event, seq] = held_events_.front();
    held_events_.pop_front();
    if (events_file_ == nullptr) {
      continue;  // no pair yet (no cycle received): nothing to attach it to
    }
    if (have_event_seq_ && seq > last_event_seq_ + 1) {
      const std::string note = "# gap: events " + std::to_string(last_event_seq_ + 1) + ".." +
                               std::to_string(seq - 1) + " missing\n";
      put(events_file_, note);
      bytes_ += note.size();
    }
    have_event_seq_ = true;
    last_event_seq_ = seq;
    const std::string line = daemon::eventCsvLine(event, seq) + "\n";
    put(events_file_, line);
    bytes_ += line.size();
    ++stats_.events;
    if (event.kind == daemon::EventKind::kStateChanged ||
        event.kind == daemon::EventKind::kModeChanged) {
      syncFiles();  // on disk now: the cycles up to it and the transition itself
    }
  }
}

void FlightRecorder::flushEvents() {
  if (events_file_ == nullptr && !held_events_.empty()) {
    part_ = 1;
    open("events before any cycle", held_events_.front().first.time_ns);
  }
  writeEventsUpTo(0, true);
}

void FlightRecorder::sync() {
  syncFiles();
}

void FlightRecorder::close() {
  flushEvents();
  closeFiles();
}

}  // namespace qrecover::recorder
