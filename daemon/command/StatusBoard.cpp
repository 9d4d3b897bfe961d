#include "daemon/command/StatusBoard.hpp"

#include <algorithm>
#include <stdexcept>

namespace qrecover::daemon {

const char* toString(TelemetryStatus status) noexcept {
  switch (status) {
    case TelemetryStatus::kOff:
      return "off";
    case TelemetryStatus::kStarting:
      return "starting";
    case TelemetryStatus::kUp:
      return "up";
    case TelemetryStatus::kDown:
      return "down";
  }
  return "?";
}

StatusBoard::StatusBoard(std::size_t reply_capacity) : reply_capacity_(reply_capacity) {
  if (reply_capacity == 0) {
    throw std::invalid_argument("StatusBoard reply capacity must be at least 1");
  }
}

void StatusBoard::update(const Record& record) {
  if (record.kind == Record::Kind::kCycle) {
    const std::lock_guard lock(mutex_);
    latest_ = Latest{record.cycle, std::chrono::steady_clock::now()};
    return;
  }
  const EventRecord& event = record.event;
  const bool is_reply =
      event.kind == EventKind::kCommandAccepted || event.kind == EventKind::kCommandRefused;
  if (!is_reply || event.request_id == 0) {
    return;
  }
  const std::lock_guard lock(mutex_);
  if (replies_.size() == reply_capacity_) {
    replies_.pop_front();
    ++replies_dropped_;
  }
  replies_.push_back(event);
  // Under the lock, so that setReplyListener() can promise the old listener has finished.
  if (reply_listener_) {
    reply_listener_();
  }
}

std::optional<StatusBoard::Latest> StatusBoard::latest() const {
  const std::lock_guard lock(mutex_);
  return latest_;
}

std::optional<EventRecord> StatusBoard::takeReply(std::uint32_t request_id) {
  const std::lock_guard lock(mutex_);
  const auto found = std::find_if(replies_.begin(), replies_.end(), [request_id](const auto& e) {
    return e.request_id == request_id;
  });
  if (found == replies_.end()) {
    return std::nullopt;
  }
  const EventRecord reply = *found;
  replies_.erase(found);
  return reply;
}

void StatusBoard::setReplyListener(std::function<void()> listener) {
  const std::lock_guard lock(mutex_);
  reply_listener_ = std::move(listener);
}

std::uint64_t StatusBoard::repliesDropped() const {
  const std::lock_guard lock(mutex_);
  return replies_dropped_;
}

}  // namespace qrecover::daemon
