#include "daemon/shell/ServiceSupervisor.hpp"

#include <syslog.h>
#include <systemd/sd-daemon.h>

#include <cstdio>

#include "daemon/shell/JournalLogger.hpp"
#include "realtime/MonotonicClock.hpp"

namespace qrecover::daemon {
namespace {

std::string staleList(std::uint8_t mask) {
  std::string list;
  for (unsigned motor = 0; motor < 4; ++motor) {
    if ((mask >> motor) & 1U) {
      if (!list.empty()) {  // not ("," or "") + string: a false -Wrestrict of GCC 12 at -O3
        list += ',';
      }
      list += std::to_string(motor + 1);
    }
  }
  return list;
}

std::string escText(std::uint8_t stale_mask) {
  return stale_mask == 0 ? "ESCs fresh" : "ESC " + staleList(stale_mask) + " not reporting";
}

}  // namespace

bool LoopHealthCheck::update(const LoopProgress& now) noexcept {
  const std::uint64_t cycles = now.cycles - last_.cycles;
  const std::uint64_t missed = now.missed_periods - last_.missed_periods;
  last_ = now;
  return cycles > 0 && missed <= kMaxMissedPerCycle * cycles;
}

std::string waitingFor(const CycleRecord& cycle) {
  std::string waiting;
  if (cycle.imu_status != ImuStatus::kReady) {
    waiting = std::string("the IMU (") + toString(cycle.imu_status) + ")";
  }
  if (cycle.esc_stale_mask != 0) {
    waiting +=
        (waiting.empty() ? "" : " and ") + std::string("ESC ") + staleList(cycle.esc_stale_mask);
  }
  if (cycle.bus_listening) {
    waiting += (waiting.empty() ? "" : " and ") + std::string("a quiet ESC bus (listening)");
  }
  return waiting;
}

std::string statusLine(const CycleRecord& cycle, const LoopProgress& progress,
                       double loop_rate_hz) {
  char rate[32];
  std::snprintf(rate, sizeof rate, "%.0f", loop_rate_hz);
  return std::string(toString(cycle.state)) + ", mode " + control::toString(cycle.mode) + ", IMU " +
         toString(cycle.imu_status) + ", " + escText(cycle.esc_stale_mask) + "; loop " + rate +
         " Hz, " + std::to_string(progress.cycles) + " cycles, " +
         std::to_string(progress.late_wakeups) + " late, " +
         std::to_string(progress.missed_periods) + " missed";
}

ServiceSupervisor::ServiceSupervisor(ServiceSupervisorOptions options)
    : options_(std::move(options)), evidence_(options_.hover_thrust_n) {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) {
    watchdog_usec_ = usec;
  }
  sd_notify(0, "STATUS=starting");
  thread_ = std::thread([this] { run(); });
}

ServiceSupervisor::~ServiceSupervisor() {
  stop();
}

void ServiceSupervisor::watch(SupervisedLoop loop) {
  const std::lock_guard lock(mutex_);
  loop_ = std::move(loop);
  status_time_ = std::chrono::steady_clock::now();
}

void ServiceSupervisor::stopping() {
  sd_notify(0, "STOPPING=1\nSTATUS=stopping: zero commands, then DISARMED");
}

void ServiceSupervisor::stop() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) {
    thread_.join();
  }
  if (!options_.flight_state_path.empty()) {
    std::remove(options_.flight_state_path.c_str());
  }
}

void ServiceSupervisor::run() {
  std::unique_lock lock(mutex_);
  while (!stop_) {
    wake_.wait_for(lock, options_.tick, [this] { return stop_; });
    if (stop_) {
      break;
    }
    superviseOnce(std::chrono::steady_clock::now());
  }
}

// Called with mutex_ held (loop_ is read here only).
void ServiceSupervisor::superviseOnce(std::chrono::steady_clock::time_point now) {
  const auto watchdog_interval = std::chrono::microseconds(watchdog_usec_ / 4);
  const bool watchdog_due = watchdog_usec_ > 0 && now >= next_watchdog_;
  if (watchdog_due) {
    next_watchdog_ = now + watchdog_interval;
  }
  if (!loop_) {  // start-up: TimeoutStartSec= bounds it, not the watchdog
    if (watchdog_due) {
      sd_notify(0, "WATCHDOG=1");
    }
    return;
  }
  const LoopProgress progress = loop_->progress();
  const std::optional<CycleRecord> latest = loop_->latest();
  if (watchdog_due) {
    const bool healthy = health_.update(progress);
    if (healthy) {
      sd_notify(0, "WATCHDOG=1");
    } else if (healthy_) {
      logMessage(LOG_ERR, "the loop stalled (" + std::to_string(progress.cycles) + " cycles, " +
                              std::to_string(progress.missed_periods) +
                              " missed periods): the watchdog is no longer fed");
    }
    healthy_ = healthy;
  }

  if (latest && !ready_ && waitingFor(*latest).empty()) {
    ready_ = true;
    sd_notify(0, ("READY=1\nSTATUS=" + statusLine(*latest, progress, 0.0)).c_str());
    logMessage(LOG_INFO, "ready: IMU ready and every ESC reporting");
    status_time_ = now;
    status_progress_ = progress;
    next_status_ = now + options_.status_period;
  }
  if (now >= next_status_) {
    const double elapsed_s = std::chrono::duration<double>(now - status_time_).count();
    const double rate_hz =
        elapsed_s > 0.0 ? static_cast<double>(progress.cycles - status_progress_.cycles) / elapsed_s
                        : 0.0;
    std::string status = latest ? statusLine(*latest, progress, rate_hz) : "starting the loop";
    if (latest && !ready_) {
      status = "waiting for " + waitingFor(*latest) + "; " + status;
    }
    sd_notify(0, ("STATUS=" + status).c_str());
    status_time_ = now;
    status_progress_ = progress;
    next_status_ = now + options_.status_period;
  }
  updateFlightState(latest);
}

void ServiceSupervisor::updateFlightState(const std::optional<CycleRecord>& latest) {
  if (options_.flight_state_path.empty() || !latest) {
    return;
  }
  if (!evidence_.update(*latest)) {
    if (flight_state_written_) {
      std::remove(options_.flight_state_path.c_str());
      flight_state_written_ = false;
    }
    return;
  }
  // Only what the loop produced since the last write: a stalled loop's file goes stale, and a
  // successor started after the watchdog fired does not take over.
  if (latest->cycle == written_cycle_ && flight_state_written_) {
    return;
  }
  std::string error;
  if (writeFlightState(options_.flight_state_path, flightStateOf(*latest, monotonicNowNs()),
                       error)) {
    flight_state_written_ = true;
    written_cycle_ = latest->cycle;
    last_write_error_.clear();
  } else if (error != last_write_error_) {
    logMessage(LOG_WARNING, error);
    last_write_error_ = error;
  }
}

}  // namespace qrecover::daemon
