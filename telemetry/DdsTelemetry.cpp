#include "telemetry/DdsTelemetry.hpp"

#include <algorithm>
#include <utility>

namespace qrecover::telemetry {

DdsTelemetry::DdsTelemetry(DdsPublisherOptions options, Report report)
    : options_(std::move(options)), report_(std::move(report)) {}

void DdsTelemetry::consume(const daemon::Record& record) {
  if (!publisher_) {
    const std::int64_t now_ns =
        record.kind == daemon::Record::Kind::kCycle ? record.cycle.time_ns : record.event.time_ns;
    if (!tried_ || now_ns >= next_try_ns_) {
      tryStart(now_ns);
    }
    if (!publisher_) {
      return;  // dropped: nobody could receive it (the events' numbers show the gap)
    }
  }
  publisher_->consume(record);
}

void DdsTelemetry::tryStart(std::int64_t now_ns) {
  tried_ = true;
  const std::uint32_t failures = failures_.load(std::memory_order_relaxed);
  options_.start_failures = failures;
  options_.start_delay_ns = failures == 0 ? 0 : now_ns - first_failure_ns_;
  std::string error;
  publisher_ = DdsPublisher::create(options_, error);
  if (publisher_) {
    up_.store(true, std::memory_order_release);
    if (report_) {
      report_(true, failures, {});
    }
    return;
  }
  if (failures == 0) {
    first_failure_ns_ = now_ns;
    if (report_) {
      report_(false, 1, error);
    }
  }
  failures_.store(failures + 1, std::memory_order_relaxed);
  next_try_ns_ = now_ns + retry_ns_;
  retry_ns_ = std::min(retry_ns_ * 2, kRetryMaxNs);
}

void DdsTelemetry::finish() {
  if (publisher_) {
    publisher_->finish();
  }
}

}  // namespace qrecover::telemetry
