#include "telemetry/RecordMapping.hpp"

#include <algorithm>

#include "control/FlightModeTypes.hpp"

namespace qrecover::telemetry {
namespace {

template <class E>
std::uint8_t code(E value) noexcept {
  return static_cast<std::uint8_t>(value);
}

template <class T, std::size_t N>
void copyArray(const std::array<T, N>& from, T (&to)[N]) noexcept {
  std::copy(from.begin(), from.end(), to);
}

template <class T, std::size_t N>
void copyArray(const T (&from)[N], std::array<T, N>& to) noexcept {
  std::copy(std::begin(from), std::end(from), to.begin());
}

template <class E>
E as(std::uint8_t value) noexcept {
  return static_cast<E>(value);
}

}  // namespace

void toCycleMsg(const daemon::CycleRecord& r, CycleMsg& out) noexcept {
  out.time_ns = r.time_ns;
  out.cycle = r.cycle;
  out.vehicle_state = code(r.state);
  out.mode = code(r.mode);
  out.imu_status = code(r.imu_status);
  out.imu_samples = r.imu_samples;
  out.imu_sample_time_ns = r.imu_sample_time_ns;
  out.setpoint_from_stream = r.setpoint_from_stream;
  copyArray(r.setpoint_attitude_wxyz, out.setpoint_attitude_wxyz);
  out.setpoint_collective_thrust = r.setpoint_collective_thrust;
  copyArray(r.attitude_wxyz, out.attitude_wxyz);
  copyArray(r.rate_rad_s, out.rate_rad_s);
  copyArray(r.accel_world_m_s2, out.accel_world_m_s2);
  copyArray(r.gyro_bias_rad_s, out.gyro_bias_rad_s);
  out.collision_active = r.collision_active;
  out.collision_strong = r.collision_strong;
  out.horizontal_residual_m_s2 = r.horizontal_residual_m_s2;
  out.collision_peak_m_s2 = r.collision_peak_m_s2;
  out.collision_delta_v_m_s = r.collision_delta_v_m_s;
  out.guard_value = r.guard_value;
  copyArray(r.rate_setpoint_rad_s, out.rate_setpoint_rad_s);
  copyArray(r.torque_setpoint_n_m, out.torque_setpoint_n_m);
  out.collective_setpoint_n = r.collective_setpoint_n;
  out.allocation_saturated = r.allocation_saturated;
  copyArray(r.command, out.motor_command);
  copyArray(r.esc_rpm, out.esc_rpm);
  out.esc_stale_mask = r.esc_stale_mask;
  out.esc_error_mask = r.esc_error_mask;
  out.battery_voltage_v = r.battery_voltage_v;
  out.hover_thrust_ratio = r.hover_thrust_ratio;
  copyArray(r.rate_integral_n_m, out.rate_integral_n_m);
  out.late_wakeups = r.late_wakeups;
  out.missed_periods = r.missed_periods;
  out.can_tx_dropped = r.can_tx_dropped;
  out.imu_samples_total = r.imu_samples_total;
  out.imu_fifo_overflows = r.imu_fifo_overflows;
  out.imu_samples_lost = r.imu_samples_lost;
  out.imu_errors = r.imu_errors;
  out.imu_driver_running = r.imu_driver_running;
  for (std::size_t i = 0; i < daemon::kRecordedImuSamples; ++i) {
    out.imu_raw[i].time_offset_ns = r.imu_raw[i].time_offset_ns;
    copyArray(r.imu_raw[i].accel, out.imu_raw[i].accel);
    copyArray(r.imu_raw[i].gyro, out.imu_raw[i].gyro);
  }
  out.commands_taken = r.commands_taken;
  for (std::size_t i = 0; i < daemon::kRecordedCommands; ++i) {
    out.commands[i].kind = code(r.commands[i].kind);
    out.commands[i].request_id = r.commands[i].request_id;
    copyArray(r.commands[i].attitude_wxyz, out.commands[i].attitude_wxyz);
    out.commands[i].collective_thrust = r.commands[i].collective_thrust;
  }
  for (std::size_t m = 0; m < r.esc.size(); ++m) {
    out.esc[m].status_offset_ns = r.esc[m].status_offset_ns;
    out.esc[m].voltage_v = r.esc[m].voltage_v;
    out.esc[m].error_count = r.esc[m].error_count;
    out.esc[m].reboots = r.esc[m].reboots;
  }
  out.foreign_raw_commands = r.foreign_raw_commands;
  out.foreign_raw_command_offset_ns = r.foreign_raw_command_offset_ns;
}

daemon::CycleRecord toCycleRecord(const CycleMsg& m) noexcept {
  daemon::CycleRecord r{};
  r.time_ns = m.time_ns;
  r.cycle = m.cycle;
  r.state = as<daemon::VehicleState>(m.vehicle_state);
  r.mode = as<control::FlightMode>(m.mode);
  r.imu_status = as<daemon::ImuStatus>(m.imu_status);
  r.imu_samples = m.imu_samples;
  r.imu_sample_time_ns = m.imu_sample_time_ns;
  r.setpoint_from_stream = m.setpoint_from_stream;
  copyArray(m.setpoint_attitude_wxyz, r.setpoint_attitude_wxyz);
  r.setpoint_collective_thrust = m.setpoint_collective_thrust;
  copyArray(m.attitude_wxyz, r.attitude_wxyz);
  copyArray(m.rate_rad_s, r.rate_rad_s);
  copyArray(m.accel_world_m_s2, r.accel_world_m_s2);
  copyArray(m.gyro_bias_rad_s, r.gyro_bias_rad_s);
  r.collision_active = m.collision_active;
  r.collision_strong = m.collision_strong;
  r.horizontal_residual_m_s2 = m.horizontal_residual_m_s2;
  r.collision_peak_m_s2 = m.collision_peak_m_s2;
  r.collision_delta_v_m_s = m.collision_delta_v_m_s;
  r.guard_value = m.guard_value;
  copyArray(m.rate_setpoint_rad_s, r.rate_setpoint_rad_s);
  copyArray(m.torque_setpoint_n_m, r.torque_setpoint_n_m);
  r.collective_setpoint_n = m.collective_setpoint_n;
  r.allocation_saturated = m.allocation_saturated;
  copyArray(m.motor_command, r.command);
  copyArray(m.esc_rpm, r.esc_rpm);
  r.esc_stale_mask = m.esc_stale_mask;
  r.esc_error_mask = m.esc_error_mask;
  r.battery_voltage_v = m.battery_voltage_v;
  r.hover_thrust_ratio = m.hover_thrust_ratio;
  copyArray(m.rate_integral_n_m, r.rate_integral_n_m);
  r.late_wakeups = m.late_wakeups;
  r.missed_periods = m.missed_periods;
  r.can_tx_dropped = m.can_tx_dropped;
  r.imu_samples_total = m.imu_samples_total;
  r.imu_fifo_overflows = m.imu_fifo_overflows;
  r.imu_samples_lost = m.imu_samples_lost;
  r.imu_errors = m.imu_errors;
  r.imu_driver_running = m.imu_driver_running;
  for (std::size_t i = 0; i < daemon::kRecordedImuSamples; ++i) {
    r.imu_raw[i].time_offset_ns = m.imu_raw[i].time_offset_ns;
    copyArray(m.imu_raw[i].accel, r.imu_raw[i].accel);
    copyArray(m.imu_raw[i].gyro, r.imu_raw[i].gyro);
  }
  r.commands_taken = m.commands_taken;
  for (std::size_t i = 0; i < daemon::kRecordedCommands; ++i) {
    r.commands[i].kind = as<daemon::CommandKind>(m.commands[i].kind);
    r.commands[i].request_id = m.commands[i].request_id;
    copyArray(m.commands[i].attitude_wxyz, r.commands[i].attitude_wxyz);
    r.commands[i].collective_thrust = m.commands[i].collective_thrust;
  }
  for (std::size_t e = 0; e < r.esc.size(); ++e) {
    r.esc[e] = {.status_offset_ns = m.esc[e].status_offset_ns,
                .voltage_v = m.esc[e].voltage_v,
                .error_count = m.esc[e].error_count,
                .reboots = m.esc[e].reboots};
  }
  r.foreign_raw_commands = m.foreign_raw_commands;
  r.foreign_raw_command_offset_ns = m.foreign_raw_command_offset_ns;
  return r;
}

daemon::EventRecord toEventRecord(const EventMsg& m) noexcept {
  return daemon::EventRecord{.time_ns = m.time_ns,
                             .kind = as<daemon::EventKind>(m.kind),
                             .reason = as<daemon::Reason>(m.reason),
                             .from = as<daemon::VehicleState>(m.state_from),
                             .to = as<daemon::VehicleState>(m.state_to),
                             .motor = m.motor,
                             .request_id = m.request_id,
                             .value = m.value,
                             .mode_from = as<control::FlightMode>(m.mode_from),
                             .mode_to = as<control::FlightMode>(m.mode_to),
                             .mode_cause = as<control::ModeCause>(m.mode_cause),
                             .peak_m_s2 = m.peak_m_s2,
                             .delta_v_m_s = m.delta_v_m_s,
                             .seq = m.seq};
}

void toEventMsg(const daemon::EventRecord& r, EventMsg& out) noexcept {
  out.seq = r.seq;
  out.time_ns = r.time_ns;
  out.kind = code(r.kind);
  copyBounded(out.kind_name, daemon::toString(r.kind));
  out.reason = code(r.reason);
  copyBounded(out.reason_name, daemon::toString(r.reason));
  out.state_from = code(r.from);
  out.state_to = code(r.to);
  out.mode_from = code(r.mode_from);
  out.mode_to = code(r.mode_to);
  out.mode_cause = code(r.mode_cause);
  copyBounded(out.mode_cause_name, control::toString(r.mode_cause));
  out.motor = r.motor;
  out.request_id = r.request_id;
  out.value = r.value;
  out.peak_m_s2 = r.peak_m_s2;
  out.delta_v_m_s = r.delta_v_m_s;
}

}  // namespace qrecover::telemetry
