// Proves that AttitudeThrustController::step() and the pieces it calls (AttitudeController::update,
// RateController::update, ThrustAllocator::allocate, MotorModel, recoveryCollective,
// levelAttitudeOf) allocate nothing, in both profiles, saturated and not, through the hysteresis
// band. A binary of its own because it replaces the global allocation functions
// (tests/support/AllocationCounter).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>

#include "control/AttitudeThrustController.hpp"
#include "tests/support/AllocationCounter.hpp"

namespace qrecover::control {
namespace {

using Counts = qrecover::testing::AllocationCounts;

TEST(ControlAlloc, CounterSeesAllocations) {
  const Counts before = qrecover::testing::threadAllocationCounts();
  void* p = ::operator new(16);
  ::operator delete(p);
  void* (*volatile allocate)(std::size_t) = &std::malloc;
  void (*volatile release)(void*) = &std::free;
  void* q = allocate(16);
  release(q);
  const std::uint64_t expected = qrecover::testing::kMallocCounted ? 2U : 1U;
  EXPECT_EQ(qrecover::testing::allocationsSince(before).allocations, expected);
}

TEST(ControlAlloc, HundredThousandStepsAllocateNothing) {
  AttitudeThrustController controller;
  AttitudeThrustController baseline(baselineAttitudeThrustConfig());
  ControlInput in;
  double checksum = 0.0;
  const Counts before = qrecover::testing::threadAllocationCounts();
  for (int i = 0; i < 100000; ++i) {
    const double t = i * 1e-3;
    // Sweeps every attitude class, 180 deg included, both signs of q, rates up to 12 rad/s.
    const Eigen::Vector3d axis(std::cos(0.7 * t), std::sin(1.3 * t), std::cos(0.3 * t));
    Eigen::Quaterniond q(
        Eigen::AngleAxisd(std::fmod(2.1 * t, 2.0 * 3.14159265358979), axis.normalized()));
    if (i % 3 == 0) {
      q.coeffs() = -q.coeffs();
    }
    in.q_world_from_body = q;
    in.rate_rad_s = 12.0 * Eigen::Vector3d(std::sin(t), std::cos(2.0 * t), std::sin(0.5 * t));
    in.q_setpoint = i % 2000 < 1000 ? Eigen::Quaterniond::Identity() : levelAttitudeOf(q);
    in.battery_voltage_v = i % 5000 == 0 ? 0.0 : 14.0 + std::sin(t);
    in.profile = (i / 500) % 2 == 0 ? ControlProfile::kNormal : ControlProfile::kRecovery;
    if (i % 10000 == 0) {
      controller.reset();
    }
    const ControlOutput out = controller.step(in);
    const ControlOutput base = baseline.step(in);
    checksum += out.raw_command[0] + base.raw_command[3];
  }
  const Counts used = qrecover::testing::allocationsSince(before);
  EXPECT_EQ(used.allocations, 0U);
  EXPECT_EQ(used.deallocations, 0U);
  EXPECT_GT(checksum, 0.0);
}

}  // namespace
}  // namespace qrecover::control
