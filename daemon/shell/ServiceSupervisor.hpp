#pragma once
// The daemon's side of systemd (Type=notify, WatchdogSec=; systemd/qrecoverd.service), on a
// normal-priority thread of its own that only reads what the loop already publishes (its
// counters, the status board): the loop itself never makes a notify call.
//
//  - READY=1 once the vehicle can be armed: the configuration and the guard table were loaded
//    (before the loop started), the IMU is ready (gyro bias measured) and every ESC reports.
//    Until then the unit is "activating"; TimeoutStartSec= bounds the wait.
//  - STATUS= once a second: state, mode, IMU, ESCs and the loop's rate and counters, for
//    `systemctl status`.
//  - WATCHDOG=1 every WatchdogSec/4, but only while the loop is healthy (LoopHealthCheck): its
//    cycle counter advanced since the last look and it missed at most kMaxMissedPerCycle (99)
//    periods per cycle it ran. A stalled loop is not fed; systemd kills and restarts the service.
//    During start-up, before the loop runs, the watchdog is fed unconditionally (TimeoutStartSec=
//    bounds start-up instead).
//  - The flight-state file (FlightStateFile.hpp) at 20 Hz while the vehicle is armed in flight
//    (FlightEvidence: the vehicle's own evidence, not a setpoint stream), from records the loop
//    produced since the last write; removed otherwise and at stop().
// Without systemd (no NOTIFY_SOCKET) the notify calls do nothing; the state file is written only
// where a path is given.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "daemon/shell/FlightStateFile.hpp"
#include "records/Records.hpp"

namespace qrecover::daemon {

/// The loop's cumulative counters, as RealtimeLoop publishes them to other threads.
struct LoopProgress {
  std::uint64_t cycles = 0;
  std::uint64_t late_wakeups = 0;
  std::uint64_t missed_periods = 0;
};

/// Whether the loop made progress between two looks. Pure.
class LoopHealthCheck {
 public:
  /// A loop that skips more periods than this for every cycle it runs is not healthy: at 1 kHz
  /// that is fewer than 10 cycles a second, no control at all. (A loop that is merely slow is
  /// the overrun accounting's: the test VM, software emulation on a loaded host, runs it at
  /// 100-400 Hz with dips to 50 missed periods per cycle, and must pass.)
  static constexpr std::uint64_t kMaxMissedPerCycle = 99;

  /// Healthy if the loop ran at least one cycle since the last call and missed at most
  /// kMaxMissedPerCycle periods per cycle run. The first call compares with zeros.
  bool update(const LoopProgress& now) noexcept;

 private:
  LoopProgress last_{};
};

/// Why the daemon is not ready yet ("" when ready): the IMU not ready, ESCs not reporting.
[[nodiscard]] std::string waitingFor(const CycleRecord& cycle);

/// The STATUS= line: "armed, mode RECOVERY, IMU ready, ESCs fresh; loop 998 Hz, 12345 cycles,
/// 3 late, 0 missed".
[[nodiscard]] std::string statusLine(const CycleRecord& cycle, const LoopProgress& progress,
                                     double loop_rate_hz);

struct ServiceSupervisorOptions {
  /// Where the flight-state file goes ("" = nowhere): $RUNTIME_DIRECTORY/flight-state.
  std::string flight_state_path;
  /// The collective that holds the vehicle up, m g [N]: FlightEvidence's scale.
  double hover_thrust_n = 0.0;
  std::chrono::milliseconds tick{50};  ///< the thread's period; the state file's rate
  std::chrono::milliseconds status_period{1000};
};

/// What the supervisor looks at once the loop runs; called on its thread.
struct SupervisedLoop {
  std::function<LoopProgress()> progress;
  std::function<std::optional<CycleRecord>()> latest;  ///< the status board's latest cycle
};

class ServiceSupervisor {
 public:
  /// Starts the thread in its start-up phase (the watchdog fed, nothing else).
  explicit ServiceSupervisor(ServiceSupervisorOptions options);
  ~ServiceSupervisor();
  ServiceSupervisor(const ServiceSupervisor&) = delete;
  ServiceSupervisor& operator=(const ServiceSupervisor&) = delete;

  /// The loop runs: from now on the watchdog is fed only while it is healthy, READY=1 is sent
  /// once it can arm. The callables must stay valid until stop().
  void watch(SupervisedLoop loop);
  /// STOPPING=1 (SIGTERM taken): systemd shows "deactivating" while the loop shuts down.
  void stopping();
  /// Ends the thread and removes the flight-state file (a clean stop never resumes).
  void stop();

 private:
  void run();
  void superviseOnce(std::chrono::steady_clock::time_point now);
  void updateFlightState(const std::optional<CycleRecord>& latest);

  ServiceSupervisorOptions options_;
  std::uint64_t watchdog_usec_ = 0;  // 0: WatchdogSec= not set
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::optional<SupervisedLoop> loop_;  // guarded by mutex_

  // The thread's own.
  LoopHealthCheck health_;
  bool healthy_ = true;
  bool ready_ = false;
  std::chrono::steady_clock::time_point next_watchdog_{};
  std::chrono::steady_clock::time_point next_status_{};
  LoopProgress status_progress_{};
  std::chrono::steady_clock::time_point status_time_{};
  FlightEvidence evidence_;
  std::uint64_t written_cycle_ = 0;
  bool flight_state_written_ = false;
  std::string last_write_error_;

  std::thread thread_;
};

}  // namespace qrecover::daemon
