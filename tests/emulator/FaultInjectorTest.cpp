// The fault script on the vehicle's parts: a thrust loss ("motor_thrust", a propeller chipped in
// a hit) reaches the plant's motor at its time after the release, not before.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>

#include "can/memory/MemoryCanBus.hpp"
#include "tools/emulator/EscBank.hpp"
#include "tools/emulator/FaultInjector.hpp"
#include "tools/emulator/imu/Icm42688Model.hpp"
#include "tools/plant/Scenario.hpp"
#include "tools/plant/ScenarioPlant.hpp"

namespace qrecover::emu {
namespace {

constexpr std::int64_t kReleaseNs = 2'000'000'000;

TEST(FaultInjector, AThrustLossScalesItsMotorFromItsTimeOn) {
  const plant::Scenario scenario = plant::parseScenario(
      "[physics]\nmotor_thrust_scale = [1.0, 0.9, 1.0, 1.0]\n"
      "[[faults.event]]\nat_s = 0.25\nkind = \"motor_thrust\"\nmotor = 3\nscale = 0.6\n",
      "chipped.toml");
  plant::ScenarioPlant plant(scenario, 0);
  can::MemoryCanBus bus;
  EscBank escs(bus.addPort(), std::array<EmulatedEscConfig, EscBank::kEscCount>{});
  Icm42688Model imu;
  FaultInjector faults(scenario.faults, kReleaseNs);
  plant::Quadrotor& quad = plant.quadrotor();
  EXPECT_EQ(quad.motor(1).thrustScale(), 0.9) << "the static scale from [physics]";

  EXPECT_EQ(faults.apply(kReleaseNs + 249'000'000, escs, imu, quad), 0U);
  EXPECT_EQ(quad.motor(2).thrustScale(), 1.0) << "not before its time";
  EXPECT_EQ(faults.apply(kReleaseNs + 250'000'000, escs, imu, quad), 1U);
  EXPECT_EQ(quad.motor(2).thrustScale(), 0.6);
  EXPECT_EQ(quad.motor(1).thrustScale(), 0.9) << "the other motors keep theirs";
  EXPECT_EQ(quad.motor(0).thrustScale(), 1.0);
  EXPECT_EQ(faults.skipped(), 0U) << "played without hooks: it is the vehicle's own part";
}

}  // namespace
}  // namespace qrecover::emu
