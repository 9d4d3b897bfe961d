#include "telemetry/DdsDomain.hpp"

#include <cstdlib>

namespace qrecover::telemetry {

std::string cycloneConfigFor(const std::string& interface) {
  if (interface.empty()) {
    return {};
  }
  // Loopback has no multicast: say so rather than have Cyclone warn at every start. Discovery
  // then goes by unicast to the well-known ports of participant indices 0..9 on 127.0.0.1, so
  // each participant must take one of them (ParticipantIndex auto): with Cyclone's default
  // (none, a random port) two processes on this host never find each other.
  const bool loopback = interface == "lo";
  const char* multicast = loopback ? "<AllowMulticast>false</AllowMulticast>" : "";
  const char* discovery =
      loopback ? "<Discovery><ParticipantIndex>auto</ParticipantIndex></Discovery>" : "";
  std::string config =
      "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"" + interface +
      "\"/></Interfaces>" + multicast + "</General>" + discovery + "</Domain></CycloneDDS>";
  if (const char* uri = std::getenv("CYCLONEDDS_URI"); uri != nullptr && uri[0] != '\0') {
    config.append(",").append(uri);
  }
  return config;
}

dds_qos_t* stateQos() {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  return qos;
}

dds_qos_t* eventQos(std::int32_t event_history) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, event_history);
  // What a late joiner gets: Cyclone keeps the durability service's depth (default 1) of a
  // transient-local writer's samples for readers that match later.
  dds_qset_durability_service(qos, 0, DDS_HISTORY_KEEP_LAST, event_history, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  return qos;
}

dds_qos_t* latchedQos() {
  return eventQos(1);
}

DdsParticipant::DdsParticipant(std::uint32_t domain_id, const std::string& interface) {
  const std::string config = cycloneConfigFor(interface);
  if (!config.empty()) {
    const dds_entity_t domain = dds_create_domain(domain_id, config.c_str());
    if (domain > 0) {
      domain_ = domain;
    } else if (domain != DDS_RETCODE_PRECONDITION_NOT_MET) {  // not: exists in this process
      error_ = std::string("cannot create DDS domain ") + std::to_string(domain_id) + " on " +
               interface + ": " + dds_strretcode(domain);
      participant_ = domain;
      return;
    }
  }
  participant_ = dds_create_participant(domain_id, nullptr, nullptr);
  if (participant_ < 0) {
    error_ = std::string("cannot join DDS domain ") + std::to_string(domain_id) + ": " +
             dds_strretcode(participant_);
  }
}

DdsParticipant::~DdsParticipant() {
  if (participant_ > 0) {
    dds_delete(participant_);
  }
  if (domain_ > 0) {
    dds_delete(domain_);
  }
}

}  // namespace qrecover::telemetry
