// telemetry_listener: a plain Cyclone DDS subscriber of qrecoverd's topics for the telemetry
// tests, written against the generated C types and the documented topic names and QoS
// (docs/TELEMETRY.md) only, none of the daemon's publisher code.
//
//   telemetry_listener --domain N --interface IF --out DIR
//
// Prints "listening" once its readers exist and one line per event as it arrives
// ("event SEQ KIND"); on SIGTERM or SIGINT writes DIR/state.csv (batch_seq,ring_dropped_cycles,
// cycle for every cycle received), DIR/events.csv, DIR/health.txt (the newest Health_),
// DIR/info.txt and DIR/summary.txt (sample counts and the readers' SAMPLE_LOST counts).
#include <dds/dds.h>
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "qrecover_msgs.h"

namespace {

volatile sig_atomic_t g_stop = 0;
void onSignal(int) {
  g_stop = 1;
}

struct Options {
  unsigned domain = 0;
  std::string interface = "lo";
  std::string out = ".";
};

dds_entity_t reader(dds_entity_t participant, const dds_topic_descriptor_t* type, const char* name,
                    bool reliable, int depth) {
  dds_qos_t* qos = dds_create_qos();
  if (reliable) {
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  } else {
    dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  }
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, depth);
  const dds_entity_t topic = dds_create_topic(participant, type, name, nullptr, nullptr);
  const dds_entity_t r = dds_create_reader(participant, topic, qos, nullptr);
  dds_delete_qos(qos);
  if (r < 0) {
    std::fprintf(stderr, "telemetry_listener: reader %s: %s\n", name, dds_strretcode(r));
    std::exit(1);
  }
  return r;
}

std::uint64_t samplesLost(dds_entity_t r) {
  dds_sample_lost_status_t status{};
  dds_get_sample_lost_status(r, &status);
  return status.total_count;
}

// Takes everything `r` holds (loaned) and hands each valid sample to `on`.
template <class T, class F>
void takeAll(dds_entity_t r, F&& on) {
  constexpr std::size_t kMax = 64;
  void* samples[kMax] = {};
  dds_sample_info_t infos[kMax];
  for (;;) {
    samples[0] = nullptr;
    const dds_return_t n = dds_take(r, samples, infos, kMax, kMax);
    if (n <= 0) {
      return;
    }
    for (dds_return_t i = 0; i < n; ++i) {
      if (infos[i].valid_data) {
        on(*static_cast<const T*>(samples[i]));
      }
    }
    dds_return_loan(r, samples, n);
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--domain") {
      options.domain = static_cast<unsigned>(std::strtoul(argv[i + 1], nullptr, 10));
    } else if (key == "--interface") {
      options.interface = argv[i + 1];
    } else if (key == "--out") {
      options.out = argv[i + 1];
    }
  }
  signal(SIGTERM, onSignal);
  signal(SIGINT, onSignal);
  if (!options.interface.empty()) {
    // A reader as docs/TELEMETRY.md configures one on lo: any port of its own, discovery by
    // unicast to the daemon's (410 + 2 domain). Written out here, not taken from the project.
    const std::string loopback_discovery =
        "<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>none"
        "</ParticipantIndex><MaxAutoParticipantIndex>0</MaxAutoParticipantIndex><Peers><Peer "
        "address=\"127.0.0.1\"/></Peers><SPDPInterval>1s</SPDPInterval><Ports><Base>410</Base>"
        "<DomainGain>2</DomainGain><ParticipantGain>2</ParticipantGain><UnicastMetaOffset>0"
        "</UnicastMetaOffset><UnicastDataOffset>1</UnicastDataOffset></Ports></Discovery>";
    const std::string xml =
        "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"" +
        options.interface + "\"/></Interfaces>" +
        (options.interface == "lo" ? loopback_discovery : std::string("</General>")) +
        "</Domain></CycloneDDS>";
    if (dds_create_domain(options.domain, xml.c_str()) < 0) {
      std::fprintf(stderr, "telemetry_listener: cannot create the domain\n");
      return 1;
    }
  }
  const dds_entity_t pp = dds_create_participant(options.domain, nullptr, nullptr);
  if (pp < 0) {
    std::fprintf(stderr, "telemetry_listener: participant: %s\n", dds_strretcode(pp));
    return 1;
  }
  const dds_entity_t state =
      reader(pp, &qrecover_msgs_msg_dds__State__desc, "rt/qrecover/state", false, 10000);
  const dds_entity_t lite =
      reader(pp, &qrecover_msgs_msg_dds__Cycle__desc, "rt/qrecover/state_lite", false, 1000);
  const dds_entity_t event =
      reader(pp, &qrecover_msgs_msg_dds__Event__desc, "rt/qrecover/event", true, 65536);
  const dds_entity_t health =
      reader(pp, &qrecover_msgs_msg_dds__Health__desc, "rt/qrecover/health", true, 1);
  const dds_entity_t info =
      reader(pp, &qrecover_msgs_msg_dds__Info__desc, "rt/qrecover/info", true, 1);
  const dds_entity_t waitset = dds_create_waitset(pp);
  for (const dds_entity_t r : {state, lite, event, health, info}) {
    dds_set_status_mask(r, DDS_DATA_AVAILABLE_STATUS);
    dds_waitset_attach(waitset, r, r);
  }
  std::printf("listening\n");
  std::fflush(stdout);

  std::string state_csv = "batch_seq,ring_dropped_cycles,cycle\n";
  std::string events_csv =
      "seq,time_ns,kind,kind_name,reason_name,state_from,state_to,mode_from,mode_to,"
      "mode_cause_name,motor,request_id,value\n";
  std::uint64_t state_samples = 0;
  std::uint64_t lite_samples = 0;
  std::uint64_t health_samples = 0;
  qrecover_msgs_msg_dds__Health_ last_health{};
  qrecover_msgs_msg_dds__Info_ last_info{};
  bool have_info = false;
  char line[512];
  while (g_stop == 0) {
    dds_waitset_wait(waitset, nullptr, 0, DDS_MSECS(100));
    takeAll<qrecover_msgs_msg_dds__State_>(state, [&](const qrecover_msgs_msg_dds__State_& s) {
      ++state_samples;
      for (std::uint32_t i = 0; i < s.cycles._length; ++i) {
        std::snprintf(line, sizeof line, "%llu,%llu,%llu\n",
                      static_cast<unsigned long long>(s.batch_seq),
                      static_cast<unsigned long long>(s.ring_dropped_cycles),
                      static_cast<unsigned long long>(s.cycles._buffer[i].cycle));
        state_csv += line;
      }
    });
    takeAll<qrecover_msgs_msg_dds__Cycle_>(
        lite, [&](const qrecover_msgs_msg_dds__Cycle_&) { ++lite_samples; });
    takeAll<qrecover_msgs_msg_dds__Event_>(event, [&](const qrecover_msgs_msg_dds__Event_& e) {
      std::snprintf(line, sizeof line, "%llu,%lld,%u,%s,%s,%u,%u,%u,%u,%s,%u,%u,%llu\n",
                    static_cast<unsigned long long>(e.seq), static_cast<long long>(e.time_ns),
                    unsigned{e.kind}, e.kind_name, e.reason_name, unsigned{e.state_from},
                    unsigned{e.state_to}, unsigned{e.mode_from}, unsigned{e.mode_to},
                    e.mode_cause_name, unsigned{e.motor}, unsigned{e.request_id},
                    static_cast<unsigned long long>(e.value));
      events_csv += line;
      std::printf("event %llu %s\n", static_cast<unsigned long long>(e.seq), e.kind_name);
      std::fflush(stdout);
    });
    takeAll<qrecover_msgs_msg_dds__Health_>(health, [&](const qrecover_msgs_msg_dds__Health_& h) {
      ++health_samples;
      last_health = h;
    });
    takeAll<qrecover_msgs_msg_dds__Info_>(info, [&](const qrecover_msgs_msg_dds__Info_& i) {
      if (!have_info) {
        std::printf("info %s\n", i.software_version);
        std::fflush(stdout);
      }
      last_info = i;
      have_info = true;
    });
  }

  const auto write = [&](const char* name, const std::string& text) {
    const std::string path = options.out + "/" + name;
    if (std::FILE* f = std::fopen(path.c_str(), "w")) {
      std::fputs(text.c_str(), f);
      std::fclose(f);
    }
  };
  write("state.csv", state_csv);
  write("events.csv", events_csv);
  const qrecover_msgs_msg_dds__Health_& h = last_health;
  std::string health_text;
  const auto field = [&](const char* key, unsigned long long value) {
    std::snprintf(line, sizeof line, "%s=%llu\n", key, value);
    health_text += line;
  };
  field("cycle", h.cycle);
  field("window_cycles", h.window_cycles);
  field("period_mean_ns", static_cast<unsigned long long>(h.period_mean_ns));
  field("lateness_max_ns_run", static_cast<unsigned long long>(h.lateness_max_ns_run));
  field("lateness_p99_ns", static_cast<unsigned long long>(h.lateness_p99_ns));
  unsigned long long histogram_total = 0;
  for (const std::uint64_t n : h.lateness_histogram) {
    histogram_total += n;
  }
  field("lateness_histogram_total", histogram_total);
  field("late_wakeups", h.late_wakeups);
  field("missed_periods", h.missed_periods);
  field("ring_dropped_records", h.ring_dropped_records);
  field("ring_dropped_cycles", h.ring_dropped_cycles);
  field("ring_dropped_events", h.ring_dropped_events);
  field("cycles_received", h.cycles_received);
  field("events_received", h.events_received);
  field("state_samples_written", h.state_samples_written);
  field("state_write_failures", h.state_write_failures);
  field("state_cycles_unsent", h.state_cycles_unsent);
  field("event_write_failures", h.event_write_failures);
  field("imu_samples_total", h.imu_samples_total);
  write("health.txt", health_text);
  std::string info_text;
  if (have_info) {
    info_text = std::string("software_version=") + last_info.software_version +
                "\nconfig_hash=" + last_info.config_hash +
                "\nconfig_path=" + last_info.config_path + "\n";
    std::snprintf(line, sizeof line, "state_batch=%u\nmonotonic_ns=%lld\nrealtime_ns=%lld\n",
                  last_info.state_batch, static_cast<long long>(last_info.monotonic_ns),
                  static_cast<long long>(last_info.realtime_ns));
    info_text += line;
  }
  write("info.txt", info_text);
  std::snprintf(line, sizeof line,
                "state_samples=%llu\nstate_lost=%llu\nlite_samples=%llu\nhealth_samples=%llu\n"
                "event_lost=%llu\n",
                static_cast<unsigned long long>(state_samples),
                static_cast<unsigned long long>(samplesLost(state)),
                static_cast<unsigned long long>(lite_samples),
                static_cast<unsigned long long>(health_samples),
                static_cast<unsigned long long>(samplesLost(event)));
  write("summary.txt", line);
  dds_delete(DDS_CYCLONEDDS_HANDLE);
  std::printf("done\n");
  return 0;
}
