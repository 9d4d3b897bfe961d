#include "telemetry/DdsPublisher.hpp"

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include "telemetry/BuildInfo.hpp"

namespace qrecover::telemetry {
namespace {

std::int64_t nowNs(clockid_t clock) {
  timespec t{};
  clock_gettime(clock, &t);
  return std::int64_t{t.tv_sec} * 1'000'000'000 + t.tv_nsec;
}

// The monotonic-to-wall mapping: the realtime clock read between two monotonic reads, the
// tightest of a few tries.
void mapClocks(InfoMsg& info) {
  std::int64_t best = -1;
  for (int attempt = 0; attempt < 8; ++attempt) {
    const std::int64_t before = nowNs(CLOCK_MONOTONIC);
    const std::int64_t wall = nowNs(CLOCK_REALTIME);
    const std::int64_t after = nowNs(CLOCK_MONOTONIC);
    if (best < 0 || after - before < best) {
      best = after - before;
      info.monotonic_ns = before + (after - before) / 2;
      info.realtime_ns = wall;
      info.mapping_uncertainty_ns = (after - before) / 2 + 1;
    }
  }
}

// A writer of `topic_name` on `participant` with `qos` (which it deletes); negative on failure.
dds_entity_t makeWriter(dds_entity_t participant, const dds_topic_descriptor_t& descriptor,
                        const char* topic_name, dds_qos_t* qos, std::string& error) {
  const dds_entity_t topic = dds_create_topic(participant, &descriptor, topic_name, qos, nullptr);
  dds_entity_t writer = topic;
  if (topic > 0) {
    writer = dds_create_writer(participant, topic, qos, nullptr);
  }
  dds_delete_qos(qos);
  if (writer < 0) {
    error = std::string("cannot create the DDS writer of ") + topic_name + ": " +
            dds_strretcode(writer);
  }
  return writer;
}

// The next time a periodic sample is due: one interval on from the last due time, or from now if
// the loop stalled past it (never a burst) or nothing was due yet.
std::int64_t nextDue(std::int64_t due_ns, std::int64_t interval_ns, std::int64_t now_ns) {
  return due_ns == 0 || due_ns + interval_ns <= now_ns ? now_ns + interval_ns
                                                       : due_ns + interval_ns;
}

std::uint32_t matchedReaders(dds_entity_t writer) {
  dds_publication_matched_status_t status{};
  return dds_get_publication_matched_status(writer, &status) == DDS_RETCODE_OK
             ? status.current_count
             : 0;
}

}  // namespace

DdsPublisherOptions ddsPublisherOptionsFrom(const config::Config& config) {
  DdsPublisherOptions options;
  options.domain_id = static_cast<std::uint32_t>(config.dds.domain_id);
  options.interface = config.dds.interface;
  options.state_batch = static_cast<std::uint32_t>(config.dds.state_batch);
  options.lite_rate_hz = config.dds.lite_rate_hz;
  options.health_rate_hz = config.dds.health_rate_hz;
  options.event_history = config.dds.event_history;
  options.loop_rate_hz = config.loop.rate_hz;
  return options;
}

std::string configFileHash(const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) {
    return {};
  }
  std::uint64_t hash = 0xcbf29ce484222325ULL;  // FNV-1a, 64 bits
  unsigned char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, file)) > 0) {
    for (std::size_t i = 0; i < n; ++i) {
      hash ^= buffer[i];
      hash *= 0x100000001b3ULL;
    }
  }
  std::fclose(file);
  char text[32];
  std::snprintf(text, sizeof text, "fnv1a64:%016llx", static_cast<unsigned long long>(hash));
  return text;
}

DdsPublisher::DdsPublisher(const DdsPublisherOptions& options)
    : options_(options),
      loop_health_(1'000'000'000LL / options.loop_rate_hz),
      lite_interval_ns_(1'000'000'000LL / options.lite_rate_hz),
      health_interval_ns_(1'000'000'000LL / options.health_rate_hz) {
  options_.state_batch = std::clamp<std::uint32_t>(options_.state_batch, 1, kStateBatchMax);
  state_.cycles._buffer = batch_;
  state_.cycles._maximum = options_.state_batch;
  state_.cycles._length = 0;
  state_.cycles._release = false;
}

std::unique_ptr<DdsPublisher> DdsPublisher::create(const DdsPublisherOptions& options,
                                                   std::string& error) {
  std::unique_ptr<DdsPublisher> publisher(new DdsPublisher(options));
  if (!publisher->open(error)) {
    return nullptr;
  }
  publisher->publishInfo();
  return publisher;
}

bool DdsPublisher::open(std::string& error) {
  participant_ =
      std::make_unique<DdsParticipant>(options_.domain_id, options_.interface, DdsRole::kPublisher);
  if (!participant_->ok()) {
    error = participant_->error();
    return false;
  }
  const dds_entity_t pp = participant_->handle();
  state_writer_ =
      makeWriter(pp, qrecover_msgs_msg_dds__State__desc, kStateTopic, stateQos(), error);
  lite_writer_ =
      makeWriter(pp, qrecover_msgs_msg_dds__Cycle__desc, kStateLiteTopic, stateQos(), error);
  event_writer_ = makeWriter(pp, qrecover_msgs_msg_dds__Event__desc, kEventTopic,
                             eventQos(options_.event_history), error);
  health_writer_ =
      makeWriter(pp, qrecover_msgs_msg_dds__Health__desc, kHealthTopic, latchedQos(), error);
  info_writer_ = makeWriter(pp, qrecover_msgs_msg_dds__Info__desc, kInfoTopic, latchedQos(), error);
  return state_writer_ > 0 && lite_writer_ > 0 && event_writer_ > 0 && health_writer_ > 0 &&
         info_writer_ > 0;
}

DdsPublisher::~DdsPublisher() = default;  // the participant deletes its writers

void DdsPublisher::publishInfo() {
  InfoMsg info{};
  copyBounded(info.software_version, kSoftwareVersion);
  copyBounded(info.config_hash, options_.config_hash.c_str());
  copyBounded(info.config_path, options_.config_path.c_str());
  copyBounded(info.guard_table_hash, options_.guard_table_hash.c_str());
  info.loop_rate_hz = options_.loop_rate_hz;
  info.state_batch = options_.state_batch;
  info.pid = static_cast<std::int32_t>(getpid());
  mapClocks(info);
  // Info_ is written once; a failure leaves it to the log (the publisher goes on).
  if (dds_write(info_writer_, &info) != DDS_RETCODE_OK) {
    std::fprintf(stderr, "qrecoverd: DDS: cannot write rt/qrecover/info\n");
  }
}

std::uint64_t DdsPublisher::ringDropped() const {
  return options_.ring_dropped ? options_.ring_dropped() : 0;
}

void DdsPublisher::consume(const daemon::Record& record) {
  if (record.kind == daemon::Record::Kind::kCycle) {
    onCycle(record.cycle);
  } else {
    onEvent(record.event);
  }
}

void DdsPublisher::onCycle(const daemon::CycleRecord& record) {
  ++counters_.cycles_received;
  if (counters_.cycles_received > 1 && record.cycle > last_cycle_ + 1) {
    counters_.ring_dropped_cycles += record.cycle - last_cycle_ - 1;
  }
  last_cycle_ = record.cycle;
  if (first_deadline_ns_ == 0 && options_.first_deadline_ns) {
    first_deadline_ns_ = options_.first_deadline_ns();
  }
  loop_health_.onCycle(record, first_deadline_ns_);

  if (state_.cycles._length == 0) {
    state_.ring_dropped_cycles = counters_.ring_dropped_cycles;
  }
  toCycleMsg(record, batch_[state_.cycles._length]);
  if (++state_.cycles._length == options_.state_batch) {
    writeState();
  }

  if (record.time_ns >= lite_due_ns_) {
    toCycleMsg(record, lite_);
    if (matchedReaders(lite_writer_) == 0) {
      // nobody to send it to (see writeState)
    } else if (dds_write(lite_writer_, &lite_) == DDS_RETCODE_OK) {
      ++counters_.lite_samples_written;
    } else {
      ++counters_.lite_write_failures;
    }
    lite_due_ns_ = nextDue(lite_due_ns_, lite_interval_ns_, record.time_ns);
  }
  if (health_due_ns_ == 0) {
    health_due_ns_ = record.time_ns + health_interval_ns_;
  } else if (record.time_ns >= health_due_ns_) {
    writeHealth();
    health_due_ns_ = nextDue(health_due_ns_, health_interval_ns_, record.time_ns);
  }
}

void DdsPublisher::onEvent(const daemon::EventRecord& record) {
  toEventMsg(record, event_);
  ++counters_.events_received;
  if (dds_write(event_writer_, &event_) == DDS_RETCODE_OK) {
    ++counters_.events_written;
  } else {
    ++counters_.event_write_failures;
  }
}

void DdsPublisher::writeState() {
  state_.batch_seq = batch_seq_++;
  // A best-effort, volatile sample nobody reads is gone anyway: not serialising it keeps an
  // unwatched daemon's telemetry thread (and the CPU the loop shares it with) nearly idle.
  if (matchedReaders(state_writer_) == 0) {
    ++counters_.state_samples_unread;
  } else if (dds_write(state_writer_, &state_) == DDS_RETCODE_OK) {
    ++counters_.state_samples_written;
  } else {
    ++counters_.state_write_failures;
    counters_.state_cycles_unsent += state_.cycles._length;
  }
  state_.cycles._length = 0;
}

void DdsPublisher::writeHealth() {
  loop_health_.fillAndRestartWindow(health_);
  const std::uint64_t ring = ringDropped();
  health_.ring_dropped_records = ring;
  health_.ring_dropped_cycles = counters_.ring_dropped_cycles;
  // Drops not seen as a gap yet (the cycles just before the next record) count as events until
  // that record arrives.
  health_.ring_dropped_events =
      ring > counters_.ring_dropped_cycles ? ring - counters_.ring_dropped_cycles : 0;
  health_.cycles_received = counters_.cycles_received;
  health_.events_received = counters_.events_received;
  health_.state_samples_written = counters_.state_samples_written;
  health_.state_write_failures = counters_.state_write_failures;
  health_.state_cycles_unsent = counters_.state_cycles_unsent;
  health_.lite_write_failures = counters_.lite_write_failures;
  health_.event_write_failures = counters_.event_write_failures;
  health_.health_write_failures = counters_.health_write_failures;
  health_.state_readers = matchedReaders(state_writer_);
  health_.event_readers = matchedReaders(event_writer_);
  health_.start_failures = options_.start_failures;
  health_.start_delay_ns = options_.start_delay_ns;
  if (dds_write(health_writer_, &health_) == DDS_RETCODE_OK) {
    ++counters_.health_samples_written;
  } else {
    ++counters_.health_write_failures;
  }
}

void DdsPublisher::finish(std::int64_t ack_timeout_ns) {
  if (state_.cycles._length > 0) {
    writeState();
  }
  writeHealth();
  dds_wait_for_acks(event_writer_, ack_timeout_ns);
  dds_wait_for_acks(health_writer_, ack_timeout_ns);
}

}  // namespace qrecover::telemetry
