#include "telemetry/DdsDomain.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace qrecover::telemetry {
namespace {

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

std::string trimmed(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  const auto last = text.find_last_not_of(" \t\r\n");
  return first == std::string::npos ? std::string() : text.substr(first, last - first + 1);
}

// One element of CYCLONEDDS_URI as XML text: inline XML as it is, else the file it names.
std::string xmlOf(const std::string& part) {
  if (part.empty() || part.front() == '<') {
    return part;
  }
  const std::string path = part.rfind("file://", 0) == 0 ? part.substr(7) : part;
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The value of attribute `name` inside the tag text `tag` ("<networkinterface name='lo' ..."),
// found case-insensitively in `lower` (the same text lowercased); empty if absent.
std::string attribute(const std::string& tag, const std::string& lower, const std::string& name) {
  for (std::size_t at = lower.find(name); at != std::string::npos; at = lower.find(name, at + 1)) {
    const bool starts_word = at > 0 && std::isspace(static_cast<unsigned char>(lower[at - 1]));
    std::size_t i = at + name.size();
    while (i < lower.size() && std::isspace(static_cast<unsigned char>(lower[i]))) {
      ++i;
    }
    if (!starts_word || i + 1 >= lower.size() || lower[i] != '=') {
      continue;
    }
    ++i;
    while (i < lower.size() && std::isspace(static_cast<unsigned char>(lower[i]))) {
      ++i;
    }
    const char quote = tag[i];
    const std::size_t end = tag.find(quote, i + 1);
    if ((quote == '"' || quote == '\'') && end != std::string::npos) {
      return tag.substr(i + 1, end - i - 1);
    }
  }
  return {};
}

// Interfaces one XML text selects: <NetworkInterface name=".." address=".."/> and the older
// <NetworkInterfaceAddress>..</NetworkInterfaceAddress> (a name or an address). Element names
// are matched without regard to case, as Cyclone does.
void collectInterfaces(const std::string& xml, std::vector<std::string>& out) {
  const std::string lower = lowercase(xml);
  const std::string element = "<networkinterface";
  for (std::size_t at = lower.find(element); at != std::string::npos;
       at = lower.find(element, at + 1)) {
    const std::size_t after = at + element.size();
    if (lower.compare(after, 8, "address>") == 0) {
      const std::size_t end = lower.find('<', after + 8);
      if (end != std::string::npos) {
        out.push_back(trimmed(xml.substr(after + 8, end - after - 8)));
      }
      continue;
    }
    const std::size_t close = lower.find('>', after);
    if (close == std::string::npos || !std::isspace(static_cast<unsigned char>(lower[after]))) {
      continue;
    }
    const std::string tag = xml.substr(at, close - at);
    const std::string tag_lower = lower.substr(at, close - at);
    for (const char* name : {"name", "address"}) {
      if (std::string value = attribute(tag, tag_lower, name); !value.empty()) {
        out.push_back(value);
      }
    }
  }
}

// `selected` (a name or a numeric address) is `interface` or one of its addresses.
bool isInterface(const std::string& selected, const std::string& interface) {
  if (selected == interface) {
    return true;
  }
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) {
    return false;
  }
  bool found = false;
  for (const ifaddrs* a = list; a != nullptr && !found; a = a->ifa_next) {
    if (a->ifa_addr == nullptr || interface != a->ifa_name) {
      continue;
    }
    char text[INET6_ADDRSTRLEN] = {};
    const int family = a->ifa_addr->sa_family;
    const void* address =
        family == AF_INET
            ? static_cast<const void*>(&reinterpret_cast<const sockaddr_in*>(a->ifa_addr)->sin_addr)
        : family == AF_INET6 ? static_cast<const void*>(
                                   &reinterpret_cast<const sockaddr_in6*>(a->ifa_addr)->sin6_addr)
                             : nullptr;
    found = address != nullptr && inet_ntop(family, address, text, sizeof text) != nullptr &&
            selected == text;
  }
  freeifaddrs(list);
  return found;
}

// Loopback discovery (the roles of DdsRole): the ports kLoopbackPortBase + 2 domain (+1 data).
std::string loopbackDiscovery(DdsRole role) {
  const std::string ports = "<Ports><Base>" + std::to_string(kLoopbackPortBase) +
                            "</Base><DomainGain>2</DomainGain><ParticipantGain>2</"
                            "ParticipantGain><UnicastMetaOffset>0</"
                            "UnicastMetaOffset><UnicastDataOffset>1</UnicastDataOffset></Ports>";
  if (role == DdsRole::kPublisher) {
    return "<Discovery><ParticipantIndex>0</ParticipantIndex>" + ports + "</Discovery>";
  }
  // A reader's SPDP goes to the publisher's port (index 0 of the peer) every second, so that it
  // finds a publisher that starts after it within a second (Cyclone's default: 30 s).
  return "<Discovery><ParticipantIndex>none</ParticipantIndex><MaxAutoParticipantIndex>0</"
         "MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></"
         "Peers><SPDPInterval>1s</SPDPInterval>" +
         ports + "</Discovery>";
}

}  // namespace

std::vector<std::string> interfacesSelectedBy(const std::string& uri) {
  std::vector<std::string> selected;
  std::size_t start = 0;
  while (start <= uri.size()) {
    const std::size_t comma = std::min(uri.find(',', start), uri.size());
    collectInterfaces(xmlOf(trimmed(uri.substr(start, comma - start))), selected);
    start = comma + 1;
  }
  return selected;
}

std::string cycloneConfig(const std::string& interface, DdsRole role, const std::string& user_uri) {
  if (interface.empty()) {
    return user_uri;
  }
  const std::vector<std::string> selected = interfacesSelectedBy(user_uri);
  const bool user_selects = std::any_of(selected.begin(), selected.end(),
                                        [&](const auto& s) { return isInterface(s, interface); });
  // Loopback has no multicast: say so rather than have Cyclone warn at every start, and discover
  // by unicast (loopbackDiscovery).
  const bool loopback = interface == "lo";
  std::string ours = "<CycloneDDS><Domain id=\"any\"><General>";
  if (!user_selects) {
    ours += "<Interfaces><NetworkInterface name=\"" + interface + "\"/></Interfaces>";
  }
  ours += loopback ? "<AllowMulticast>false</AllowMulticast>" : "";
  ours += "</General>" + (loopback ? loopbackDiscovery(role) : std::string()) +
          "</Domain></CycloneDDS>";
  return user_uri.empty() ? ours : user_uri + "," + ours;
}

std::string cycloneConfigFor(const std::string& interface, DdsRole role) {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  return cycloneConfig(interface, role, uri == nullptr ? std::string() : std::string(uri));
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

DdsParticipant::DdsParticipant(std::uint32_t domain_id, const std::string& interface,
                               DdsRole role) {
  const std::string config = cycloneConfigFor(interface, role);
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
