// FlightRecorder without DDS: a file pair per flight, parts at the file cap, the directory under
// the total cap (oldest deleted), gaps noted, events with their cycles, and the options' errors.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "records/CycleCsvRecorder.hpp"
#include "tests/support/CsvTable.hpp"
#include "tools/recorder/FlightRecorder.hpp"
#include "tools/recorder/RecorderOptions.hpp"

namespace qrecover::recorder {
namespace {

using daemon::CycleRecord;
using daemon::VehicleState;
using qrecover::testing::CsvTable;

class FlightRecorderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("flight-recorder-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  static CycleRecord cycle(std::uint64_t n, VehicleState state) {
    CycleRecord r{};
    r.cycle = n;
    r.time_ns = 1'000'000'000 + static_cast<std::int64_t>(n) * 1'000'000;
    r.state = state;
    r.imu_samples = 1;
    r.imu_raw[0].accel = {1, 2, -2048};
    return r;
  }

  // Each cycles file, by file number.
  [[nodiscard]] std::vector<CsvTable> cycleFiles() const {
    std::vector<CsvTable> files;
    for (const auto& [number, bytes] : recordingPairs(dir_)) {
      char name[64];
      std::snprintf(name, sizeof name, "qrecover-%06llu.csv",
                    static_cast<unsigned long long>(number));
      files.push_back(CsvTable::read((dir_ / name).string()));
    }
    return files;
  }

  std::filesystem::path dir_;
};

TEST_F(FlightRecorderTest, AFilePairPerFlightWithTheInfoHeader) {
  {
    FlightRecorder recorder(
        {.directory = dir_, .file_cap_bytes = 1 << 20, .total_cap_bytes = 8 << 20});
    recorder.setInfo({"software_version: 0.1.0 (git test)", "config_hash: fnv1a64:0123"});
    std::vector<CycleRecord> batch;
    for (std::uint64_t n = 0; n < 30; ++n) {
      // Disarmed, armed (flight 1), disarmed, armed again (flight 2).
      const bool armed = (n >= 10 && n < 15) || n >= 20;
      batch.push_back(cycle(n, armed ? VehicleState::kArmed : VehicleState::kDisarmed));
    }
    // The arming event arrives before the cycles of its time (its own topic): it is held and
    // goes with its flight, not into the file open when it arrived.
    recorder.cycles(0, 0, std::vector<CycleRecord>(batch.begin(), batch.begin() + 5));
    recorder.event({.time_ns = batch[10].time_ns,
                    .kind = daemon::EventKind::kStateChanged,
                    .to = VehicleState::kArmed},
                   0);
    recorder.cycles(1, 0, std::vector<CycleRecord>(batch.begin() + 5, batch.end()));
    recorder.close();
    EXPECT_EQ(recorder.stats().files_opened, 3U);
    EXPECT_EQ(recorder.stats().cycles, 30U);
    EXPECT_EQ(recorder.stats().events, 1U);
  }
  const auto files = cycleFiles();
  ASSERT_EQ(files.size(), 3U);
  EXPECT_EQ(files[0].rows(), 10U);  // 0..9, before the first arming
  EXPECT_EQ(files[1].rows(), 10U);  // 10..19: the flight and the time on the ground after it
  EXPECT_EQ(files[2].rows(), 10U);
  std::ifstream first(dir_ / "qrecover-000002.csv");
  std::stringstream text;
  text << first.rdbuf();
  EXPECT_NE(text.str().find("# software_version: 0.1.0 (git test)"), std::string::npos);
  EXPECT_NE(text.str().find("flight 1 part 1"), std::string::npos);
  std::ifstream events(dir_ / "qrecover-000002.events.csv");
  std::stringstream event_text;
  event_text << events.rdbuf();
  EXPECT_NE(event_text.str().find(",state_changed,"), std::string::npos);
}

TEST_F(FlightRecorderTest, PartsAtTheFileCapAndTheTotalCapDeletesTheOldest) {
  const std::uint64_t file_cap = 64 * 1024;
  const std::uint64_t total_cap = 4 * file_cap;
  std::uint64_t written = 0;
  {
    FlightRecorder recorder(
        {.directory = dir_, .file_cap_bytes = file_cap, .total_cap_bytes = total_cap});
    for (std::uint64_t n = 0; n < 2000; ++n) {
      recorder.cycles(n, 0, {cycle(n, VehicleState::kArmed)});
      written += 1;
    }
    recorder.close();
    EXPECT_GT(recorder.stats().files_opened, 6U);
    EXPECT_GT(recorder.stats().files_deleted, 0U);
  }
  std::uint64_t total = 0;
  const auto pairs = recordingPairs(dir_);
  for (const auto& [number, bytes] : pairs) {
    EXPECT_LE(bytes, file_cap) << number;
    total += bytes;
  }
  EXPECT_LE(total, total_cap);
  // The newest survive, and end with the last cycle; the numbering has no hole among them.
  for (std::size_t i = 1; i < pairs.size(); ++i) {
    EXPECT_EQ(pairs[i].first, pairs[i - 1].first + 1);
  }
  const auto files = cycleFiles();
  ASSERT_FALSE(files.empty());
  const CsvTable& last = files.back();
  ASSERT_GT(last.rows(), 0U);
  EXPECT_EQ(last.text(last.rows() - 1, last.column("cycle")), "1999");
  EXPECT_EQ(written, 2000U);
}

TEST_F(FlightRecorderTest, AGapInTheCyclesIsNoted) {
  {
    FlightRecorder recorder(
        {.directory = dir_, .file_cap_bytes = 1 << 20, .total_cap_bytes = 1 << 22});
    recorder.cycles(0, 0, {cycle(0, VehicleState::kDisarmed), cycle(1, VehicleState::kDisarmed)});
    recorder.cycles(2, 5, {cycle(7, VehicleState::kDisarmed)});
    recorder.close();
    EXPECT_EQ(recorder.stats().gaps, 1U);
    EXPECT_EQ(recorder.stats().missing_cycles, 5U);
  }
  std::ifstream in(dir_ / "qrecover-000001.csv");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("# gap: 5 cycles missing after cycle 1 (the daemon's ring dropped 5"),
            std::string::npos)
      << text.str().substr(0, 400);
}

// What the file holds on disk now, without the recorder's sync or close.
std::string onDisk(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST_F(FlightRecorderTest, StateAndModeEventsAreOnDiskAsSoonAsTheyAreWritten) {
  FlightRecorder recorder(
      {.directory = dir_, .file_cap_bytes = 1 << 20, .total_cap_bytes = 1 << 22});
  for (std::uint64_t n = 0; n < 5; ++n) {
    recorder.cycles(n / 10, 0, {cycle(n, VehicleState::kDisarmed)});
  }
  recorder.event({.time_ns = cycle(5, VehicleState::kArmed).time_ns,
                  .kind = daemon::EventKind::kStateChanged,
                  .reason = daemon::Reason::kOperator,
                  .from = VehicleState::kDisarmed,
                  .to = VehicleState::kArmed},
                 0);
  recorder.cycles(1, 0, {cycle(5, VehicleState::kArmed)});  // the arming: a new pair
  const auto events = dir_ / "qrecover-000002.events.csv";
  EXPECT_NE(onDisk(events).find(",state_changed,operator,DISARMED,ARMED,"), std::string::npos)
      << onDisk(events);
  EXPECT_NE(onDisk(dir_ / "qrecover-000002.csv").find("\n1005000000,5,"), std::string::npos);

  recorder.event({.time_ns = cycle(7, VehicleState::kArmed).time_ns,
                  .kind = daemon::EventKind::kModeChanged,
                  .mode_from = control::FlightMode::kNormal,
                  .mode_to = control::FlightMode::kCollision,
                  .mode_cause = control::ModeCause::kCollisionDetected},
                 1);
  recorder.cycles(1, 0, {cycle(6, VehicleState::kArmed), cycle(7, VehicleState::kArmed)});
  EXPECT_NE(onDisk(events).find(",mode_changed,"), std::string::npos) << onDisk(events);
}

TEST_F(FlightRecorderTest, EveryNewPairIsSyncedIntoItsDirectoryAndTheTransitionsToDisk) {
  FlightRecorder recorder(
      {.directory = dir_, .file_cap_bytes = 1 << 20, .total_cap_bytes = 1 << 22});
  recorder.cycles(0, 0, {cycle(0, VehicleState::kDisarmed)});
  EXPECT_EQ(recorder.stats().directory_syncs, 1U);
  const std::uint64_t syncs = recorder.stats().syncs;
  recorder.event({.time_ns = cycle(1, VehicleState::kArmed).time_ns,
                  .kind = daemon::EventKind::kStateChanged,
                  .to = VehicleState::kArmed},
                 0);
  recorder.event(
      {.time_ns = cycle(1, VehicleState::kArmed).time_ns, .kind = daemon::EventKind::kEscFresh}, 1);
  recorder.cycles(1, 0, {cycle(1, VehicleState::kArmed)});  // a second pair
  EXPECT_EQ(recorder.stats().directory_syncs, 2U);
  EXPECT_EQ(recorder.stats().syncs, syncs + 2);  // the first pair's close, the state change
  recorder.close();
  EXPECT_EQ(recorder.stats().write_errors, 0U);
}

TEST_F(FlightRecorderTest, AWriteErrorIsReportedAtOnceNamingTheFile) {
  rlimit before{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &before), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);  // EFBIG instead of the signal
  rlimit small = before;
  small.rlim_cur = 16 << 10;  // a full disk, for this process's files
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  ::testing::internal::CaptureStderr();
  std::string said;
  {
    FlightRecorder recorder(
        {.directory = dir_, .file_cap_bytes = 1 << 20, .total_cap_bytes = 1 << 22});
    for (std::uint64_t n = 0; n < 100; ++n) {
      recorder.cycles(n, 0, {cycle(n, VehicleState::kDisarmed)});
    }
    said = ::testing::internal::GetCapturedStderr();  // before close(): at once, not at the end
    EXPECT_GT(recorder.stats().write_errors, 0U);
    setrlimit(RLIMIT_FSIZE, &before);
  }
  std::signal(SIGXFSZ, old_handler);
  EXPECT_NE(said.find("qrecover-recorder: cannot write " + (dir_ / "qrecover-000001.csv").string()),
            std::string::npos)
      << said;
  EXPECT_NE(said.find("File too large"), std::string::npos) << said;
}

TEST_F(FlightRecorderTest, AGapInTheLoopsEventNumbersIsNoted) {
  {
    FlightRecorder recorder(
        {.directory = dir_, .file_cap_bytes = 1 << 20, .total_cap_bytes = 1 << 22});
    recorder.cycles(0, 0, {cycle(0, VehicleState::kDisarmed)});
    for (const std::uint64_t seq : {0ULL, 1ULL, 4ULL}) {  // 2 and 3 lost before the recorder
      recorder.event({.time_ns = cycle(0, VehicleState::kDisarmed).time_ns,
                      .kind = daemon::EventKind::kEscFresh,
                      .seq = seq},
                     seq);
    }
    recorder.close();
    EXPECT_EQ(recorder.stats().events, 3U);
  }
  const std::string events = onDisk(dir_ / "qrecover-000001.events.csv");
  EXPECT_NE(events.find("# gap: events 2..3 missing\n4,"), std::string::npos) << events;
}

TEST_F(FlightRecorderTest, ARestartedRecorderNumbersOnAfterTheHighest) {
  for (int run = 0; run < 2; ++run) {
    FlightRecorder recorder(
        {.directory = dir_, .file_cap_bytes = 1 << 20, .total_cap_bytes = 1 << 22});
    recorder.cycles(0, 0, {cycle(0, VehicleState::kDisarmed)});
    recorder.close();
  }
  const auto pairs = recordingPairs(dir_);
  ASSERT_EQ(pairs.size(), 2U);
  EXPECT_EQ(pairs[0].first, 1U);
  EXPECT_EQ(pairs[1].first, 2U);
}

TEST(RecorderOptions, ErrorsNameTheOptionAndTheRange) {
  const ParsedOptions ok = parseRecorderOptions(
      {"--dir", "/tmp/x", "--file-cap-kib", "1024", "--total-cap-kib", "4096", "--domain", "7"});
  EXPECT_TRUE(ok.errors.empty());
  EXPECT_EQ(ok.options.limits.file_cap_bytes, 1024U * 1024U);
  EXPECT_EQ(ok.options.domain_id, 7U);

  const ParsedOptions bad = parseRecorderOptions({"--file-cap-kib", "10", "--domain", "900"});
  ASSERT_EQ(bad.errors.size(), 2U);
  EXPECT_EQ(bad.errors[0], "--file-cap-kib: '10' is not an integer in [64, 1073741824] KiB");
  EXPECT_EQ(bad.errors[1], "--domain: '900' is not an integer in [0, 232]");

  const ParsedOptions small =
      parseRecorderOptions({"--file-cap-kib", "1024", "--total-cap-kib", "512"});
  ASSERT_EQ(small.errors.size(), 1U);
  EXPECT_NE(small.errors[0].find("below the file cap"), std::string::npos);
  EXPECT_FALSE(parseRecorderOptions({"--bogus"}).errors.empty());
}

}  // namespace
}  // namespace qrecover::recorder
