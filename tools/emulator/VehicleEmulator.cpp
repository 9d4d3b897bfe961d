#include "tools/emulator/VehicleEmulator.hpp"

#include <algorithm>

#include "can/dronecan/RawCommand.hpp"

namespace qrecover::emu {
namespace {

std::array<double, 3> arrayOf(const Eigen::Vector3d& v) noexcept {
  return {v.x(), v.y(), v.z()};
}

}  // namespace

VehicleEmulator::VehicleEmulator(plant::ScenarioPlant& plant, const VehicleEmulatorConfig& config,
                                 std::int64_t start_ns)
    : scenario_plant_(plant),
      quad_(plant.quadrotor()),
      config_(config),
      time_ns_(start_ns),
      initial_state_(plant.quadrotor().state()) {
  registers_.setTime(start_ns);
  if (config.hold_until_ns > start_ns && plant.scenario().mode == plant::RunMode::kFree) {
    const Eigen::Vector3d rpy = plant.scenario().attitude_rad;
    hold_.emplace(initial_state_.position_m, rpy.x(), rpy.y(), rpy.z());
    quad_.setPrescribedMotion(&*hold_);
  }
}

void VehicleEmulator::takeEscOutputs(const EscBank& escs) {
  setEscOutputs({escs.esc(0).outputCommand(), escs.esc(1).outputCommand(),
                 escs.esc(2).outputCommand(), escs.esc(3).outputCommand()});
}

void VehicleEmulator::reportRotorsTo(EscBank& escs) const noexcept {
  const plant::Quadrotor& quad = quadrotor();
  const std::array<double, 4> rpm = quad.motorSpeedsRpm();
  const auto voltage_v = static_cast<float>(quad.batteryVoltageV());
  const auto current_a = static_cast<float>(quad.batteryCurrentA() / 4.0);
  for (std::size_t i = 0; i < EscBank::kEscCount; ++i) {
    escs.esc(i).setRotorTelemetry(rpm[i], voltage_v, current_a);
  }
}

void VehicleEmulator::setEscOutputs(const std::array<std::int16_t, 4>& outputs) {
  if (config_.open_loop) {
    return;  // the scenario's command, set by ScenarioPlant, holds
  }
  std::array<double, 4> command{};
  for (std::size_t i = 0; i < command.size(); ++i) {
    command[i] = std::clamp(
        static_cast<double>(outputs[i]) / static_cast<double>(dronecan::RawCommand::kCommandMax),
        0.0, 1.0);
  }
  quad_.setMotorCommands(command);
}

void VehicleEmulator::restartSampleClock(int rate_hz) {
  rate_hz_ = rate_hz;
  sampler_.reset();
  clock_.reset();
  if (rate_hz <= 0) {
    return;
  }
  clock_.emplace(static_cast<double>(rate_hz), scenario_plant_.scenario().imu_odr_error_ppm,
                 time_ns_);
  sampler_.emplace(quad_, scenario_plant_.imu(), *clock_, time_ns_);
}

void VehicleEmulator::advanceTo(std::int64_t now_ns) {
  if (hold_ && now_ns >= config_.hold_until_ns) {
    advancePlantTo(config_.hold_until_ns);
    // Released: free dynamics from the scenario's initial state, at the held place.
    quad_.setPrescribedMotion(nullptr);
    quad_.setState(initial_state_);
    hold_.reset();
  }
  advancePlantTo(now_ns);
}

void VehicleEmulator::advancePlantTo(std::int64_t now_ns) {
  if (now_ns <= time_ns_) {
    return;
  }
  const int rate_hz = registers_.sampleRateHz();
  if (rate_hz != rate_hz_) {
    restartSampleClock(rate_hz);
  }
  if (!sampler_) {
    quad_.advance(static_cast<double>(now_ns - time_ns_) * 1e-9);
  } else {
    sampler_->advanceTo(now_ns, [this](const plant::ImuMeasurement& m) {
      registers_.setTime(m.time_ns);
      registers_.pushSample(arrayOf(m.accel_m_s2), arrayOf(m.gyro_rad_s),
                            config_.die_temperature_c);
      last_measurement_ = m;
      ++samples_pushed_;
    });
  }
  time_ns_ = now_ns;
  registers_.setTime(now_ns);
}

}  // namespace qrecover::emu
