// Proves that CollisionDetector::update() allocates nothing, through every path: quiet samples,
// the onset, an event in progress, clipping, the strong edge, the hold and re-arm, repeated and
// out-of-order samples, non-finite input, gaps and reset. A binary of its own because it replaces
// the global allocation functions (tests/support/AllocationCounter).
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <new>

#include "estimation/CollisionDetector.hpp"
#include "tests/support/AllocationCounter.hpp"

namespace qrecover::estimation {
namespace {

using Counts = qrecover::testing::AllocationCounts;

TEST(CollisionDetectorAlloc, CounterSeesAllocations) {
  // Guards against a replacement that is silently not linked in.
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

TEST(CollisionDetectorAlloc, HundredThousandSamplesAllocateNothing) {
  CollisionDetectorConfig config;
  config.imu_position_m = Eigen::Vector3d(0.02, -0.03, -0.01);
  CollisionDetector detector(config);
  constexpr double kMass = 0.536;
  const double hover_n = kMass * kGravity_m_s2;
  std::uint64_t detected = 0;
  std::uint64_t strong = 0;

  const Counts before = qrecover::testing::threadAllocationCounts();
  // No GoogleTest macro inside the measured region: they may allocate.
  for (std::int64_t i = 0; i < 100'000; ++i) {
    // 1 s cycles: hover, an impact of 20 g for 15 ms at 200 ms (clipped at its top), a second
    // at 400 ms, repeated and out-of-order samples, a NaN, a gap, a reset.
    const std::int64_t k = i % 1000;
    std::int64_t t_ns = i * 1'000'000;
    const double roll = 0.5 * std::sin(static_cast<double>(i) * 1e-2);
    const Eigen::Quaterniond q(Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
    const Eigen::Vector3d rate(0.5 * std::cos(static_cast<double>(i) * 1e-2), 0.0, 0.0);
    double push = 0.0;
    if ((k >= 200 && k < 215) || (k >= 400 && k < 410)) {
      push = 20.0 * kGravity_m_s2 * std::sin(3.14159 * static_cast<double>(k % 200) / 15.0);
    }
    ImuSample s;
    s.accel_m_s2 = Eigen::Vector3d(0.0, 0.0, -hover_n / kMass) +
                   q.conjugate() * Eigen::Vector3d(-push, 0.0, 0.0);
    s.accel_clipped = push > 16.0 * kGravity_m_s2;
    if (k == 600) {
      t_ns -= 5'000'000;  // out of order
    } else if (k == 601) {
      s.accel_m_s2.x() = std::numeric_limits<double>::quiet_NaN();
    } else if (k >= 700 && k < 730) {
      continue;  // a 30 ms gap
    }
    s.time_ns = t_ns;
    const CollisionState& st = detector.update(s, q, rate, hover_n);
    if (k == 650) {
      detector.update(s, q, rate, hover_n);  // repeated
    }
    if (k == 800 && (i / 1000) % 2 == 1) {
      detector.update(s, q, rate, hover_n);
      detector.reset();
    }
    detected += st.detected ? 1U : 0U;
    strong += st.became_strong ? 1U : 0U;
  }
  const Counts used = qrecover::testing::allocationsSince(before);

  EXPECT_EQ(used.allocations, 0U);
  EXPECT_EQ(used.deallocations, 0U);
  EXPECT_EQ(detected, 200U);  // two impacts per cycle
  EXPECT_GT(strong, 0U);
  EXPECT_GT(detector.state().clipped_samples, 0U);
  EXPECT_GT(detector.state().time_faults, 0U);
  EXPECT_GT(detector.state().invalid_inputs, 0U);
}

}  // namespace
}  // namespace qrecover::estimation
