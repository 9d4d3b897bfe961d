// qrecover-recorder: qrecoverd's onboard recorder. A plain Cyclone DDS subscriber of
// rt/qrecover/state, event and info (docs/TELEMETRY.md QoS) that writes every cycle and every
// event into flight files (FlightRecorder: a pair per flight and part, size-capped, the
// directory capped, its durability). Only the daemon's samples are recorded (WriterTrust: the
// participant of the Info_ with the expected configuration hash and a live pid); every other
// writer's are dropped, counted and said once per writer. SIGTERM or SIGINT: the held events
// written, the files synced and closed, exit 0 (1 if a write failed).
#include <dds/dds.h>
#include <signal.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "telemetry/DdsDomain.hpp"
#include "telemetry/DdsPublisher.hpp"
#include "telemetry/RecordMapping.hpp"
#include "tools/recorder/FlightRecorder.hpp"
#include "tools/recorder/RecorderOptions.hpp"
#include "tools/recorder/WriterTrust.hpp"

namespace {

using qrecover::telemetry::CycleMsg;
using qrecover::telemetry::EventMsg;
using qrecover::telemetry::InfoMsg;
using qrecover::telemetry::StateMsg;

volatile sig_atomic_t g_stop = 0;
void onSignal(int /*signal*/) {
  g_stop = 1;
}

std::int64_t monotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

dds_entity_t makeReader(dds_entity_t participant, const dds_topic_descriptor_t* type,
                        const char* name, dds_qos_t* qos) {
  const dds_entity_t topic = dds_create_topic(participant, type, name, nullptr, nullptr);
  const dds_entity_t reader =
      topic < 0 ? topic : dds_create_reader(participant, topic, qos, nullptr);
  dds_delete_qos(qos);
  if (reader < 0) {
    std::fprintf(stderr, "qrecover-recorder: reader %s: %s\n", name, dds_strretcode(reader));
  }
  return reader;
}

// Takes everything `reader` holds and hands each valid sample and its writer to `on`.
template <class T, class F>
void takeAll(dds_entity_t reader, F&& on) {
  constexpr std::size_t kMax = 64;
  void* samples[kMax] = {};
  dds_sample_info_t infos[kMax];
  for (;;) {
    samples[0] = nullptr;
    const dds_return_t n = dds_take(reader, samples, infos, kMax, kMax);
    if (n <= 0) {
      return;
    }
    for (dds_return_t i = 0; i < n; ++i) {
      if (infos[i].valid_data) {
        on(*static_cast<const T*>(samples[i]), infos[i].publication_handle);
      }
    }
    dds_return_loan(reader, samples, n);
  }
}

// The participant of a matched writer, by its instance handle on `reader`; empty once the writer
// is not matched any more.
std::optional<qrecover::recorder::ParticipantGuid> participantOf(dds_entity_t reader,
                                                                 dds_instance_handle_t writer) {
  dds_builtintopic_endpoint_t* endpoint = dds_get_matched_publication_data(reader, writer);
  if (endpoint == nullptr) {
    return std::nullopt;
  }
  qrecover::recorder::ParticipantGuid guid{};
  std::copy(std::begin(endpoint->participant_key.v), std::end(endpoint->participant_key.v),
            guid.begin());
  dds_builtintopic_free_endpoint(endpoint);
  return guid;
}

bool processAlive(int pid) {
  return ::kill(pid, 0) == 0 || errno == EPERM;  // EPERM: alive, another user's
}

// Events of a writer whose Info_ has not come yet (the topics arrive independently): held for
// at most kHoldNs, then dropped if it never proved to be the daemon.
struct HeldEvent {
  qrecover::recorder::ParticipantGuid writer;
  qrecover::daemon::EventRecord event;
  std::uint64_t seq;
  std::int64_t since_ns;
};
constexpr std::int64_t kHoldNs = 2'000'000'000;
constexpr std::size_t kHoldMax = 4096;

std::vector<std::string> infoLines(const InfoMsg& info) {
  std::vector<std::string> lines;
  char line[512];
  lines.push_back(std::string("software_version: ") + info.software_version);
  lines.push_back(std::string("config_hash: ") + info.config_hash + " (" + info.config_path + ")");
  lines.push_back(std::string("guard_table_hash: ") + info.guard_table_hash);
  std::snprintf(line, sizeof line, "loop_rate_hz: %d, state_batch: %u, daemon pid: %d",
                info.loop_rate_hz, info.state_batch, info.pid);
  lines.emplace_back(line);
  std::snprintf(line, sizeof line,
                "clock: wall_ns = %" PRId64 " + (time_ns - %" PRId64 "), within %" PRId64 " ns",
                info.realtime_ns, info.monotonic_ns, info.mapping_uncertainty_ns);
  lines.emplace_back(line);
  return lines;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace qrecover;
  const recorder::ParsedOptions parsed =
      recorder::parseRecorderOptions(std::vector<std::string>(argv + 1, argv + argc));
  if (parsed.options.help) {
    std::fputs(recorder::kRecorderUsage, stdout);
    return 0;
  }
  if (!parsed.errors.empty()) {
    for (const std::string& error : parsed.errors) {
      std::fprintf(stderr, "qrecover-recorder: %s\n", error.c_str());
    }
    std::fputs(recorder::kRecorderUsage, stderr);
    return 2;
  }
  const recorder::RecorderOptions& options = parsed.options;
  struct sigaction action {};
  action.sa_handler = onSignal;
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);

  telemetry::DdsParticipant participant(options.domain_id, options.interface,
                                        telemetry::DdsRole::kReader);
  if (!participant.ok()) {
    std::fprintf(stderr, "qrecover-recorder: %s\n", participant.error().c_str());
    return 1;
  }
  const dds_entity_t pp = participant.handle();
  // A deep state history: the recorder takes every 100 ms at most (keep last 1 would lose).
  dds_qos_t* state_qos = telemetry::stateQos();
  dds_qset_history(state_qos, DDS_HISTORY_KEEP_LAST, 1000);
  const dds_entity_t state =
      makeReader(pp, &qrecover_msgs_msg_dds__State__desc, telemetry::kStateTopic, state_qos);
  const dds_entity_t event = makeReader(pp, &qrecover_msgs_msg_dds__Event__desc,
                                        telemetry::kEventTopic, telemetry::eventQos(65536));
  const dds_entity_t info = makeReader(pp, &qrecover_msgs_msg_dds__Info__desc,
                                       telemetry::kInfoTopic, telemetry::latchedQos());
  if (state < 0 || event < 0 || info < 0) {
    return 1;
  }
  const dds_entity_t waitset = dds_create_waitset(pp);
  for (const dds_entity_t reader : {state, event, info}) {
    dds_set_status_mask(reader, DDS_DATA_AVAILABLE_STATUS);
    dds_waitset_attach(waitset, reader, reader);
  }
  if (!options.config_path.empty() && telemetry::configFileHash(options.config_path).empty()) {
    std::fprintf(stderr,
                 "qrecover-recorder: cannot read %s: the first live daemon's Info_ is taken, "
                 "whatever its configuration\n",
                 options.config_path.c_str());
  }
  recorder::FlightRecorder files(options.limits);
  recorder::WriterTrust trust({.expected_config_hash =
                                   [&options] {
                                     return options.config_path.empty()
                                                ? std::string()
                                                : telemetry::configFileHash(options.config_path);
                                   },
                               .alive = processAlive});
  std::printf("qrecover-recorder: recording into %s\n", options.limits.directory.c_str());
  std::fflush(stdout);

  dds_instance_handle_t daemon_info_writer = 0;
  const auto drop = [&](const recorder::ParticipantGuid& writer, const char* why) {
    if (trust.dropped(writer)) {
      std::fprintf(stderr, "qrecover-recorder: not recording the samples of participant %s (%s)\n",
                   recorder::toHex(writer).c_str(), why);
    }
  };
  const auto onInfo = [&](const InfoMsg& i, dds_instance_handle_t writer) {
    const auto from = participantOf(info, writer);
    if (!from) {
      return;
    }
    const bool was_daemon = trust.isDaemon(*from);
    if (!trust.onInfo(*from, i.config_hash, i.pid)) {
      drop(*from,
           "its Info_ is not the daemon's: another config hash, a dead pid, or a "
           "daemon already recorded");
      return;
    }
    if (!was_daemon) {
      std::fprintf(stderr, "qrecover-recorder: recording participant %s: pid %d, config %s\n",
                   recorder::toHex(*from).c_str(), i.pid, i.config_hash);
    }
    daemon_info_writer = writer;
    files.setInfo(infoLines(i));
  };
  std::deque<HeldEvent> held;
  const auto onEvent = [&](const EventMsg& e, dds_instance_handle_t writer) {
    const auto from = participantOf(event, writer);
    if (!from) {
      return;
    }
    if (trust.isDaemon(*from)) {
      files.event(telemetry::toEventRecord(e), e.seq);
    } else if (trust.refused(*from) || held.size() >= kHoldMax) {
      drop(*from, "not the daemon");
    } else {
      held.push_back({*from, telemetry::toEventRecord(e), e.seq, monotonicNs()});
    }
  };
  const auto releaseHeld = [&](std::int64_t now_ns) {
    while (!held.empty()) {
      const HeldEvent& h = held.front();
      if (trust.isDaemon(h.writer)) {
        files.event(h.event, h.seq);
      } else if (trust.refused(h.writer) || now_ns - h.since_ns > kHoldNs) {
        drop(h.writer, "no Info_ of the daemon from it");
      } else {
        break;  // in order: the rest waits with it
      }
      held.pop_front();
    }
  };

  std::vector<daemon::CycleRecord> batch;
  std::int64_t last_sync_ns = monotonicNs();
  std::int64_t last_state_ns = last_sync_ns;
  while (g_stop == 0) {
    dds_waitset_wait(waitset, nullptr, 0, DDS_MSECS(100));
    if (trust.hasDaemon() && !participantOf(info, daemon_info_writer)) {
      trust.daemonGone();  // its Info_ writer is gone: the next daemon run may come
    }
    takeAll<InfoMsg>(info, onInfo);
    releaseHeld(monotonicNs());
    takeAll<EventMsg>(event, onEvent);
    bool got_state = false;
    takeAll<StateMsg>(state, [&](const StateMsg& s, dds_instance_handle_t writer) {
      const auto from = participantOf(state, writer);
      if (!from || !trust.isDaemon(*from)) {
        if (from) {
          drop(*from, "not the daemon");
        }
        return;
      }
      batch.clear();
      for (std::uint32_t i = 0; i < s.cycles._length; ++i) {
        batch.push_back(telemetry::toCycleRecord(s.cycles._buffer[i]));
      }
      files.cycles(s.batch_seq, s.ring_dropped_cycles, batch);
      got_state = true;
    });
    const std::int64_t now = monotonicNs();
    if (got_state) {
      last_state_ns = now;
    } else if (now - last_state_ns > 500'000'000) {
      files.flushEvents();  // no cycles to wait for: the daemon stopped or is not there
    }
    if (now - last_sync_ns >= 1'000'000'000) {
      files.sync();
      last_sync_ns = now;
    }
  }
  // Whatever arrived before the signal.
  takeAll<EventMsg>(event, onEvent);
  releaseHeld(monotonicNs());
  files.close();
  const recorder::RecorderStats& stats = files.stats();
  std::printf("qrecover-recorder: %" PRIu64 " cycles, %" PRIu64 " events, %" PRIu64
              " gaps (%" PRIu64 " cycles), %" PRIu64 " files, %" PRIu64 " deleted, %" PRIu64
              " write errors, %" PRIu64 " samples of %zu other writers not recorded, %" PRIu64
              " of the daemon's before its Info_\n",
              stats.cycles, stats.events, stats.gaps, stats.missing_cycles, stats.files_opened,
              stats.files_deleted, stats.write_errors, trust.droppedSamples(),
              trust.droppedWriters(), trust.droppedBeforeInfo());
  dds_delete(waitset);
  return stats.write_errors == 0 ? 0 : 1;
}
