#pragma once
// A Cyclone DDS participant on the configured domain and network interface, and the names and
// QoS of qrecoverd's topics (docs/TELEMETRY.md), shared by the publisher and the tools.
#include <dds/dds.h>

#include <cstdint>
#include <string>
#include <vector>

namespace qrecover::telemetry {

inline constexpr const char* kStateTopic = "rt/qrecover/state";
inline constexpr const char* kStateLiteTopic = "rt/qrecover/state_lite";
inline constexpr const char* kEventTopic = "rt/qrecover/event";
inline constexpr const char* kHealthTopic = "rt/qrecover/health";
inline constexpr const char* kInfoTopic = "rt/qrecover/info";

/// Which side of the telemetry a participant is on. On the loopback, discovery goes by unicast to
/// well-known ports (no multicast there): only the publisher has them, in the privileged range so
/// that no unprivileged process can take them first; every reader takes any free port and finds
/// the publisher at its port (docs/TELEMETRY.md, "Where, and on which network").
enum class DdsRole : std::uint8_t {
  kPublisher,  ///< qrecoverd: participant index 0, its ports at loopbackPublisherPort()
  kReader,     ///< the recorder, qrecover-top, the tools: no participant index
};

/// Cyclone's Discovery/Ports for the loopback: the publisher's discovery port on domain d is
/// kLoopbackPortBase + 2 d (its data port the next one), below 1024 for every domain (0..232).
inline constexpr int kLoopbackPortBase = 410;

/// The publisher's unicast discovery port on the loopback for `domain_id`.
[[nodiscard]] constexpr int loopbackPublisherPort(std::uint32_t domain_id) noexcept {
  return kLoopbackPortBase + 2 * static_cast<int>(domain_id);
}

/// The interfaces a Cyclone configuration (CYCLONEDDS_URI's syntax: comma-separated XML texts or
/// file:// URIs, whose files are read) selects by name or address, in the order found.
[[nodiscard]] std::vector<std::string> interfacesSelectedBy(const std::string& uri);

/// The Cyclone configuration for `interface` and `role`: `user_uri` (CYCLONEDDS_URI: tracing,
/// peers, ...) first, then ours, whose settings win (Cyclone takes the last of each). Ours selects
/// `interface` unless `user_uri` already does (Cyclone refuses an interface selected twice).
/// Empty `interface`: `user_uri` alone (Cyclone's defaults where it says nothing).
[[nodiscard]] std::string cycloneConfig(const std::string& interface, DdsRole role,
                                        const std::string& user_uri);

/// cycloneConfig with this process's CYCLONEDDS_URI.
[[nodiscard]] std::string cycloneConfigFor(const std::string& interface, DdsRole role);

/// The QoS of each topic, for writers and for readers that want everything.
/// state, state_lite: best effort, keep last 1 (a reader may ask for more).
/// event: reliable, transient-local, keep last `event_history`.
/// health, info: reliable, transient-local, keep last 1.
dds_qos_t* stateQos();
dds_qos_t* eventQos(std::int32_t event_history);
dds_qos_t* latchedQos();

class DdsParticipant {
 public:
  /// Joins `domain_id` on `interface` as `role` (see cycloneConfig). On failure handle() is
  /// negative and error() says why. The first participant of a domain in a process sets its
  /// configuration; later ones share it.
  DdsParticipant(std::uint32_t domain_id, const std::string& interface, DdsRole role);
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
