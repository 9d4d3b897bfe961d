#pragma once
// The loop core's output in the daemon: records into the SPSC ring, never
// blocking; a full ring drops the record and the ring counts it.
#include "daemon/core/Ports.hpp"
#include "daemon/rt/SpscRing.hpp"
#include "records/Records.hpp"

namespace qrecover::daemon {

class RingSink final : public OutputSink {
 public:
  explicit RingSink(rt::SpscRing<Record>& ring) noexcept : ring_(ring) {}
  void publish(const Record& record) noexcept override { ring_.tryPush(record); }

 private:
  rt::SpscRing<Record>& ring_;
};

}  // namespace qrecover::daemon
