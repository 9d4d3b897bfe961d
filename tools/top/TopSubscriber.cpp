#include "tools/top/TopSubscriber.hpp"

namespace qrecover::top {
namespace {

// Events kept by the reader between two polls, and asked of the writer's history on joining.
constexpr std::int32_t kEventHistory = 4096;

/// Takes every valid sample of `reader`, calling `use` on each in arrival order.
template <class T, class Use>
bool takeAll(dds_entity_t reader, Use&& use) {
  bool any = false;
  for (;;) {
    constexpr int kBatch = 32;
    void* samples[kBatch] = {};
    dds_sample_info_t infos[kBatch];
    const dds_return_t n = dds_take(reader, samples, infos, kBatch, kBatch);
    if (n <= 0) {
      return any;
    }
    for (dds_return_t i = 0; i < n; ++i) {
      if (infos[i].valid_data) {
        use(*static_cast<const T*>(samples[i]));
        any = true;
      }
    }
    dds_return_loan(reader, samples, n);
  }
}

}  // namespace

TopSubscriber::TopSubscriber(dds_entity_t participant) : participant_(participant) {
  dds_qos_t* lite = telemetry::stateQos();
  dds_qset_history(lite, DDS_HISTORY_KEEP_LAST, 1);  // a dashboard wants the newest only
  cycle_reader_ = reader(&qrecover_msgs_msg_dds__Cycle__desc, telemetry::kStateLiteTopic, lite);
  event_reader_ = reader(&qrecover_msgs_msg_dds__Event__desc, telemetry::kEventTopic,
                         telemetry::eventQos(kEventHistory));
  health_reader_ = reader(&qrecover_msgs_msg_dds__Health__desc, telemetry::kHealthTopic,
                          telemetry::latchedQos());
  info_reader_ =
      reader(&qrecover_msgs_msg_dds__Info__desc, telemetry::kInfoTopic, telemetry::latchedQos());
}

dds_entity_t TopSubscriber::reader(const dds_topic_descriptor_t* type, const char* topic,
                                   dds_qos_t* qos) {
  const dds_entity_t t = dds_create_topic(participant_, type, topic, nullptr, nullptr);
  const dds_entity_t r = t < 0 ? t : dds_create_reader(participant_, t, qos, nullptr);
  dds_delete_qos(qos);
  if (r < 0 && error_.empty()) {
    error_ = std::string("cannot read ") + topic + ": " + dds_strretcode(r);
  }
  return r;
}

bool TopSubscriber::poll(DashboardSnapshot& s, std::int64_t now_ns) {
  bool any = takeAll<telemetry::CycleMsg>(cycle_reader_, [&](const telemetry::CycleMsg& c) {
    s.cycle = c;
    s.cycle_received_ns = now_ns;
    ++s.cycles_received;
  });
  any |= takeAll<telemetry::EventMsg>(event_reader_, [&](const telemetry::EventMsg& e) {
    s.events.push_back(e);
    while (s.events.size() > s.max_events) {
      s.events.pop_front();
    }
    ++s.events_received;
  });
  any |= takeAll<telemetry::HealthMsg>(health_reader_, [&](const telemetry::HealthMsg& h) {
    s.health = h;
    s.health_received_ns = now_ns;
  });
  any |=
      takeAll<telemetry::InfoMsg>(info_reader_, [&](const telemetry::InfoMsg& i) { s.info = i; });
  return any;
}

}  // namespace qrecover::top
