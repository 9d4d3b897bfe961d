// Proves that AttitudeEstimator::update(), GyroBiasCalibrator::addSample() and
// ImuMounting::toBodySample() allocate nothing, through every path of the estimator (init,
// fusion, the gate, a collision, clipping, boost, repeated and out-of-order samples, gaps,
// reset). A binary of its own because it replaces the global allocation functions
// (tests/support/AllocationCounter).
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>

#include "estimation/AttitudeEstimator.hpp"
#include "estimation/GyroBiasCalibrator.hpp"
#include "estimation/ImuMounting.hpp"
#include "tests/support/AllocationCounter.hpp"

namespace qrecover::estimation {
namespace {

using Counts = qrecover::testing::AllocationCounts;
Counts snapshot() {
  return qrecover::testing::threadAllocationCounts();
}

TEST(EstimationAlloc, CounterSeesAllocations) {
  // Guards against a replacement that is silently not linked in.
  const Counts before = snapshot();
  void* p = ::operator new(16);
  ::operator delete(p);
  // Through volatile pointers: GCC would elide a visible malloc/free pair.
  void* (*volatile allocate)(std::size_t) = &std::malloc;
  void (*volatile release)(void*) = &std::free;
  void* q = allocate(16);
  release(q);
  const std::uint64_t expected = qrecover::testing::kMallocCounted ? 2U : 1U;
  EXPECT_EQ(snapshot().allocations - before.allocations, expected);
}

TEST(EstimationAlloc, HundredThousandSamplesAllocateNothing) {
  ImuMountingConfig mounting_config;
  mounting_config.yaw_deg = 90.0;
  mounting_config.roll_deg = 180.0;
  const ImuMounting mounting(mounting_config);
  AttitudeEstimator estimator;
  GyroBiasCalibratorConfig calibrator_config;
  calibrator_config.duration_s = 0.5;  // done within the 1 s of rest of each scenario
  GyroBiasCalibrator calibrator(calibrator_config);
  const Eigen::Matrix3d sensor_from_body = mounting.bodyFromSensor().transpose();
  std::uint64_t fused = 0;
  std::uint64_t boosted = 0;
  std::uint64_t done = 0;

  const Counts before = snapshot();
  // No GoogleTest macro inside the measured region: they may allocate.
  for (std::int64_t i = 0; i < 100'000; ++i) {
    // A 2 s scenario, fifty times over: rest, an impact (1.5 g and the collision flag, a clipped
    // gyro), recovery, repeated and out-of-order samples, a gap, a reset.
    const std::int64_t k = i % 2000;
    std::int64_t t_ns = i * 1'000'000;
    Eigen::Vector3d f_body(0.0, 0.0, -kGravity_m_s2);
    Eigen::Vector3d w_body(0.001, -0.002, 0.0005);
    bool flagged = false;
    bool gyro_clipped = false;
    if (k >= 1000 && k < 1200) {
      f_body.x() = 1.2 * kGravity_m_s2;
      w_body.y() = 3.0;
      flagged = k < 1100;
      gyro_clipped = k == 1050;
    }
    if (k == 1500) {
      t_ns -= 3'000'000;  // out of order
    }
    if (k == 1800) {
      t_ns += 500'000'000;  // a gap
    }
    const ImuSample sample = mounting.toBodySample(
        t_ns, sensor_from_body * f_body, sensor_from_body * w_body, k == 1120, gyro_clipped);
    const AttitudeEstimate& e = estimator.update(sample, flagged);
    fused += e.accel_fused ? 1U : 0U;
    boosted += e.boosted ? 1U : 0U;
    calibrator.addSample(sample);
    done += calibrator.done() ? 1U : 0U;
    if (k == 1999) {
      estimator.reset(calibrator.levelAttitude(), calibrator.bias());
      calibrator.reset();
    }
  }
  const Counts during = qrecover::testing::allocationsSince(before);
  EXPECT_EQ(during.allocations, 0U);
  EXPECT_EQ(during.deallocations, 0U);
  // Every path was taken.
  const AttitudeEstimate& e = estimator.estimate();
  EXPECT_GT(fused, 0U);
  EXPECT_GT(boosted, 0U);
  EXPECT_GT(done, 0U);
  EXPECT_GT(e.accel_rejected_samples, 0U);
  EXPECT_GT(e.gyro_clipped_samples, 0U);
  EXPECT_GT(e.accel_clipped_samples, 0U);
  EXPECT_GT(e.time_faults, 0U);
  EXPECT_GT(e.time_gaps, 0U);
}

}  // namespace
}  // namespace qrecover::estimation
