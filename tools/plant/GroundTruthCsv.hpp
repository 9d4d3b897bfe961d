#pragma once
// Ground truth of a run as CSV, one row per millisecond (writeIfDue) or per call (writeRow), on a
// FILE* the caller opened. Columns (header line first):
//   time_ns, x_m, y_m, z_m, vx_m_s, vy_m_s, vz_m_s, qw, qx, qy, qz, p_rad_s, q_rad_s, r_rad_s,
//   ax_m_s2, ay_m_s2, az_m_s2 (world, CG), fx_n, fy_n, fz_n (contact force, world),
//   contact_active, penetration_m, rpm1..rpm4, cmd1..cmd4, battery_v, battery_a, soc
// The time is the caller's, on its clock. Not for the real-time path (stdio).
#include <cstdint>
#include <cstdio>

#include "tools/plant/Quadrotor.hpp"

namespace qrecover::plant {

class GroundTruthCsv {
 public:
  /// `out` stays the caller's (not closed here); `period_ns` of writeIfDue (default 1 kHz).
  explicit GroundTruthCsv(std::FILE* out, std::int64_t period_ns = 1'000'000);

  void writeHeader();
  /// One row now.
  void writeRow(std::int64_t time_ns, const Quadrotor& plant);
  /// A row if at least period_ns passed since the last row written by this (the first call
  /// always writes). Returns whether it wrote.
  bool writeIfDue(std::int64_t time_ns, const Quadrotor& plant);

 private:
  std::FILE* out_;
  std::int64_t period_ns_;
  bool wrote_ = false;
  std::int64_t next_ns_ = 0;
};

}  // namespace qrecover::plant
