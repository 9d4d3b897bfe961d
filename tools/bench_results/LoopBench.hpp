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
//   - per stage, by timing decorators around the core's ports: the IMU stage (driver, estimator
//     and detector: ImuPipeline::update), the CAN sends and receives (the EscLink's transport) and
//     the ring pushes (the OutputSink); the rest of step() is the core's logic (commands, ESC
//     monitor, vehicle state machine, flight modes, controller, allocation);
//   - what the emulator costs on the loop thread (the plant, the register model, the ESCs), which
//     the daemon's thread does not pay on the vehicle and is kept out of the cycle time.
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
};

/// min, median, p99, p99.9, max of one series [ns].
struct Percentiles {
  double min = 0, median = 0, p99 = 0, p999 = 0, max = 0;
};
Percentiles percentilesOf(std::vector<std::int64_t> values);

struct StageTimes {
  const char* name;
  Percentiles ns;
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
  std::vector<StageTimes> stages;  ///< imu, can_send, can_receive, ring_push, core_logic, emulator
  std::uint64_t late_wakeups = 0;  ///< in the measured window, the shell's counter
  std::uint64_t missed_periods = 0;  ///< in the measured window, the shell's counter
  std::uint64_t esc_stale_events = 0;
  std::uint64_t overrun_events = 0;
  std::uint64_t records_dropped = 0;  ///< the ring was full
  bool armed_throughout = false;      ///< ARMED at the end of every measured cycle
};

/// Runs the loop on the calling thread (made real-time for the run) and measures it.
LoopBenchReport runLoopBench(const LoopBenchOptions& options);

}  // namespace qrecover::bench
