#pragma once
// Something on the normal-priority side that takes the loop's records: the
// journal, the command socket's status board, later DDS.
#include "records/Records.hpp"

namespace qrecover::daemon {

class RecordConsumer {
 public:
  virtual ~RecordConsumer() = default;
  virtual void consume(const Record& record) = 0;
};

}  // namespace qrecover::daemon
