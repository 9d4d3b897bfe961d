#include "daemon/shell/CycleCsvRecorder.hpp"

#include <cinttypes>

namespace qrecover::daemon {

const char* const kCycleCsvHeader =
    "time_ns,cycle,state,imu_status,imu_samples,imu_sample_time_ns,imu_samples_total,"
    "imu_fifo_overflows,imu_samples_lost,imu_errors,qw,qx,qy,qz,rate_x,rate_y,rate_z,accel_n,accel_"
    "e,accel_d,"
    "bias_x,bias_y,bias_z,cmd1,cmd2,cmd3,cmd4,rpm1,rpm2,rpm3,rpm4,late_wakeups,missed_periods,"
    "mode,collision_active,horizontal_residual_m_s2,collective_setpoint_n,battery_v";

std::string cycleCsvLine(const CycleRecord& r) {
  char line[768];
  const int n = std::snprintf(
      line, sizeof line,
      "%" PRId64 ",%" PRIu64 ",%s,%s,%u,%" PRId64 ",%" PRIu64 ",%" PRIu32 ",%" PRIu64 ",%" PRIu32
      ",%.7f,%.7f,%.7f,%.7f,%.6f,%.6f,%.6f,%.5f,%.5f,%.5f,%.6f,%.6f,%.6f,%d,%d,%d,%d,%" PRId32
      ",%" PRId32 ",%" PRId32 ",%" PRId32 ",%" PRIu64 ",%" PRIu64 ",%s,%d,%.3f,%.3f,%.3f",
      r.time_ns, r.cycle, toString(r.state), toString(r.imu_status), unsigned{r.imu_samples},
      r.imu_sample_time_ns, r.imu_samples_total, r.imu_fifo_overflows, r.imu_samples_lost,
      r.imu_errors, double{r.attitude_wxyz[0]}, double{r.attitude_wxyz[1]},
      double{r.attitude_wxyz[2]}, double{r.attitude_wxyz[3]}, double{r.rate_rad_s[0]},
      double{r.rate_rad_s[1]}, double{r.rate_rad_s[2]}, double{r.accel_world_m_s2[0]},
      double{r.accel_world_m_s2[1]}, double{r.accel_world_m_s2[2]}, double{r.gyro_bias_rad_s[0]},
      double{r.gyro_bias_rad_s[1]}, double{r.gyro_bias_rad_s[2]}, int{r.command[0]},
      int{r.command[1]}, int{r.command[2]}, int{r.command[3]}, r.esc_rpm[0], r.esc_rpm[1],
      r.esc_rpm[2], r.esc_rpm[3], r.late_wakeups, r.missed_periods, control::toString(r.mode),
      r.collision_active ? 1 : 0, double{r.horizontal_residual_m_s2},
      double{r.collective_setpoint_n}, double{r.battery_voltage_v});
  return std::string(line, n > 0 ? static_cast<std::size_t>(n) : 0U);
}

CycleCsvRecorder::CycleCsvRecorder(std::FILE* file) : file_(file) {
  std::fprintf(file_, "%s\n", kCycleCsvHeader);
}

void CycleCsvRecorder::consume(const Record& record) {
  if (record.kind != Record::Kind::kCycle) {
    return;
  }
  std::fprintf(file_, "%s\n", cycleCsvLine(record.cycle).c_str());
  ++lines_;
}

}  // namespace qrecover::daemon
