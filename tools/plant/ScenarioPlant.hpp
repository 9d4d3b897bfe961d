#pragma once
// Everything one scenario runs: the Quadrotor in its scene, the prescribed motion of the hover
// and tilt_sweep modes, the IMU model, its sample clock and the sampler that ties them together.
// The emulator builds one per run and calls sampler().advanceTo(now, ...) each cycle after
// quadrotor().setMotorCommands(...) from its ESCs; tests do the same in-process.
//
// At start the motors run at the open-loop command (hover_command: hoverCommand() at the start
// voltage) and at that command's steady speed. In "free" mode the rigid body then follows the
// dynamics from [initial]; if [impact] gap_m is set, the start position is first moved along the
// first wall's normal so that the vehicle's nearest feature is gap_m from it.
#include <cstdint>
#include <memory>

#include "tools/plant/ImuModel.hpp"
#include "tools/plant/ImuSampler.hpp"
#include "tools/plant/PrescribedMotion.hpp"
#include "tools/plant/Quadrotor.hpp"
#include "tools/plant/SampleClock.hpp"
#include "tools/plant/Scenario.hpp"

namespace qrecover::plant {

class ScenarioPlant {
 public:
  /// The plant is at host time start_ns [ns] at construction.
  ScenarioPlant(const Scenario& scenario, std::int64_t start_ns);
  ScenarioPlant(const ScenarioPlant&) = delete;
  ScenarioPlant& operator=(const ScenarioPlant&) = delete;

  [[nodiscard]] Quadrotor& quadrotor() { return quadrotor_; }
  [[nodiscard]] ImuModel& imu() { return imu_; }
  [[nodiscard]] SampleClock& clock() { return clock_; }
  [[nodiscard]] ImuSampler& sampler() { return sampler_; }
  [[nodiscard]] const Scenario& scenario() const { return scenario_; }
  /// The command the motors started at [0, 1].
  [[nodiscard]] double openLoopCommand() const { return command_; }
  [[nodiscard]] std::int64_t endNs() const { return end_ns_; }

 private:
  Scenario scenario_;
  std::unique_ptr<PrescribedMotion> motion_;
  Quadrotor quadrotor_;
  ImuModel imu_;
  SampleClock clock_;
  ImuSampler sampler_;
  double command_ = 0.0;
  std::int64_t end_ns_;
};

/// The scene of a scenario: its walls and, if on, the ground.
Scene sceneOf(const Scenario& scenario);

}  // namespace qrecover::plant
