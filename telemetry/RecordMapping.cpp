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
}

void toEventMsg(const daemon::EventRecord& r, std::uint64_t seq, EventMsg& out) noexcept {
  out.seq = seq;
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
