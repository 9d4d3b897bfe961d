#pragma once
// A sink that keeps every record, for the tests that read what the loop core published.
#include <optional>
#include <vector>

#include "daemon/core/Ports.hpp"
#include "records/Records.hpp"

namespace qrecover::daemon::test {

class CollectingSink final : public OutputSink {
 public:
  CollectingSink() { records_.reserve(1U << 16U); }
  void publish(const Record& record) noexcept override { records_.push_back(record); }

  const std::vector<Record>& records() const { return records_; }
  std::vector<CycleRecord> cycles() const {
    std::vector<CycleRecord> out;
    for (const Record& r : records_) {
      if (r.kind == Record::Kind::kCycle) {
        out.push_back(r.cycle);
      }
    }
    return out;
  }
  std::vector<EventRecord> events(std::optional<EventKind> kind = std::nullopt) const {
    std::vector<EventRecord> out;
    for (const Record& r : records_) {
      if (r.kind == Record::Kind::kEvent && (!kind || r.event.kind == *kind)) {
        out.push_back(r.event);
      }
    }
    return out;
  }
  CycleRecord lastCycle() const {
    for (auto it = records_.rbegin(); it != records_.rend(); ++it) {
      if (it->kind == Record::Kind::kCycle) {
        return it->cycle;
      }
    }
    return {};
  }
  void clear() { records_.clear(); }

 private:
  std::vector<Record> records_;
};

}  // namespace qrecover::daemon::test
