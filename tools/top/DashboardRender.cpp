#include "tools/top/DashboardRender.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <ctime>

namespace qrecover::top {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
constexpr double kFullCommand = 8191.0;  // DroneCAN RawCommand's full scale

// The names the cycle CSV writes (records/Records.hpp, control/FlightModeTypes.hpp); "?" for
// a value no enumerator has.
const char* vehicleStateName(std::uint8_t state) {
  return daemon::toString(static_cast<daemon::VehicleState>(state));
}

const char* modeName(std::uint8_t mode) {
  return control::toString(static_cast<control::FlightMode>(mode));
}

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* fmt, ...) {
  char text[512];
  va_list args;
  va_start(args, fmt);
  const int n = std::vsnprintf(text, sizeof text, fmt, args);
  va_end(args);
  return std::string(text, static_cast<std::size_t>(std::clamp(n, 0, int{sizeof text} - 1)));
}

double secondsBetween(std::int64_t from_ns, std::int64_t to_ns) {
  return static_cast<double>(to_ns - from_ns) * 1e-9;
}

/// "----" with the motor's number where its bit is set: which ESCs a mask names.
std::string motorMask(unsigned mask) {
  std::string text = "----";
  for (int i = 0; i < 4; ++i) {
    if ((mask & (1U << i)) != 0) {
      text[static_cast<std::size_t>(i)] = static_cast<char>('1' + i);
    }
  }
  return text;
}

/// The event's time as the vehicle's wall clock (UTC) when Info_ gave the mapping, else as its
/// monotonic seconds.
std::string eventTime(const DashboardSnapshot& s, std::int64_t time_ns) {
  if (!s.info) {
    return format("%12.3f s", static_cast<double>(time_ns) * 1e-9);
  }
  const std::int64_t wall_ns = s.info->realtime_ns + (time_ns - s.info->monotonic_ns);
  const std::time_t seconds = static_cast<std::time_t>(wall_ns / 1'000'000'000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  return format("%02d:%02d:%02d.%03d UTC", utc.tm_hour, utc.tm_min, utc.tm_sec,
                static_cast<int>((wall_ns / 1'000'000) % 1000));
}

std::string describeEvent(const telemetry::EventMsg& e) {
  std::string text = e.kind_name;
  if (e.kind == 12) {  // mode_changed
    text += format(" %s -> %s (%s)", modeName(e.mode_from), modeName(e.mode_to), e.mode_cause_name);
  } else if (e.kind == 0) {  // state_changed
    text += format(" %s -> %s", vehicleStateName(e.state_from), vehicleStateName(e.state_to));
  } else if (e.kind == 13) {  // collision
    text += format(" #%llu peak %.1f m/s2 dv %.2f m/s", static_cast<unsigned long long>(e.value),
                   double{e.peak_m_s2}, double{e.delta_v_m_s});
  } else if (e.value != 0) {
    text += format(" value %llu", static_cast<unsigned long long>(e.value));
  }
  if (e.reason != 0) {
    text += format(" (%s)", e.reason_name);
  }
  if (e.motor != 0) {
    text += format(" motor %u", unsigned{e.motor});
  }
  return text;
}

void addCycleLines(const DashboardSnapshot& s, int width, std::vector<std::string>& out) {
  // The sample as the loop's record (the field table's mapping), drawn by the record's names.
  const daemon::CycleRecord c = telemetry::toCycleRecord(*s.cycle);
  const double age_s = secondsBetween(s.cycle_received_ns, s.now_ns);
  const std::string freshness = age_s > s.stale_after_s
                                    ? format("state_lite: no data for %.1f s", age_s)
                                    : format("%.2f s old", age_s);
  out.push_back(format("vehicle %-8s mode %-9s imu %-11s cycle %llu  %s", daemon::toString(c.state),
                       control::toString(c.mode), daemon::toString(c.imu_status),
                       static_cast<unsigned long long>(c.cycle), freshness.c_str()));
  const AttitudeDeg a = attitudeDeg(c.attitude_wxyz);
  out.push_back(
      format("attitude  roll %+7.1f deg  pitch %+7.1f deg  yaw %+7.1f deg  tilt %6.1f deg", a.roll,
             a.pitch, a.yaw, a.tilt));
  out.push_back(format("rates     p %+8.1f deg/s  q %+8.1f deg/s  r %+8.1f deg/s",
                       double{c.rate_rad_s[0]} * kRadToDeg, double{c.rate_rad_s[1]} * kRadToDeg,
                       double{c.rate_rad_s[2]} * kRadToDeg));
  out.push_back(format("accel     n %+7.2f e %+7.2f d %+7.2f m/s2  residual %6.2f  %s",
                       double{c.accel_world_m_s2[0]}, double{c.accel_world_m_s2[1]},
                       double{c.accel_world_m_s2[2]}, double{c.horizontal_residual_m_s2},
                       c.collision_active
                           ? (c.collision_strong ? "COLLISION (strong)" : "COLLISION")
                           : "no collision"));
  // Two bars a motor, sharing what the labels leave of the width.
  const int bar_width = std::max(4, (width - 46) / 2);
  out.emplace_back("motors    command (0..8191)        ESC speed [rpm]");
  for (std::size_t i = 0; i < 4; ++i) {
    const double command = c.command[i];
    const double rpm = c.esc_rpm[i];
    out.push_back(format("  %zu  [%s] %5d  [%s] %6d %s", i + 1,
                         bar(command / kFullCommand, bar_width).c_str(), int{c.command[i]},
                         bar(rpm / s.rpm_full_scale, bar_width).c_str(), int{c.esc_rpm[i]},
                         (c.esc_stale_mask & (1U << i)) != 0 ? "STALE" : ""));
  }
  out.push_back(format("battery   %.2f V   collective %.2f N   setpoint %s%s",
                       double{c.battery_voltage_v}, double{c.collective_setpoint_n},
                       c.setpoint_from_stream ? "streamed" : "level hover",
                       c.allocation_saturated ? "   allocation SATURATED" : ""));
}

void addHealthLines(const DashboardSnapshot& s, std::vector<std::string>& out) {
  if (!s.health) {
    out.emplace_back("loop      no rt/qrecover/health yet");
    return;
  }
  const telemetry::HealthMsg& h = *s.health;
  const double age_s = secondsBetween(s.health_received_ns, s.now_ns);
  // Every line within 80 columns: an ssh session's default terminal shows all of it.
  out.push_back(format(
      "loop      period %.1f/%.1f/%.1f us (min/mean/max)  late %llu  missed %llu",
      static_cast<double>(h.period_min_ns) * 1e-3, static_cast<double>(h.period_mean_ns) * 1e-3,
      static_cast<double>(h.period_max_ns) * 1e-3, static_cast<unsigned long long>(h.late_wakeups),
      static_cast<unsigned long long>(h.missed_periods)));
  out.push_back(format("          lateness p99 < %.0f us  max %.0f us (run %.0f us)  health %s",
                       static_cast<double>(h.lateness_p99_ns) * 1e-3,
                       static_cast<double>(h.lateness_max_ns) * 1e-3,
                       static_cast<double>(h.lateness_max_ns_run) * 1e-3,
                       age_s > s.stale_after_s ? format("no data for %.1f s", age_s).c_str()
                                               : format("%.2f s old", age_s).c_str()));
  out.push_back(format("faults    CAN tx dropped %llu  IMU errors %u  FIFO overflows %u  lost %llu",
                       static_cast<unsigned long long>(h.can_tx_dropped), h.imu_errors,
                       h.imu_fifo_overflows, static_cast<unsigned long long>(h.imu_samples_lost)));
  out.push_back(
      format("          ESC stale %s  errors %s  ring drops %llu (cycles %llu, events %llu)",
             motorMask(h.esc_stale_mask).c_str(), motorMask(h.esc_error_mask).c_str(),
             static_cast<unsigned long long>(h.ring_dropped_records),
             static_cast<unsigned long long>(h.ring_dropped_cycles),
             static_cast<unsigned long long>(h.ring_dropped_events)));
  out.push_back(
      format("          DDS write failures %llu  readers: state %u, event %u",
             static_cast<unsigned long long>(h.state_write_failures + h.lite_write_failures +
                                             h.event_write_failures + h.health_write_failures),
             h.state_readers, h.event_readers));
}

}  // namespace

std::string bar(double fraction, int width) {
  const int cells = std::max(0, width);
  const double clamped = std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.0;
  const int filled = static_cast<int>(std::lround(clamped * cells));
  return std::string(static_cast<std::size_t>(filled), '#') +
         std::string(static_cast<std::size_t>(cells - filled), '.');
}

AttitudeDeg attitudeDeg(const std::array<float, 4>& wxyz) {
  const Eigen::Quaterniond q(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
  AttitudeDeg a;
  a.roll = std::atan2(r(2, 1), r(2, 2)) * kRadToDeg;
  a.pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0)) * kRadToDeg;
  a.yaw = std::atan2(r(1, 0), r(0, 0)) * kRadToDeg;
  a.tilt = std::acos(std::clamp(r(2, 2), -1.0, 1.0)) * kRadToDeg;
  return a;
}

std::vector<std::string> renderDashboard(const DashboardSnapshot& s, int width) {
  width = std::max(width, 1);
  std::vector<std::string> out;
  if (s.info) {
    out.push_back(format("qrecover-top  %s  qrecoverd %s pid %d", s.source.c_str(),
                         s.info->software_version, s.info->pid));
    const auto orNone = [](const char* text) { return text[0] != '\0' ? text : "none"; };
    out.push_back(format("info      config %s  guard table %s", orNone(s.info->config_hash),
                         orNone(s.info->guard_table_hash)));
  } else {
    out.push_back(format("qrecover-top  %s  (no rt/qrecover/info yet)", s.source.c_str()));
  }
  if (s.cycle) {
    addCycleLines(s, std::max(width, kMinWidth), out);
  } else {
    out.emplace_back("waiting for rt/qrecover/state_lite ...");
  }
  addHealthLines(s, out);
  out.push_back(format("events    last %zu of %llu", s.events.size(),
                       static_cast<unsigned long long>(s.events_received)));
  for (auto it = s.events.rbegin(); it != s.events.rend(); ++it) {
    out.push_back(
        format("  %s  %s", eventTime(s, it->time_ns).c_str(), describeEvent(*it).c_str()));
  }
  out.emplace_back("q: quit");
  for (std::string& line : out) {
    if (line.size() > static_cast<std::size_t>(width)) {
      line.resize(static_cast<std::size_t>(width));
    }
    line.erase(line.find_last_not_of(' ') +
               1);  // what the terminal shows anyway; --once is cleaner
  }
  return out;
}

}  // namespace qrecover::top
