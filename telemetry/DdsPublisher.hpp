#pragma once
// The loop's records over DDS (docs/TELEMETRY.md), a consumer of the telemetry thread
// (realtime/TelemetryThread.hpp): never on the loop's thread, so it may block briefly in
// Cyclone, but it never makes the loop wait. Cycles go out dds.state_batch to a State_ sample on
// rt/qrecover/state and one every 1/lite_rate_hz on rt/qrecover/state_lite, every event on
// rt/qrecover/event, the counters at health_rate_hz on rt/qrecover/health, and Info_ once.
//
// What is lost is counted: cycles the loop's ring dropped (gaps in the cycle numbers, also in
// every State_), events it dropped (the ring's drops less the cycles), and every failed write.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "config/Config.hpp"
#include "records/RecordConsumer.hpp"
#include "telemetry/DdsDomain.hpp"
#include "telemetry/LoopHealth.hpp"
#include "telemetry/RecordMapping.hpp"

namespace qrecover::telemetry {

struct DdsPublisherOptions {
  std::uint32_t domain_id = 0;
  std::string interface = "lo";
  std::uint32_t state_batch = 10;  ///< cycles per State_, 1..kStateBatchMax
  int lite_rate_hz = 50;
  int health_rate_hz = 10;
  std::int32_t event_history = 4096;  ///< events kept for late joiners
  int loop_rate_hz = 1000;
  std::string config_path;
  std::string config_hash;       ///< configFileHash()
  std::string guard_table_hash;  ///< empty: no tables
  /// Records the loop's ring dropped so far (SpscRing::overflowCount); may be empty.
  std::function<std::uint64_t()> ring_dropped;
  /// The shell's first deadline [CLOCK_MONOTONIC ns], read only after a cycle record arrived
  /// (the loop has started); may be empty (no lateness).
  std::function<std::int64_t()> first_deadline_ns;
  /// Reported in every Health_: creations that failed before this one, and the time from the
  /// first failure to this one [ns] (DdsTelemetry sets them).
  std::uint32_t start_failures = 0;
  std::int64_t start_delay_ns = 0;
};

/// The [dds] section and the loop rate of a validated configuration.
DdsPublisherOptions ddsPublisherOptionsFrom(const config::Config& config);

/// "fnv1a64:" and 16 hex digits of the file's bytes; "" if it cannot be read.
std::string configFileHash(const std::string& path);

/// What the publisher wrote and lost (also in every Health_).
struct DdsPublisherCounters {
  std::uint64_t cycles_received = 0;
  std::uint64_t events_received = 0;
  std::uint64_t ring_dropped_cycles = 0;
  std::uint64_t state_samples_written = 0;
  std::uint64_t state_samples_unread = 0;  ///< not written: no reader matched (best effort)
  std::uint64_t state_write_failures = 0;
  std::uint64_t state_cycles_unsent = 0;
  std::uint64_t lite_samples_written = 0;
  std::uint64_t lite_write_failures = 0;
  std::uint64_t events_written = 0;
  std::uint64_t event_write_failures = 0;
  std::uint64_t health_samples_written = 0;
  std::uint64_t health_write_failures = 0;
};

class DdsPublisher final : public daemon::RecordConsumer {
 public:
  /// Joins the domain, creates the topics and writers and publishes Info_; nothing and `error`
  /// set on failure.
  static std::unique_ptr<DdsPublisher> create(const DdsPublisherOptions& options,
                                              std::string& error);
  ~DdsPublisher() override;
  DdsPublisher(const DdsPublisher&) = delete;
  DdsPublisher& operator=(const DdsPublisher&) = delete;

  void consume(const daemon::Record& record) override;

  /// At the end of a run, after the telemetry thread stopped: the partial State_, a last
  /// Health_, then waits (at most `ack_timeout_ns`) for the reliable readers' acknowledgements.
  void finish(std::int64_t ack_timeout_ns = 1'000'000'000);

  [[nodiscard]] const DdsPublisherCounters& counters() const noexcept { return counters_; }

 private:
  explicit DdsPublisher(const DdsPublisherOptions& options);
  bool open(std::string& error);
  void publishInfo();
  void onCycle(const daemon::CycleRecord& record);
  void onEvent(const daemon::EventRecord& record);
  void writeState();
  void writeHealth();
  [[nodiscard]] std::uint64_t ringDropped() const;

  DdsPublisherOptions options_;
  std::unique_ptr<DdsParticipant> participant_;
  dds_entity_t state_writer_ = 0;
  dds_entity_t lite_writer_ = 0;
  dds_entity_t event_writer_ = 0;
  dds_entity_t health_writer_ = 0;
  dds_entity_t info_writer_ = 0;

  CycleMsg batch_[kStateBatchMax]{};
  StateMsg state_{};
  std::uint64_t batch_seq_ = 0;
  CycleMsg lite_{};
  EventMsg event_{};
  HealthMsg health_{};
  LoopHealth loop_health_;
  std::int64_t first_deadline_ns_ = 0;
  std::uint64_t last_cycle_ = 0;
  std::int64_t lite_due_ns_ = 0;
  std::int64_t health_due_ns_ = 0;
  std::int64_t lite_interval_ns_;
  std::int64_t health_interval_ns_;
  DdsPublisherCounters counters_{};
};

}  // namespace qrecover::telemetry
