// The plant's step path allocates nothing: Quadrotor::advance (with contacts) and the sampler's
// advanceTo with IMU measurements, as the emulator's 1 kHz loop calls them.
#include <gtest/gtest.h>

#include "tests/support/AllocationCounter.hpp"
#include "tools/plant/Scenario.hpp"
#include "tools/plant/ScenarioPlant.hpp"

namespace qrecover::plant {
namespace {

TEST(PlantAlloc, WallHitStepsAllocateNothing) {
  const Scenario s = loadScenario(QRECOVER_SCENARIO_DIR "/wall_2p0.toml");
  ScenarioPlant plant(s, 0);
  int samples = 0;
  bool contact = false;
  const auto before = testing::threadAllocationCounts();
  for (std::int64_t t = 1'000'000; t <= plant.endNs(); t += 1'000'000) {
    plant.quadrotor().setMotorCommands({0.3, 0.3, 0.3, 0.3});
    plant.sampler().advanceTo(t, [&](const ImuMeasurement&) { ++samples; });
    contact = contact || plant.quadrotor().contactActive();
  }
  const auto counts = testing::allocationsSince(before);
  EXPECT_EQ(counts.allocations, 0U);
  EXPECT_EQ(counts.deallocations, 0U);
  EXPECT_EQ(samples, 1500);
  EXPECT_TRUE(contact);
}

}  // namespace
}  // namespace qrecover::plant
