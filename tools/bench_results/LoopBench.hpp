#pragma once
// qrecoverd's own real-time shell and loop core, run in process against the emulated vehicle, on
// the real clock: daemon::RealtimeLoop<LoopCore> sleeps to absolute deadlines (clock_nanosleep on
// CLOCK_MONOTONIC) at SCHED_FIFO on a pinned CPU, and the core (the real ImuPipeline over the
// ICM-42688-P register model, the real EscLink over the in-process CAN bus to four emulated AM32
// ESCs, its records pushed into the SPSC ring a telemetry thread drains) is armed and holds a
// level setpoint stream, so every stage of a flying cycle runs. The vehicle is held still
// (VehicleEmulatorConfig::hold_until_ns) for the whole run: nothing drifts into the ground.
//
// Every cycle records:
//   - the wake-up lateness the shell's PeriodScheduler measured (counters().last_lateness_ns);
//   - the cycle time: LoopCore::step() alone, the daemon's compute and its I/O calls;
//   - per stage, through the core's optional StageObserver (daemon/core/StageObserver.hpp: the
//     core says where a stage ends, the bench reads the clock): driver, estimator, detector,
//     commands, ESC receive, vehicle, modes, controller (with the allocation), CAN send, ring push;
//     the I/O inside them (SPI transfers, CAN sends and receives) is timed by decorators around
//     the ports and reported apart, so each stage is compute only;
//   - what the emulator costs on the loop thread (the plant, the register model, the ESCs), which
//     the daemon's thread does not pay on the vehicle and is kept out of the cycle time.
// The records go to the daemon's own TelemetryThread; with `dds` it publishes them through the
// daemon's DdsPublisher on a real Cyclone DDS participant, as qrecoverd does.
#include <cstdint>
#include <string>
#include <vector>

#include "config/Config.hpp"

namespace qrecover::bench {

struct LoopBenchOptions {
  config::Config config = config::defaults();
  double duration_s = 60.0;      ///< measured, from the first armed cycle
  double warmup_limit_s = 10.0;  ///< IMU bring-up, gyro calibration and arming at most
  int priority = 80;             ///< SCHED_FIFO
  int cpu = 1;                   ///< -1: not pinned
  int telemetry_cpu = 0;
  /// Go on without SCHED_FIFO or locked memory (tests on hosts that refuse them).
  bool allow_non_realtime = false;
  /// The telemetry thread publishes over DDS (config.dds: domain, interface, batching).
  bool dds = false;
};

/// min, median, p99, p99.9, max of one series [ns].
struct Percentiles {
  double min = 0, median = 0, p99 = 0, p999 = 0, max = 0;
};
Percentiles percentilesOf(std::vector<std::int64_t> values);

/// What a stage is: the core's own computation, an I/O call of its ports, or the emulator.
enum class StageKind { kCompute, kIo, kEmulator };

struct StageTimes {
  const char* name;
  StageKind kind;
  Percentiles ns;
};

/// What the DdsPublisher wrote in the measured run (dds only).
struct DdsFigures {
  std::uint64_t state_samples_written = 0;
  std::uint64_t state_samples_unread = 0;  ///< no reader matched
  std::uint64_t write_failures = 0;        ///< every kind
  std::uint64_t events_written = 0;
};

struct LoopBenchReport {
  bool ok = false;
  std::string error;          ///< why not ok
  std::string realtime_note;  ///< what the real-time setup granted or refused
  bool realtime = false;      ///< SCHED_FIFO granted
  bool memory_locked = false;
  std::uint64_t cycles = 0;  ///< measured cycles
  std::uint64_t warmup_cycles = 0;
  double measured_s = 0.0;
  Percentiles lateness_ns;
  Percentiles cycle_ns;
  /// In cycle order: compute stages, then the I/O, then the emulator (names in LoopBench.cpp).
  std::vector<StageTimes> stages;
  std::uint64_t late_wakeups = 0;    ///< in the measured window, the shell's counter
  std::uint64_t missed_periods = 0;  ///< in the measured window, the shell's counter
  std::uint64_t esc_stale_events = 0;
  std::uint64_t esc_timeouts = 0;  ///< the emulated ESCs' own 250 ms command timeouts
  std::uint64_t overrun_events = 0;
  std::uint64_t records_dropped = 0;  ///< the ring was full
  bool armed_throughout = false;      ///< ARMED at the end of every measured cycle
  bool dds = false;                   ///< published over DDS
  DdsFigures dds_figures;
};

/// Runs the loop on the calling thread (made real-time for the run) and measures it.
LoopBenchReport runLoopBench(const LoopBenchOptions& options);

}  // namespace qrecover::bench
