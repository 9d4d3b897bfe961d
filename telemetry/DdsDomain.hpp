#pragma once
// A Cyclone DDS participant on the configured domain and network interface, and the names and
// QoS of qrecoverd's topics (docs/TELEMETRY.md), shared by the publisher and the tools.
#include <dds/dds.h>

#include <cstdint>
#include <string>

namespace qrecover::telemetry {

inline constexpr const char* kStateTopic = "rt/qrecover/state";
inline constexpr const char* kStateLiteTopic = "rt/qrecover/state_lite";
inline constexpr const char* kEventTopic = "rt/qrecover/event";
inline constexpr const char* kHealthTopic = "rt/qrecover/health";
inline constexpr const char* kInfoTopic = "rt/qrecover/info";

/// The Cyclone configuration for `interface`: only that interface ("lo": this host only),
/// followed by CYCLONEDDS_URI if set (tracing, peers, ...). Empty `interface`: empty (Cyclone then
/// takes CYCLONEDDS_URI, or its defaults).
std::string cycloneConfigFor(const std::string& interface);

/// The QoS of each topic, for writers and for readers that want everything.
/// state, state_lite: best effort, keep last 1 (a reader may ask for more).
/// event: reliable, transient-local, keep last `event_history`.
/// health, info: reliable, transient-local, keep last 1.
dds_qos_t* stateQos();
dds_qos_t* eventQos(std::int32_t event_history);
dds_qos_t* latchedQos();

class DdsParticipant {
 public:
  /// Joins `domain_id` on `interface` (see cycloneConfigFor). On failure handle() is negative
  /// and error() says why.
  DdsParticipant(std::uint32_t domain_id, const std::string& interface);
  ~DdsParticipant();
  DdsParticipant(const DdsParticipant&) = delete;
  DdsParticipant& operator=(const DdsParticipant&) = delete;

  [[nodiscard]] dds_entity_t handle() const noexcept { return participant_; }
  [[nodiscard]] bool ok() const noexcept { return participant_ > 0; }
  [[nodiscard]] const std::string& error() const noexcept { return error_; }

 private:
  dds_entity_t domain_ = 0;  // ours to delete, 0 if the domain existed or is Cyclone's default
  dds_entity_t participant_ = 0;
  std::string error_;
};

}  // namespace qrecover::telemetry
