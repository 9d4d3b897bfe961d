#pragma once
// The vehicle behind qrecover-emu's protocols: the four ESC outputs drive the plant's motors, the
// plant (6-DoF rigid body, motors, battery, bumper contact; tools/plant) moves, the IMU model
// measures it at the sensor's own sample clock, and each sample goes into the ICM-42688-P register
// model that the CUSE spidev device serves. The ESCs report the plant's motor speeds, battery
// voltage and current (EmulatedEsc::setRotorTelemetry, by the caller).
//
// The sample clock runs at the rate the daemon configured in the model's registers (none while the
// sensors are off), with the scenario's ODR error against the host clock, and restarts whenever
// that rate changes. advanceTo() is called both by the emulator's 1 kHz loop and, through the
// CUSE server's before-transfer hook, right before every SPI transfer, so the FIFO holds exactly
// the samples due by the time the daemon reads it (no emulator-tick latency). The caller
// serialises the calls (one mutex for this object and the register model).
//
// Pure: time comes in; no I/O, no clock reads.
#include <array>
#include <cstdint>
#include <optional>

#include "tools/emulator/EscBank.hpp"
#include "tools/emulator/imu/Icm42688Model.hpp"
#include "tools/plant/ImuSampler.hpp"
#include "tools/plant/SampleClock.hpp"
#include "tools/plant/ScenarioPlant.hpp"

namespace qrecover::emu {

struct VehicleEmulatorConfig {
  /// true: the motors hold the scenario's open-loop command whatever the ESCs say (scripted hits
  /// without a controller); false: the ESC outputs drive them.
  bool open_loop = false;
  double die_temperature_c = 35.0;  ///< what the FIFO's temperature byte reports [degC]
  /// Free-mode scenarios: the vehicle is held where it starts (kinematic, still, motors running)
  /// until this host time [ns], then released with the scenario's velocity and rates; 0: from the
  /// start. The daemon comes up, measures its gyro bias at rest and is armed and streaming its
  /// setpoint before the run begins, as on a test flight.
  std::int64_t hold_until_ns = 0;
};

class VehicleEmulator {
 public:
  /// `plant` (its quadrotor and IMU model) must outlive this; it is at host time start_ns.
  VehicleEmulator(plant::ScenarioPlant& plant, const VehicleEmulatorConfig& config,
                  std::int64_t start_ns);

  /// The ESC output commands (RawCommand units, 0..8191) of motors 1..4, held until the next call.
  void setEscOutputs(const std::array<std::int16_t, 4>& outputs);
  /// The four ESCs' current outputs as the motors' commands (setEscOutputs).
  void takeEscOutputs(const EscBank& escs);
  /// What the ESCs report in esc.Status from now on: the plant's motor speeds, battery voltage
  /// and a quarter of its current each.
  void reportRotorsTo(EscBank& escs) const noexcept;
  /// Brings the plant, the IMU and the register model up to host time now_ns (earlier: no-op).
  void advanceTo(std::int64_t now_ns);
  /// Moves a hold that has not ended yet to end at release_ns (qrecover-emu counts its --hold
  /// from the moment it is ready, which a loaded machine may take long to be).
  void holdUntil(std::int64_t release_ns) noexcept {
    if (hold_ && time_ns_ < config_.hold_until_ns) {
      config_.hold_until_ns = release_ns;
    }
  }

  [[nodiscard]] Icm42688Model& imuRegisters() noexcept { return registers_; }
  [[nodiscard]] const Icm42688Model& imuRegisters() const noexcept { return registers_; }
  [[nodiscard]] const plant::Quadrotor& quadrotor() const noexcept { return quad_; }
  [[nodiscard]] std::int64_t timeNs() const noexcept { return time_ns_; }
  /// IMU samples pushed into the register model so far.
  [[nodiscard]] std::uint64_t samplesPushed() const noexcept { return samples_pushed_; }
  /// The latest measurement pushed (ground truth for the IMU path).
  [[nodiscard]] const plant::ImuMeasurement& lastMeasurement() const noexcept {
    return last_measurement_;
  }

 private:
  void restartSampleClock(int rate_hz);
  void advancePlantTo(std::int64_t now_ns);

  plant::ScenarioPlant& scenario_plant_;
  plant::Quadrotor& quad_;
  VehicleEmulatorConfig config_;
  Icm42688Model registers_;
  std::optional<plant::SampleClock> clock_;
  std::optional<plant::ImuSampler> sampler_;
  int rate_hz_ = 0;
  std::int64_t time_ns_;
  std::uint64_t samples_pushed_ = 0;
  plant::ImuMeasurement last_measurement_{};
  plant::RigidBodyState initial_state_;
  std::optional<plant::HoverMotion> hold_;
};

}  // namespace qrecover::emu
