// qrecover-recorder: qrecoverd's onboard recorder. A plain Cyclone DDS subscriber of
// rt/qrecover/state, event and info (docs/TELEMETRY.md QoS) that writes every cycle and every
// event into flight files (FlightRecorder: a pair per flight and part, size-capped, the
// directory capped). fflush after every State_ sample, fsync once a second, at every new file
// and at the end; SIGTERM or SIGINT: the held events written, the files synced and closed, exit 0.
#include <dds/dds.h>
#include <signal.h>
#include <time.h>

#include <cinttypes>
#include <cstdio>
#include <string>
#include <vector>

#include "telemetry/DdsDomain.hpp"
#include "telemetry/RecordMapping.hpp"
#include "tools/recorder/FlightRecorder.hpp"
#include "tools/recorder/RecorderOptions.hpp"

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

// Takes everything `reader` holds and hands each valid sample to `on`.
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
        on(*static_cast<const T*>(samples[i]));
      }
    }
    dds_return_loan(reader, samples, n);
  }
}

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
  recorder::FlightRecorder files(options.limits);
  std::printf("qrecover-recorder: recording into %s\n", options.limits.directory.c_str());
  std::fflush(stdout);

  std::vector<daemon::CycleRecord> batch;
  std::int64_t last_sync_ns = monotonicNs();
  std::int64_t last_state_ns = last_sync_ns;
  while (g_stop == 0) {
    dds_waitset_wait(waitset, nullptr, 0, DDS_MSECS(100));
    takeAll<InfoMsg>(info, [&](const InfoMsg& i) { files.setInfo(infoLines(i)); });
    takeAll<EventMsg>(event,
                      [&](const EventMsg& e) { files.event(telemetry::toEventRecord(e), e.seq); });
    bool got_state = false;
    takeAll<StateMsg>(state, [&](const StateMsg& s) {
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
  takeAll<EventMsg>(event,
                    [&](const EventMsg& e) { files.event(telemetry::toEventRecord(e), e.seq); });
  files.close();
  const recorder::RecorderStats& stats = files.stats();
  std::printf("qrecover-recorder: %" PRIu64 " cycles, %" PRIu64 " events, %" PRIu64
              " gaps (%" PRIu64 " cycles), %" PRIu64 " files, %" PRIu64 " deleted, %" PRIu64
              " write errors\n",
              stats.cycles, stats.events, stats.gaps, stats.missing_cycles, stats.files_opened,
              stats.files_deleted, stats.write_errors);
  dds_delete(waitset);
  return stats.write_errors == 0 ? 0 : 1;
}
