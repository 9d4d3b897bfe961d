#pragma once
// The sensor's own sample clock: a nominal output data rate with an error against the host
// clock. Sample k (k = 1, 2, ...) falls at start + round(k * 1e9 / (odr (1 + ppm 1e-6))) ns,
// computed from k each time so that no rounding accumulates: +100 ppm at 1 kHz gives exactly
// 10001 samples in 10 s. Pure.
#include <cstdint>

namespace qrecover::plant {

class SampleClock {
 public:
  /// odr_hz in [1000, 8000] nominally (any > 0 works); odr_error_ppm: + runs fast.
  SampleClock(double odr_hz, double odr_error_ppm, std::int64_t start_ns);

  /// Host time of the next sample [ns].
  [[nodiscard]] std::int64_t nextSampleTimeNs() const { return next_ns_; }
  /// Moves on to the following sample.
  void advance();
  /// Samples taken so far (advance() calls).
  [[nodiscard]] std::int64_t count() const { return index_ - 1; }
  [[nodiscard]] double periodNs() const { return period_ns_; }

 private:
  [[nodiscard]] std::int64_t timeOf(std::int64_t k) const;

  double period_ns_;
  std::int64_t start_ns_;
  std::int64_t index_ = 1;
  std::int64_t next_ns_;
};

}  // namespace qrecover::plant
