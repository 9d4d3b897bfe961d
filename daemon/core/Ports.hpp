#pragma once
// The loop core's only ways out of itself. Each is a small interface so that the same core runs
// in the real-time shell (vDSO clock, SPSC ring), in deterministic tests (manual clock, a
// collecting sink) and in the Monte Carlo tool. Implementations called from step() must not
// block, allocate or make a system call beyond their one job (reading a vDSO clock, a CAN write).
#include <cstdint>

#include "records/Records.hpp"

namespace qrecover::daemon {

/// Time source of the loop. The shell's reads CLOCK_MONOTONIC (vDSO, no system call); tests use
/// ManualClock. Every time the core handles is on this clock [ns].
class Clock {
 public:
  virtual ~Clock() = default;
  [[nodiscard]] virtual std::int64_t nowNs() const noexcept = 0;
};

/// Where records leave the loop. The shell's pushes into the SPSC ring to the telemetry thread
/// (dropping and counting when it is full); tests collect them.
class OutputSink {
 public:
  virtual ~OutputSink() = default;
  virtual void publish(const Record& record) noexcept = 0;
};

/// The loop core's own sink in front of the one it is given: numbers every event it publishes
/// (EventRecord::seq) so that an event the ring drops later leaves a gap that shows.
class EventNumberingSink final : public OutputSink {
 public:
  explicit EventNumberingSink(OutputSink& out) noexcept : out_(out) {}
  void publish(const Record& record) noexcept override {
    if (record.kind != Record::Kind::kEvent) {
      out_.publish(record);
      return;
    }
    Record numbered = record;
    numbered.event.seq = next_seq_++;
    out_.publish(numbered);
  }

 private:
  OutputSink& out_;
  std::uint64_t next_seq_ = 0;
};

// The IMU port is ImuSource (daemon/core/ImuSource.hpp): the driver and the estimator behind it.

/// A clock that moves only when told to: deterministic tests and offline tools.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(std::int64_t start_ns = 0) noexcept : now_ns_(start_ns) {}
  [[nodiscard]] std::int64_t nowNs() const noexcept override { return now_ns_; }
  void set(std::int64_t now_ns) noexcept { now_ns_ = now_ns; }
  void advance(std::int64_t delta_ns) noexcept { now_ns_ += delta_ns; }

 private:
  std::int64_t now_ns_;
};

}  // namespace qrecover::daemon
