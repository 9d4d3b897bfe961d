#pragma once
// The recorder's files: every cycle and every event of qrecoverd's telemetry into a directory,
// one pair of files per flight and part:
//   qrecover-NNNNNN.csv         cycles, in the cycle CSV of records/CycleCsvRecorder.hpp
//                               (qrecover-replay and qrecover-plot read it); '#' lines are the
//                               header (the daemon's Info_: version, config and guard hashes,
//                               the clock mapping) and notes (gaps, info updates)
//   qrecover-NNNNNN.events.csv  the events of the same span (kEventCsvHeader), same header
// NNNNNN counts up across the directory's files (a restarted recorder continues after the
// highest). A new pair opens on the first cycle, at every arming (a cycle ARMED or FAILSAFE
// after one that was neither: a flight), and when the pair would pass the file cap (a part).
// The directory is kept under the total cap by deleting the oldest pairs first, so that the
// closed pairs plus a full current pair never exceed it.
//
// Events arrive on their own topic, so one may come before the cycles of its time: each is held
// until a cycle at or after its time has been written (or flushEvents()), so the arming event
// opens the flight's events file like its cycle opens the cycles file.
//
// Durability: fflush after every State_ sample (cycles()), fflush and fsync of both files
// after every state_changed and mode_changed event written (the moments a crash analysis needs
// most), once a second (sync(), the main loop) and when a pair closes; the directory is fsynced
// when a pair is created (and the oldest deleted), so that the new names survive a power cut.
// A write that fails is said on stderr at once (the first failure of each pair, with the file
// and the error), and counted.
//
// No DDS here: qrecover_recorder_main.cpp feeds it, the unit tests too.
#include <cstdint>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "records/Records.hpp"

namespace qrecover::recorder {

struct RecorderLimits {
  std::filesystem::path directory;
  std::uint64_t file_cap_bytes = 256ULL << 20;    ///< a pair of files at most [bytes]
  std::uint64_t total_cap_bytes = 4096ULL << 20;  ///< the directory's pairs at most, >= file cap
};

struct RecorderStats {
  std::uint64_t cycles = 0;          ///< written
  std::uint64_t events = 0;          ///< written
  std::uint64_t gaps = 0;            ///< noted
  std::uint64_t missing_cycles = 0;  ///< in the gaps
  std::uint64_t files_opened = 0;    ///< pairs
  std::uint64_t files_deleted = 0;   ///< pairs, for the total cap
  std::uint64_t write_errors = 0;
  std::uint64_t syncs = 0;            ///< fsyncs of the pair's files (both count as one)
  std::uint64_t directory_syncs = 0;  ///< fsyncs of the directory
};

class FlightRecorder {
 public:
  explicit FlightRecorder(RecorderLimits limits);
  ~FlightRecorder();
  FlightRecorder(const FlightRecorder&) = delete;
  FlightRecorder& operator=(const FlightRecorder&) = delete;

  /// The daemon's Info_ as header lines (without '#'): written at the top of every pair from now
  /// on, and as a note into the open pair.
  void setInfo(std::vector<std::string> lines);

  /// One State_ sample's cycles, in order. batch_seq and ring_dropped_cycles (cumulative) explain
  /// a gap in the cycle numbers, which is noted in the cycles file.
  void cycles(std::uint64_t batch_seq, std::uint64_t ring_dropped_cycles,
              const std::vector<daemon::CycleRecord>& records);
  /// One event (Event_.seq as received; a gap in seq is noted).
  void event(const daemon::EventRecord& event, std::uint64_t seq);
  /// Writes the held events whatever their time (the cycles stopped coming).
  void flushEvents();
  /// fflush and fsync both files (the main loop: once a second, and before it exits).
  void sync();
  /// flushEvents, sync and close.
  void close();

  [[nodiscard]] const RecorderStats& stats() const noexcept { return stats_; }
  /// The open cycles file, empty before the first cycle.
  [[nodiscard]] const std::filesystem::path& currentFile() const noexcept { return cycles_path_; }

 private:
  void open(const char* why, std::int64_t time_ns);
  void closeFiles();
  void enforceTotalCap();
  void writeCycleLine(const std::string& line);
  void writeEventsUpTo(std::int64_t time_ns, bool all);
  bool put(std::FILE* file, const std::string& text);
  void syncFiles();
  void syncDirectory();
  void writeFailed(std::FILE* file);
  [[nodiscard]] std::string header(const char* kind, const char* why, std::int64_t time_ns) const;

  RecorderLimits limits_;
  std::vector<std::string> info_{};
  std::FILE* cycles_file_ = nullptr;
  std::FILE* events_file_ = nullptr;
  std::filesystem::path cycles_path_;
  std::filesystem::path events_path_;
  bool write_failure_said_ = false;  ///< for the open pair
  std::uint64_t number_ = 0;         ///< of the open pair
  std::uint64_t bytes_ = 0;          ///< in the open pair
  std::uint64_t flight_ = 0;         ///< armings seen (0: before the first)
  std::uint64_t part_ = 0;           ///< of the flight
  bool have_cycle_ = false;
  daemon::CycleRecord last_cycle_{};
  std::uint64_t last_ring_dropped_ = 0;
  std::uint64_t last_batch_seq_ = 0;
  bool have_event_seq_ = false;
  std::uint64_t last_event_seq_ = 0;
  std::deque<std::pair<daemon::EventRecord, std::uint64_t>> held_events_;
  RecorderStats stats_{};
};

/// The pairs in `directory`, by number, oldest first: (number, total bytes of the pair).
std::vector<std::pair<std::uint64_t, std::uint64_t>> recordingPairs(
    const std::filesystem::path& directory);

}  // namespace qrecover::recorder
