// qrecover-emu's vehicle (tools/emulator/VehicleEmulator): the ESC outputs drive the plant's
// motors, the IMU samples at the rate the daemon programmed into the register model (none while
// the sensors are off) on the scenario's clock error, and each sample lands in the FIFO.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>

#include "spi/icm42688/Registers.hpp"
#include "tools/emulator/VehicleEmulator.hpp"
#include "tools/plant/Scenario.hpp"
#include "tools/plant/ScenarioPlant.hpp"

namespace qrecover::emu {
namespace {

namespace icm = spi::icm42688;

constexpr std::int64_t kStartNs = 1'000'000'000;

plant::Scenario atRest(double odr_error_ppm = 0.0) {
  plant::Scenario s;
  s.mode = plant::RunMode::kHover;
  s.position_m = Eigen::Vector3d::Zero();
  s.hover_command = false;
  s.command = 0.0;
  s.imu_odr_error_ppm = odr_error_ppm;
  return s;
}

void writeRegister(spi::SpiBus& bus, std::uint8_t address, std::uint8_t value) {
  const std::array<std::uint8_t, 2> tx{address, value};
  std::array<std::uint8_t, 2> rx{};
  ASSERT_TRUE(bus.transfer(tx, rx));
}

TEST(VehicleEmulator, SamplesOnlyOnceTheSensorsAreOnAtTheProgrammedRate) {
  plant::ScenarioPlant plant(atRest(200.0), kStartNs);
  VehicleEmulator vehicle(plant, {}, kStartNs);
  vehicle.advanceTo(kStartNs + 100'000'000);
  EXPECT_EQ(vehicle.samplesPushed(), 0U) << "the sensors are off after power-on";

  Icm42688Model& chip = vehicle.imuRegisters();
  writeRegister(chip, icm::reg::kPwrMgmt0, 0x0F);                               // gyro + accel on
  writeRegister(chip, icm::reg::kGyroConfig0, icm::reset_value::kGyroConfig0);  // 1 kHz
  writeRegister(chip, icm::reg::kAccelConfig0, icm::reset_value::kAccelConfig0);
  ASSERT_EQ(chip.sampleRateHz(), 1000);
  vehicle.advanceTo(kStartNs + 100'000'000 + 2'000'000'000);
  // 2 s at 1 kHz on a clock 200 ppm fast: 2000.4 samples.
  EXPECT_EQ(vehicle.samplesPushed(), 2000U);

  writeRegister(chip, icm::reg::kGyroConfig0, icm::odr::k8kHz);
  writeRegister(chip, icm::reg::kAccelConfig0, icm::odr::k8kHz);
  ASSERT_EQ(chip.sampleRateHz(), 8000);
  vehicle.advanceTo(kStartNs + 100'000'000 + 3'000'000'000);
  EXPECT_EQ(vehicle.samplesPushed(), 2000U + 8001U) << "the clock restarts at the new rate";
  // At rest and level the accelerometer reads about -1 g on z.
  EXPECT_NEAR(vehicle.lastMeasurement().accel_m_s2.z(), -9.81, 0.5);

  const std::uint64_t before = vehicle.samplesPushed();
  vehicle.advanceTo(kStartNs);  // the past: nothing happens
  EXPECT_EQ(vehicle.samplesPushed(), before);
}

TEST(VehicleEmulator, EscOutputsDriveTheMotorsUnlessOpenLoop) {
  for (const bool open_loop : {false, true}) {
    plant::ScenarioPlant plant(atRest(), kStartNs);
    VehicleEmulator vehicle(plant, {.open_loop = open_loop}, kStartNs);
    vehicle.setEscOutputs({4096, 4096, 0, 8191});
    vehicle.advanceTo(kStartNs + 500'000'000);  // 20 time constants
    const auto rpm = vehicle.quadrotor().motorSpeedsRpm();
    const double volts = vehicle.quadrotor().batteryVoltageV();
    if (open_loop) {
      EXPECT_EQ(rpm[0], 0.0) << "open loop holds the scenario's command (0 here)";
      EXPECT_EQ(rpm[3], 0.0);
    } else {
      // Speed = command x 30000 rpm x V / 16 V (tools/plant/Motor.hpp).
      EXPECT_NEAR(rpm[0], 4096.0 / 8191.0 * 30000.0 * volts / 16.0, 50.0);
      EXPECT_EQ(rpm[2], 0.0);
      EXPECT_NEAR(rpm[3], 30000.0 * volts / 16.0, 100.0);
    }
  }
}

}  // namespace
}  // namespace qrecover::emu
