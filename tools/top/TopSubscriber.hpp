#pragma once
// qrecover-top's DDS side: plain Cyclone readers of rt/qrecover/state_lite, event, health and info
// with the QoS docs/TELEMETRY.md asks of a reader (best effort for state_lite; reliable and
// transient-local for the others, so a dashboard started mid-flight still gets the run's events,
// the newest Health_ and the Info_).
#include <cstdint>
#include <string>

#include "telemetry/DdsDomain.hpp"
#include "tools/top/DashboardSnapshot.hpp"

namespace qrecover::top {

class TopSubscriber {
 public:
  /// Readers on `participant` (not owned); error() says what failed.
  explicit TopSubscriber(dds_entity_t participant);

  [[nodiscard]] bool ok() const noexcept { return error_.empty(); }
  [[nodiscard]] const std::string& error() const noexcept { return error_; }

  /// Takes every sample that arrived into `snapshot`, stamped `now_ns`; whether any did.
  bool poll(DashboardSnapshot& snapshot, std::int64_t now_ns);

 private:
  dds_entity_t reader(const dds_topic_descriptor_t* type, const char* topic, dds_qos_t* qos);

  dds_entity_t participant_;
  dds_entity_t cycle_reader_ = 0;
  dds_entity_t event_reader_ = 0;
  dds_entity_t health_reader_ = 0;
  dds_entity_t info_reader_ = 0;
  std::string error_;
};

}  // namespace qrecover::top
