#pragma once
// qrecoverd's DDS telemetry, never fatal: a consumer of the telemetry thread that creates the
// DdsPublisher itself and, while Cyclone refuses (a port held by another process, a bad
// CYCLONEDDS_URI), drops the records and tries again, 1 s after the first failure, then 2 s, 4 s
// and every kRetryMaxNs. The loop and the other consumers (journal, status board, --record) never
// notice. Times are the records' own (the loop's CLOCK_MONOTONIC), so there is no clock here.
// Once up it stays up: a write that fails later is counted by the publisher (Health_), and the
// next one is tried as usual.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "records/RecordConsumer.hpp"
#include "telemetry/DdsPublisher.hpp"

namespace qrecover::telemetry {

class DdsTelemetry final : public daemon::RecordConsumer {
 public:
  static constexpr std::int64_t kRetryFirstNs = 1'000'000'000;
  static constexpr std::int64_t kRetryMaxNs = 5'000'000'000;

  /// What changed: `up` false at the first failure (with Cyclone's refusal in `error`), true
  /// when the publisher came up, after `failures` failed attempts (0: at once). Called on the
  /// telemetry thread.
  using Report = std::function<void(bool up, std::uint32_t failures, const std::string& error)>;

  DdsTelemetry(DdsPublisherOptions options, Report report);

  /// Forwards to the publisher; before it is up, tries to create it when a try is due.
  void consume(const daemon::Record& record) override;
  /// DdsPublisher::finish, if it is up (after the telemetry thread stopped).
  void finish();

  /// Readable from any thread.
  [[nodiscard]] bool up() const noexcept { return up_.load(std::memory_order_acquire); }
  [[nodiscard]] std::uint32_t failures() const noexcept {
    return failures_.load(std::memory_order_relaxed);
  }
  /// The publisher once up, else null (the telemetry thread's, or after it stopped).
  [[nodiscard]] const DdsPublisher* publisher() const noexcept { return publisher_.get(); }

 private:
  void tryStart(std::int64_t now_ns);

  DdsPublisherOptions options_;
  Report report_;
  std::unique_ptr<DdsPublisher> publisher_;
  std::int64_t next_try_ns_ = 0;
  std::int64_t retry_ns_ = kRetryFirstNs;
  std::int64_t first_failure_ns_ = 0;
  bool tried_ = false;
  std::atomic<bool> up_{false};
  std::atomic<std::uint32_t> failures_{0};
};

}  // namespace qrecover::telemetry
