#include "tools/plant/SampleClock.hpp"

#include <cmath>

namespace qrecover::plant {

SampleClock::SampleClock(double odr_hz, double odr_error_ppm, std::int64_t start_ns)
    : period_ns_(1e9 / (odr_hz * (1.0 + odr_error_ppm * 1e-6))),
      start_ns_(start_ns),
      next_ns_(timeOf(1)) {}

std::int64_t SampleClock::timeOf(std::int64_t k) const {
  return start_ns_ + static_cast<std::int64_t>(std::llround(static_cast<double>(k) * period_ns_));
}

void SampleClock::advance() {
  ++index_;
  next_ns_ = timeOf(index_);
}

}  // namespace qrecover::plant
