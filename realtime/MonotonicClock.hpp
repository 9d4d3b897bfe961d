#pragma once
// CLOCK_MONOTONIC, the clock the loop, its deadlines and the CAN timestamps
// share. clock_gettime is served by the vDSO: no system call.
#include <time.h>

#include <cstdint>

#include "daemon/core/Ports.hpp"

namespace qrecover::daemon {

inline std::int64_t monotonicNowNs() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

class MonotonicClock final : public Clock {
 public:
  std::int64_t nowNs() const noexcept override { return monotonicNowNs(); }
};

}  // namespace qrecover::daemon
