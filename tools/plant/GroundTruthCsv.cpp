#include "tools/plant/GroundTruthCsv.hpp"

#include <cinttypes>

namespace qrecover::plant {

GroundTruthCsv::GroundTruthCsv(std::FILE* out, std::int64_t period_ns)
    : out_(out), period_ns_(period_ns) {}

void GroundTruthCsv::writeHeader() {
  std::fputs(
      "time_ns,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,qw,qx,qy,qz,p_rad_s,q_rad_s,r_rad_s,"
      "ax_m_s2,ay_m_s2,az_m_s2,fx_n,fy_n,fz_n,contact_active,penetration_m,"
      "rpm1,rpm2,rpm3,rpm4,cmd1,cmd2,cmd3,cmd4,battery_v,battery_a,soc\n",
      out_);
}

void GroundTruthCsv::writeRow(std::int64_t time_ns, const Quadrotor& plant) {
  const RigidBodyState& s = plant.state();
  const Eigen::Vector3d a = plant.acceleration().accel_world_m_s2;
  const Eigen::Vector3d f = plant.contactForceWorldN();
  const auto rpm = plant.motorSpeedsRpm();
  const auto cmd = plant.motorCommands();
  std::fprintf(out_, "%" PRId64, time_ns);
  const auto v3 = [&](const Eigen::Vector3d& v) {
    std::fprintf(out_, ",%.9g,%.9g,%.9g", v.x(), v.y(), v.z());
  };
  v3(s.position_m);
  v3(s.velocity_m_s);
  const Eigen::Quaterniond& q = s.q_world_from_body;
  std::fprintf(out_, ",%.9g,%.9g,%.9g,%.9g", q.w(), q.x(), q.y(), q.z());
  v3(s.rate_rad_s);
  v3(a);
  v3(f);
  std::fprintf(out_, ",%d,%.9g", plant.contactActive() ? 1 : 0, plant.penetrationM());
  std::fprintf(out_, ",%.6g,%.6g,%.6g,%.6g", rpm[0], rpm[1], rpm[2], rpm[3]);
  std::fprintf(out_, ",%.6g,%.6g,%.6g,%.6g", cmd[0], cmd[1], cmd[2], cmd[3]);
  std::fprintf(out_, ",%.6g,%.6g,%.9g\n", plant.batteryVoltageV(), plant.batteryCurrentA(),
               plant.batterySoc());
}

bool GroundTruthCsv::writeIfDue(std::int64_t time_ns, const Quadrotor& plant) {
  if (wrote_ && time_ns < next_ns_) {
    return false;
  }
  writeRow(time_ns, plant);
  // The next row is due one period after this one's slot, never a catch-up burst.
  next_ns_ = (wrote_ ? next_ns_ : time_ns) + period_ns_;
  if (next_ns_ <= time_ns) {
    next_ns_ = time_ns + period_ns_;
  }
  wrote_ = true;
  return true;
}

}  // namespace qrecover::plant
