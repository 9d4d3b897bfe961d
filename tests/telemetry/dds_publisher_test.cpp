// DdsPublisher in process: records in, samples out on the loopback domain, read back by plain
// Cyclone readers: batches of consecutive cycles numbered without gaps, the ring's dropped cycles
// carried in State_ and Health_, the events numbered in order and kept for a reader that joins
// late, Info_ with the configuration's hash, and the counts in Health_.
#include <dds/dds.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "telemetry/DdsPublisher.hpp"

namespace {

using qrecover::daemon::CycleRecord;
using qrecover::daemon::EventKind;
using qrecover::daemon::EventRecord;
using qrecover::daemon::Record;
using namespace qrecover::telemetry;

// A domain of its own per test process, so that parallel test runs do not see each other.
std::uint32_t testDomain() {
  return 100 + static_cast<std::uint32_t>(getpid()) % 100;
}

dds_entity_t readerOf(dds_entity_t participant, const dds_topic_descriptor_t* type,
                      const char* name, dds_qos_t* qos) {
  const dds_entity_t topic = dds_create_topic(participant, type, name, nullptr, nullptr);
  const dds_entity_t reader = dds_create_reader(participant, topic, qos, nullptr);
  dds_delete_qos(qos);
  return reader;
}

dds_qos_t* deepQos(bool reliable) {
  dds_qos_t* qos = reliable ? eventQos(1000) : stateQos();
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1000);
  return qos;
}

// Takes every sample `reader` gets within `timeout` until `enough` of them arrived.
template <class T>
std::vector<T> takeSamples(dds_entity_t reader, std::size_t enough,
                           dds_duration_t timeout = DDS_SECS(5)) {
  std::vector<T> out;
  const dds_time_t deadline = dds_time() + timeout;
  while (out.size() < enough && dds_time() < deadline) {
    void* samples[16] = {};
    dds_sample_info_t infos[16];
    const dds_return_t n = dds_take(reader, samples, infos, 16, 16);
    for (dds_return_t i = 0; i < n; ++i) {
      if (infos[i].valid_data) {
        out.push_back(*static_cast<const T*>(samples[i]));
      }
    }
    if (n > 0) {
      // The copies above are shallow: a State_'s cycles stay in the loan until read.
      dds_return_loan(reader, samples, n);
    } else {
      dds_sleepfor(DDS_MSECS(10));
    }
  }
  return out;
}

CycleRecord cycle(std::uint64_t n) {
  CycleRecord r{};
  r.cycle = n;
  r.time_ns = 1'000'000'000 + static_cast<std::int64_t>(n) * 1'000'000;
  r.command = {100, 200, 300, static_cast<std::int16_t>(n)};
  return r;
}

TEST(DdsPublisher, PublishesEveryCycleInNumberedBatchesAndEveryEventForLateReaders) {
  const auto config = std::filesystem::temp_directory_path() /
                      ("qrecover-dds-test-" + std::to_string(getpid()) + ".toml");
  std::ofstream(config) << "[dds]\nstate_batch = 10\n";
  DdsParticipant reader_side(testDomain(), "lo", DdsRole::kReader);
  ASSERT_TRUE(reader_side.ok()) << reader_side.error();
  const dds_entity_t pp = reader_side.handle();
  const dds_entity_t state_reader =
      readerOf(pp, &qrecover_msgs_msg_dds__State__desc, kStateTopic, deepQos(false));
  const dds_entity_t event_reader =
      readerOf(pp, &qrecover_msgs_msg_dds__Event__desc, kEventTopic, deepQos(true));
  ASSERT_GT(state_reader, 0);
  ASSERT_GT(event_reader, 0);

  DdsPublisherOptions options;
  options.domain_id = testDomain();
  options.interface = "lo";
  options.state_batch = 10;
  options.config_path = config.string();
  options.config_hash = configFileHash(config.string());
  std::atomic<std::uint64_t> ring_dropped{0};
  options.ring_dropped = [&] { return ring_dropped.load(); };
  options.first_deadline_ns = [] { return std::int64_t{1'001'000'000}; };
  std::string error;
  auto publisher = DdsPublisher::create(options, error);
  ASSERT_TRUE(publisher) << error;

  // Cycles 1..25 but 13 and 14, which the ring dropped together with one event.
  for (std::uint64_t n = 1; n <= 25; ++n) {
    if (n == 13 || n == 14) {
      continue;
    }
    publisher->consume(Record::of(cycle(n)));
    if (n == 5 || n == 20) {
      EventRecord e{};
      e.kind = n == 5 ? EventKind::kStateChanged : EventKind::kCollision;
      e.time_ns = cycle(n).time_ns;
      e.seq = n == 5 ? 0 : 2;  // as the loop numbered them: event 1 was the one dropped
      publisher->consume(Record::of(e));
    }
  }
  ring_dropped = 3;
  publisher->finish(DDS_SECS(1));

  const auto batches = takeSamples<StateMsg>(state_reader, 3);
  ASSERT_EQ(batches.size(), 3U);
  std::vector<std::uint64_t> cycles;
  for (std::size_t i = 0; i < batches.size(); ++i) {
    EXPECT_EQ(batches[i].batch_seq, i);
    for (std::uint32_t c = 0; c < batches[i].cycles._length; ++c) {
      cycles.push_back(batches[i].cycles._buffer[c].cycle);
    }
  }
  EXPECT_EQ(batches[0].cycles._length, 10U);
  EXPECT_EQ(batches[1].cycles._length, 10U);
  EXPECT_EQ(batches[2].cycles._length, 3U);  // the partial one, sent by finish()
  EXPECT_EQ(batches[0].ring_dropped_cycles, 0U);
  EXPECT_EQ(batches[2].ring_dropped_cycles, 2U);
  EXPECT_EQ(batches[1].cycles._buffer[2].cycle, 15U);
  EXPECT_EQ(batches[1].cycles._buffer[2].motor_command[3], 15);
  EXPECT_EQ(cycles.size(), 23U);

  const auto events = takeSamples<EventMsg>(event_reader, 2);
  ASSERT_EQ(events.size(), 2U);
  EXPECT_EQ(events[0].seq, 0U);
  EXPECT_STREQ(events[0].kind_name, "state_changed");
  EXPECT_EQ(events[1].seq, 2U);  // the loop's number: the dropped event is a gap
  EXPECT_STREQ(events[1].kind_name, "collision");

  // A reader that joins now still gets every event, the newest Health_ and the Info_.
  const dds_entity_t late_events =
      readerOf(pp, &qrecover_msgs_msg_dds__Event__desc, kEventTopic, deepQos(true));
  const dds_entity_t late_health =
      readerOf(pp, &qrecover_msgs_msg_dds__Health__desc, kHealthTopic, latchedQos());
  const dds_entity_t late_info =
      readerOf(pp, &qrecover_msgs_msg_dds__Info__desc, kInfoTopic, latchedQos());
  EXPECT_EQ(takeSamples<EventMsg>(late_events, 2).size(), 2U);
  const auto health = takeSamples<HealthMsg>(late_health, 1);
  ASSERT_EQ(health.size(), 1U);
  EXPECT_EQ(health[0].cycle, 25U);
  EXPECT_EQ(health[0].cycles_received, 23U);
  EXPECT_EQ(health[0].ring_dropped_cycles, 2U);
  EXPECT_EQ(health[0].ring_dropped_records, 3U);
  EXPECT_EQ(health[0].ring_dropped_events, 1U);
  EXPECT_EQ(health[0].events_received, 2U);
  EXPECT_EQ(health[0].state_samples_written, 3U);
  EXPECT_EQ(health[0].state_write_failures, 0U);
  std::uint64_t binned = 0;
  for (const std::uint64_t n : health[0].lateness_histogram) {
    binned += n;
  }
  EXPECT_EQ(binned, 23U);
  const auto info = takeSamples<InfoMsg>(late_info, 1);
  ASSERT_EQ(info.size(), 1U);
  EXPECT_EQ(std::string(info[0].config_hash), options.config_hash);
  EXPECT_EQ(std::string(info[0].config_hash).rfind("fnv1a64:", 0), 0U);
  EXPECT_EQ(info[0].state_batch, 10U);
  EXPECT_GT(info[0].realtime_ns, info[0].monotonic_ns);
  EXPECT_NE(std::string(info[0].software_version).find("git"), std::string::npos);
  EXPECT_EQ(publisher->counters().event_write_failures, 0U);
  std::filesystem::remove(config);
}

TEST(DdsPublisher, StateLiteIsDecimatedByTheRecordsTime) {
  DdsParticipant reader_side(testDomain(), "lo", DdsRole::kReader);
  ASSERT_TRUE(reader_side.ok()) << reader_side.error();
  const dds_entity_t lite = readerOf(reader_side.handle(), &qrecover_msgs_msg_dds__Cycle__desc,
                                     kStateLiteTopic, deepQos(false));
  DdsPublisherOptions options;
  options.domain_id = testDomain();
  options.lite_rate_hz = 50;  // every 20 ms of loop time
  std::string error;
  auto publisher = DdsPublisher::create(options, error);
  ASSERT_TRUE(publisher) << error;
  for (std::uint64_t n = 1; n <= 100; ++n) {  // 100 ms of cycles
    publisher->consume(Record::of(cycle(n)));
  }
  const auto samples = takeSamples<CycleMsg>(lite, 5);
  ASSERT_EQ(samples.size(), 5U);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(samples[i].cycle, 1 + 20 * i);
  }
  EXPECT_EQ(publisher->counters().lite_samples_written, 5U);
}

TEST(DdsPublisher, ConfigHashChangesWithTheFileAndIsEmptyWithoutOne) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("qrecover-hash-" + std::to_string(getpid()) + ".toml");
  std::ofstream(path) << "[dds]\n";
  const std::string a = configFileHash(path.string());
  std::ofstream(path) << "[dds]\n\n";
  EXPECT_NE(configFileHash(path.string()), a);
  std::filesystem::remove(path);
  EXPECT_EQ(configFileHash(path.string()), "");
  // FNV-1a 64 of no bytes is its offset basis.
  std::ofstream(path) << "";
  EXPECT_EQ(configFileHash(path.string()), "fnv1a64:cbf29ce484222325");
  std::filesystem::remove(path);
}

}  // namespace
