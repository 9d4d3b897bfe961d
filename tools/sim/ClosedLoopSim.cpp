#include "tools/sim/ClosedLoopSim.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "can/esc/EscLinkFromConfig.hpp"
#include "tools/plant/PrescribedMotion.hpp"

namespace qrecover::sim {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

std::array<emu::EmulatedEscConfig, emu::EscBank::kEscCount> escConfigsOf(
    const config::Config& config) {
  std::array<emu::EmulatedEscConfig, emu::EscBank::kEscCount> escs{};
  for (std::size_t motor = 0; motor < escs.size(); ++motor) {
    escs[motor].node_id = static_cast<std::uint8_t>(config.esc.node_ids[motor]);
    escs[motor].esc_index = static_cast<std::uint8_t>(config.esc.esc_index[motor]);
  }
  return escs;
}

}  // namespace

plant::Scenario ClosedLoopSim::withImuOf(const config::Config& config, plant::Scenario scenario) {
  // As qrecover-emu does: the sensor sits where the daemon's configuration says.
  scenario.imu.odr_hz = config.imu.odr_hz;
  scenario.imu.body_from_sensor = plant::quaternionFromEuler(config.imu.rotation_deg[0] * kDegToRad,
                                                             config.imu.rotation_deg[1] * kDegToRad,
                                                             config.imu.rotation_deg[2] * kDegToRad)
                                      .toRotationMatrix();
  scenario.imu.lever_arm_body_m = {config.imu.lever_arm_m[0], config.imu.lever_arm_m[1],
                                   config.imu.lever_arm_m[2]};
  return scenario;
}

std::unique_ptr<control::GuardTable> ClosedLoopSim::recoveryGuardFor(
    const config::Config& config, const std::filesystem::path& config_file) {
  daemon::StartGuardLoad load = daemon::loadStartGuard(config, config_file);
  if (!load.error.empty()) {
    throw std::runtime_error(load.error);
  }
  return std::move(load.table);
}

daemon::LoopCoreConfig ClosedLoopSim::withGuard(daemon::LoopCoreConfig core,
                                                const control::ReachabilityGuard* guard) {
  core.guard = guard;
  return core;
}

ClosedLoopSim::ClosedLoopSim(const config::Config& config, const plant::Scenario& scenario,
                             RecordObserver observer, double hold_s, std::int64_t start_ns,
                             const std::filesystem::path& config_file)
    : config_(config),
      period_ns_(1'000'000'000 / std::max(config.loop.rate_hz, 1)),
      start_ns_(start_ns),
      clock_(start_ns),
      esc_port_(bus_.addPort()),
      loop_port_(bus_.addPort()),
      escs_(esc_port_, escConfigsOf(config)),
      plant_(withImuOf(config, scenario), start_ns),
      vehicle_(plant_,
               {.hold_until_ns = start_ns + static_cast<std::int64_t>(std::llround(hold_s * 1e9))},
               start_ns),
      faults_(scenario.faults, start_ns + static_cast<std::int64_t>(std::llround(hold_s * 1e9))),
      loop_transport_(loop_port_),
      link_(loop_transport_, can::escLinkConfigFrom(config)),
      imu_(vehicle_.imuRegisters(), daemon::imuPipelineConfigFrom(config)),
      sink_(std::move(observer)),
      guard_(recoveryGuardFor(config, config_file)),
      core_(withGuard(daemon::loopCoreConfigFrom(config), guard_.get()), clock_, imu_, link_,
            commands_, sink_),
      scheduler_(period_ns_, period_ns_ / 4) {  // the shell's threshold (RealtimeLoop.hpp)
  bus_.setTime(start_ns);
  scheduler_.start(start_ns);
}

void ClosedLoopSim::step() {
  clock_.advance(period_ns_);
  const std::int64_t now_ns = clock_.nowNs();
  bus_.setTime(now_ns);
  loop_transport_.setTime(now_ns);
  vehicle_.advanceTo(now_ns);
  faults_.apply(now_ns, escs_, vehicle_.imuRegisters(), plant_.quadrotor(), this);
  vehicle_.reportRotorsTo(escs_);
  escs_.step(now_ns);
  if (now_ns >= scheduler_.deadline()) {  // else a period an overrun cycle covers: no cycle
    scheduler_.onWake(now_ns);
    core_.setShellCounters(scheduler_.counters().late_wakeups,
                           scheduler_.counters().missed_periods);
    core_.step();
    scheduler_.onCycleEnd(now_ns + stall_ns_);
    stall_ns_ = 0;
  }
  vehicle_.takeEscOutputs(escs_);
}

bool ClosedLoopSim::canErrorFrames(int count) noexcept {
  loop_transport_.addErrorFrames(count);
  return true;
}

bool ClosedLoopSim::canLink(bool up) noexcept {
  loop_transport_.setLinkUp(up);
  return true;
}

bool ClosedLoopSim::canFlood(std::int64_t duration_ns) noexcept {
  loop_transport_.floodUntil(clock_.nowNs() + duration_ns);
  return true;
}

bool ClosedLoopSim::stopSetpoints() noexcept {
  setpoints_stopped_ = true;
  return true;
}

bool ClosedLoopSim::stallLoop(std::int64_t duration_ns) noexcept {
  stall_ns_ = duration_ns;
  return true;
}

void ClosedLoopSim::steps(std::int64_t count) {
  for (std::int64_t i = 0; i < count; ++i) {
    step();
  }
}

bool ClosedLoopSim::runUntil(const std::function<bool()>& done, double limit_s) {
  const auto limit_ns = static_cast<std::int64_t>(limit_s * 1e9);
  const std::int64_t until_ns = clock_.nowNs() + limit_ns;
  while (clock_.nowNs() < until_ns) {
    if (done()) {
      return true;
    }
    step();
  }
  return done();
}

double ClosedLoopSim::elapsedS() const noexcept {
  return static_cast<double>(clock_.nowNs() - start_ns_) * 1e-9;
}

}  // namespace qrecover::sim
