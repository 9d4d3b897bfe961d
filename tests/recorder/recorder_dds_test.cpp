// qrecover-recorder as a user runs it: the program, subscribed over Cyclone DDS on the loopback
// interface, while the project's real publisher (DdsPublisher, the daemon's telemetry consumer)
// publishes a run of cycles and events on a test domain: disarmed, a flight, the ground, a second
// flight. Every cycle from the first one the recorder received lands exactly once in its files,
// in order, read back with every field; every event lands; each file has the info header; a new
// file opens at each arming and at the file cap; SIGTERM ends it cleanly.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "telemetry/DdsPublisher.hpp"
#include "tests/support/CsvTable.hpp"
#include "tests/support/Subprocess.hpp"
#include "tools/recorder/FlightRecorder.hpp"
#include "tools/replay/Recording.hpp"

namespace {

using namespace std::chrono_literals;
using qrecover::daemon::CycleRecord;
using qrecover::daemon::EventKind;
using qrecover::daemon::EventRecord;
using qrecover::daemon::Record;
using qrecover::daemon::VehicleState;
using qrecover::testing::CsvTable;

std::uint32_t testDomain() {
  return 120 + static_cast<std::uint32_t>(getpid()) % 80;
}

constexpr std::uint64_t kFirstArming = 3000;
constexpr std::uint64_t kLanding = 5000;
constexpr std::uint64_t kSecondArming = 6000;
constexpr std::uint64_t kEnd = 8000;

VehicleState stateAt(std::uint64_t n) {
  return (n >= kFirstArming && n < kLanding) || n >= kSecondArming ? VehicleState::kArmed
                                                                   : VehicleState::kDisarmed;
}

CycleRecord cycle(std::uint64_t n) {
  CycleRecord r{};
  r.cycle = n;
  r.time_ns = 5'000'000'000 + static_cast<std::int64_t>(n) * 1'000'000;
  r.state = stateAt(n);
  r.imu_samples = 1 + n % 2;
  r.imu_raw[0] = {.time_offset_ns = -1000,
                  .accel = {static_cast<std::int16_t>(n % 1000), 0, -2048},
                  .gyro = {1, 2, 3}};
  r.attitude_wxyz = {0.9F, 0.1F, static_cast<float>(n) * 1e-5F, 0.0F};
  r.command = {100, 200, 300, static_cast<std::int16_t>(n % 8000)};
  r.esc[2].voltage_v = 15.25F;
  return r;
}

TEST(RecorderDds, EveryCycleAndEventLandsInFlightFilesWithTheHeader) {
  const auto base =
      std::filesystem::temp_directory_path() / ("recorder-dds-test-" + std::to_string(getpid()));
  std::filesystem::remove_all(base);
  std::filesystem::create_directories(base);
  const auto dir = base / "recordings";
  const auto config = base / "qrecoverd.toml";
  std::ofstream(config) << "[dds]\nstate_batch = 10\n";

  qrecover::testing::Subprocess recorder(
      {QRECOVER_RECORDER_PATH, "--dir", dir.string(), "--domain", std::to_string(testDomain()),
       "--interface", "lo", "--file-cap-kib", "1024", "--total-cap-kib", "1048576"},
      (base / "recorder.log").string());
  ASSERT_TRUE(recorder.waitForOutput("recording into", 10s)) << recorder.output();

  qrecover::telemetry::DdsPublisherOptions options;
  options.domain_id = testDomain();
  options.interface = "lo";
  options.state_batch = 10;
  options.config_path = config.string();
  options.config_hash = qrecover::telemetry::configFileHash(config.string());
  options.ring_dropped = [] { return std::uint64_t{0}; };
  options.first_deadline_ns = [] { return std::int64_t{5'000'000'000}; };
  std::string error;
  auto publisher = qrecover::telemetry::DdsPublisher::create(options, error);
  ASSERT_TRUE(publisher) << error;

  // The recorder's best-effort reader matches after discovery; until its first file appears the
  // cycles are a warm-up (the publisher does not even send them without a matched reader).
  std::uint64_t n = 0;
  std::uint64_t events = 0;
  const auto publish = [&](std::uint64_t upto) {
    for (; n < upto; ++n) {
      if (n == kFirstArming || n == kSecondArming || n == kLanding) {
        publisher->consume(Record::of(EventRecord{.time_ns = cycle(n).time_ns,
                                                  .kind = EventKind::kStateChanged,
                                                  .from = stateAt(n - 1),
                                                  .to = stateAt(n)}));
        ++events;
      }
      publisher->consume(Record::of(cycle(n)));
      if (n % 10 == 9) {
        std::this_thread::sleep_for(1ms);  // 10 cycles per sample at about the loop's pace
      }
    }
  };
  publisher->consume(Record::of(EventRecord{.time_ns = 1, .kind = EventKind::kImuStatusChanged}));
  ++events;
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (qrecover::recorder::recordingPairs(dir).empty() &&
         std::chrono::steady_clock::now() < deadline && n + 10 < kFirstArming) {
    publish(n + 10);
    std::this_thread::sleep_for(10ms);
  }
  const auto& counters = publisher->counters();
  ASSERT_FALSE(qrecover::recorder::recordingPairs(dir).empty())
      << recorder.output() << "state samples written " << counters.state_samples_written
      << ", unread " << counters.state_samples_unread << ", failed "
      << counters.state_write_failures << ", events written " << counters.events_written;
  publish(kEnd);
  publisher->finish(DDS_SECS(1));
  std::this_thread::sleep_for(500ms);  // the last samples to the recorder (loopback)
  recorder.signal(SIGTERM);
  const auto status = recorder.wait(10s);
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(*status, 0) << recorder.output();

  // Cycles: a contiguous run from the first received to the last published, each as sent.
  const auto pairs = qrecover::recorder::recordingPairs(dir);
  ASSERT_GE(pairs.size(), 3U) << recorder.output();  // start, two armings, file-cap parts
  qrecover::replay::Recording all;
  std::size_t files_with_header = 0;
  std::uint64_t event_lines = 0;
  std::uint64_t arming_files = 0;
  for (const auto& [number, bytes] : pairs) {
    char name[64];
    std::snprintf(name, sizeof name, "qrecover-%06llu", static_cast<unsigned long long>(number));
    EXPECT_LE(bytes, 1024U * 1024U) << name;
    std::string read_error;
    qrecover::replay::Recording part;
    ASSERT_TRUE(
        qrecover::replay::readRecordingFile(dir / (std::string(name) + ".csv"), part, read_error))
        << read_error;
    std::ostringstream header;
    for (const std::string& line : part.header) {
      header << line << "\n";
    }
    if (header.str().find("config_hash: " + options.config_hash) != std::string::npos &&
        header.str().find("clock: wall_ns = ") != std::string::npos) {
      ++files_with_header;
    }
    if (header.str().find(": arming") != std::string::npos) {
      ++arming_files;
      ASSERT_FALSE(part.cycles.empty());
      EXPECT_TRUE(part.cycles.front().cycle == kFirstArming ||
                  part.cycles.front().cycle == kSecondArming)
          << part.cycles.front().cycle;
    }
    all.cycles.insert(all.cycles.end(), part.cycles.begin(), part.cycles.end());
    event_lines += CsvTable::read((dir / (std::string(name) + ".events.csv")).string()).rows();
  }
  EXPECT_EQ(files_with_header, pairs.size()) << recorder.output();
  EXPECT_EQ(arming_files, 2U);
  ASSERT_FALSE(all.cycles.empty());
  EXPECT_EQ(all.cycles.back().cycle, kEnd - 1) << recorder.output();
  const std::uint64_t first = all.cycles.front().cycle;
  EXPECT_LT(first, kFirstArming);
  ASSERT_EQ(all.cycles.size(), kEnd - first) << recorder.output();
  for (std::size_t i = 0; i < all.cycles.size(); ++i) {
    const CycleRecord& got = all.cycles[i];
    const CycleRecord sent = cycle(first + i);
    ASSERT_EQ(got.cycle, sent.cycle);
    EXPECT_EQ(got.time_ns, sent.time_ns);
    EXPECT_EQ(got.state, sent.state);
    EXPECT_EQ(got.imu_samples, sent.imu_samples);
    EXPECT_EQ(got.imu_raw[0].accel, sent.imu_raw[0].accel);
    EXPECT_EQ(got.imu_raw[0].time_offset_ns, sent.imu_raw[0].time_offset_ns);
    EXPECT_EQ(got.attitude_wxyz, sent.attitude_wxyz);  // exact: the _f columns
    EXPECT_EQ(got.command, sent.command);
    EXPECT_EQ(got.esc[2].voltage_v, sent.esc[2].voltage_v);
  }
  // Every event, the one from before the recorder joined included (transient-local).
  EXPECT_EQ(event_lines, events) << recorder.output();
  EXPECT_NE(recorder.output().find(" 0 gaps"), std::string::npos) << recorder.output();
  std::filesystem::remove_all(base);
}

// Another local user's writer on the same topics (any process may write rt/qrecover/*), while
// the daemon flies: it publishes an Info_ of its own (another configuration's hash) and floods
// armings, and the total cap must not delete the recorded flight of the real publisher.
template <class T>
dds_entity_t fakeWriter(dds_entity_t participant, const dds_topic_descriptor_t* type,
                        const char* name, dds_qos_t* qos) {
  const dds_entity_t topic = dds_create_topic(participant, type, name, nullptr, nullptr);
  const dds_entity_t writer = dds_create_writer(participant, topic, qos, nullptr);
  dds_delete_qos(qos);
  return writer;
}

bool waitForReader(dds_entity_t writer, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  dds_publication_matched_status_t status{};
  while (std::chrono::steady_clock::now() < deadline) {
    if (dds_get_publication_matched_status(writer, &status) == DDS_RETCODE_OK &&
        status.current_count > 0) {
      return true;
    }
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

TEST(RecorderDds, AFloodFromAnotherWriterNeverEvictsTheRecordedFlight) {
  const auto base =
      std::filesystem::temp_directory_path() / ("recorder-flood-test-" + std::to_string(getpid()));
  std::filesystem::remove_all(base);
  std::filesystem::create_directories(base);
  const auto dir = base / "recordings";
  const auto config = base / "qrecoverd.toml";
  std::ofstream(config) << "[dds]\nstate_batch = 10\n";
  const std::uint32_t domain = testDomain() + 1;
  qrecover::testing::Subprocess recorder(
      {QRECOVER_RECORDER_PATH, "--dir", dir.string(), "--domain", std::to_string(domain),
       "--interface", "lo", "--file-cap-kib", "64", "--total-cap-kib", "256", "--config",
       config.string()},
      (base / "recorder.log").string());
  ASSERT_TRUE(recorder.waitForOutput("recording into", 10s)) << recorder.output();

  // The real flight: the project's publisher, disarmed, armed for 100 cycles, disarmed.
  qrecover::telemetry::DdsPublisherOptions options;
  options.domain_id = domain;
  options.interface = "lo";
  options.state_batch = 10;
  options.config_path = config.string();
  options.config_hash = qrecover::telemetry::configFileHash(config.string());
  std::string error;
  auto publisher = qrecover::telemetry::DdsPublisher::create(options, error);
  ASSERT_TRUE(publisher) << error;
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  std::uint64_t n = 0;
  for (; qrecover::recorder::recordingPairs(dir).empty() && n < 50 &&
         std::chrono::steady_clock::now() < deadline;
       ++n) {
    publisher->consume(Record::of(cycle(n)));  // stateAt(n < 3000): disarmed
    std::this_thread::sleep_for(n % 10 == 9 ? 50ms : 0ms);
  }
  ASSERT_FALSE(qrecover::recorder::recordingPairs(dir).empty()) << recorder.output();
  const std::uint64_t armed_from = n + 100;
  for (const std::uint64_t end = n + 300; n < end; ++n) {
    CycleRecord r = cycle(n);
    r.state =
        n >= armed_from && n < armed_from + 100 ? VehicleState::kArmed : VehicleState::kDisarmed;
    publisher->consume(Record::of(r));
    std::this_thread::sleep_for(n % 10 == 9 ? 2ms : 0ms);
  }
  std::this_thread::sleep_for(500ms);
  const auto real_pairs = qrecover::recorder::recordingPairs(dir);
  ASSERT_GE(real_pairs.size(), 2U) << recorder.output();  // the start and the flight

  // The flood: its own Info_, then an arming in every sample, 200 flights of 10 cycles.
  qrecover::telemetry::DdsParticipant fake(domain, "lo", qrecover::telemetry::DdsRole::kReader);
  ASSERT_TRUE(fake.ok()) << fake.error();
  const dds_entity_t info_writer = fakeWriter<qrecover::telemetry::InfoMsg>(
      fake.handle(), &qrecover_msgs_msg_dds__Info__desc, qrecover::telemetry::kInfoTopic,
      qrecover::telemetry::latchedQos());
  const dds_entity_t writer = fakeWriter<qrecover::telemetry::StateMsg>(
      fake.handle(), &qrecover_msgs_msg_dds__State__desc, qrecover::telemetry::kStateTopic,
      qrecover::telemetry::stateQos());
  ASSERT_TRUE(waitForReader(writer, 10s));
  ASSERT_TRUE(waitForReader(info_writer, 10s));
  qrecover::telemetry::InfoMsg info{};
  qrecover::telemetry::copyBounded(info.config_hash, "fnv1a64:00000000000000aa");
  info.pid = getpid();
  ASSERT_EQ(dds_write(info_writer, &info), DDS_RETCODE_OK);
  qrecover::telemetry::CycleMsg cycles[10]{};
  qrecover::telemetry::StateMsg sample{};
  sample.cycles._buffer = cycles;
  sample.cycles._maximum = 10;
  sample.cycles._length = 10;
  for (std::uint64_t s = 0; s < 200; ++s) {
    for (std::uint64_t i = 0; i < 10; ++i) {
      CycleRecord r = cycle(1'000'000 + s * 10 + i);
      r.state = i >= 5 ? VehicleState::kArmed : VehicleState::kDisarmed;
      qrecover::telemetry::toCycleMsg(r, cycles[i]);
    }
    sample.batch_seq = s;
    ASSERT_EQ(dds_write(writer, &sample), DDS_RETCODE_OK);
    std::this_thread::sleep_for(2ms);
  }
  std::this_thread::sleep_for(1s);
  publisher->finish(DDS_SECS(1));
  recorder.signal(SIGTERM);
  ASSERT_TRUE(recorder.wait(10s).has_value());

  const auto after = qrecover::recorder::recordingPairs(dir);
  for (const auto& [number, bytes] : real_pairs) {
    EXPECT_TRUE(std::any_of(after.begin(), after.end(),
                            [number = number](const auto& p) { return p.first == number; }))
        << "pair " << number << " of the real flight was deleted; " << after.size()
        << " pairs now, the first " << (after.empty() ? 0 : after.front().first) << "\n"
        << recorder.output();
  }
  EXPECT_NE(recorder.output().find("not recording the samples of participant"), std::string::npos)
      << recorder.output();
  EXPECT_NE(recorder.output().find(" samples of 1 other writers not recorded"), std::string::npos)
      << recorder.output();
  std::filesystem::remove_all(base);
}

}  // namespace
