// Proves that LoopCore::step() allocates nothing: after construction and a warm-up, 100,000
// steps through every path (arm, setpoints, stream timeout, FAILSAFE, kill, disarm, an ESC
// reboot, a foreign master and the silence it imposes, broadcasts) make no call to operator new
// or malloc. A binary of its
// own because it replaces the global allocation functions (tests/support/AllocationCounter).
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>

#include "tests/core/LoopHarness.hpp"
#include "tests/core/ModelImu.hpp"
#include "tests/support/AllocationCounter.hpp"

namespace qrecover::daemon::test {
namespace {

/// Counts what it is given; keeps nothing (a vector would allocate).
class CountingSink final : public OutputSink {
 public:
  void publish(const Record& record) noexcept override {
    if (record.kind == Record::Kind::kCycle) {
      ++cycles;
      listening_cycles += record.cycle.bus_listening ? 1U : 0U;
      last_state = record.cycle.state;
    } else {
      ++events;
      states_seen |= 1U << static_cast<unsigned>(record.event.to);
    }
  }
  std::uint64_t cycles = 0;
  std::uint64_t events = 0;
  std::uint64_t listening_cycles = 0;  ///< cycles the core sent nothing (listen before talking)
  unsigned states_seen = 0;
  VehicleState last_state = VehicleState::kDisarmed;
};

using Counts = qrecover::testing::AllocationCounts;
Counts snapshot() {
  return qrecover::testing::threadAllocationCounts();
}

TEST(LoopCoreAlloc, CounterSeesAllocations) {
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
  EXPECT_EQ(snapshot().deallocations - before.deallocations, expected);
}

TEST(LoopCoreAlloc, HundredThousandStepsAllocateNothing) {
  // With the real IMU stage: the driver reads the register model's FIFO every cycle and the
  // estimator integrates every sample.
  // The production listen window: the foreign master below silences the disarmed core.
  auto harness =
      std::make_unique<LoopHarness<CountingSink, ModelImu>>(benchConfig(), /*listen_first=*/true);
  LoopHarness<CountingSink, ModelImu>& h = *harness;
  int warmup = 0;
  while (
      (h.core().imu().status != ImuStatus::kReady || h.link().counters().raw_commands_sent == 0) &&
      warmup < 5000) {
    h.step();  // warm-up: the sensor brought up, the gyro bias measured, the bus heard quiet
    ++warmup;
  }
  ASSERT_EQ(h.core().imu().status, ImuStatus::kReady);
  const std::uint64_t listened_in_warmup = h.sink().listening_cycles;

  constexpr std::int64_t kSteps = 100'000;
  const Counts before = snapshot();
  // No GoogleTest macro inside the measured region: they may allocate.
  for (std::int64_t i = 0; i < kSteps; ++i) {
    // A 10 s scenario, ten times over: arm, a setpoint stream that stops (FAILSAFE), disarm,
    // arm, an ESC reboot, kill, disarm, a foreign master, overruns.
    const std::int64_t t_ms = i % 10'000;
    if (t_ms == 0) {
      h.send(CommandKind::kArm, 1);
    } else if (t_ms >= 100 && t_ms < 1'100 && t_ms % 20 == 0) {
      h.sendSetpoint(0.4F, 2);
    } else if (t_ms == 2'000) {
      h.send(CommandKind::kDisarm, 3);
    } else if (t_ms == 2'500) {
      h.send(CommandKind::kArm, 4);
    } else if (t_ms == 4'000) {
      h.esc(2).reboot(h.clock().nowNs());
    } else if (t_ms == 5'000) {
      h.send(CommandKind::kKill, 5);
    } else if (t_ms == 5'100) {
      h.send(CommandKind::kArm, 6);  // refused: killed
    } else if (t_ms == 6'000) {
      h.send(CommandKind::kDisarm, 7);
    } else if (t_ms == 7'000) {
      h.foreign().sendRawCommand();
      h.core().setShellCounters(static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(i));
    } else if (t_ms == 7'100) {
      h.send(CommandKind::kArm, 8);  // refused: foreign master
    }
    h.step();
  }
  const Counts after = snapshot();

  EXPECT_EQ(after.allocations - before.allocations, 0U);
  EXPECT_EQ(after.deallocations - before.deallocations, 0U);
  EXPECT_EQ(h.sink().cycles, static_cast<std::uint64_t>(kSteps + warmup));
  EXPECT_GT(h.sink().events, 0U);
  // Every state was reached, so every path of step() ran inside the measured region.
  EXPECT_EQ(h.sink().states_seen, 0b1111U);
  // One RawCommand a cycle, except while it listened: in the warm-up, and ten times for 1.1 s
  // after the foreign RawCommand (stamped with the bus's time, one period before the cycle that
  // reads it).
  const std::uint64_t listened = h.sink().listening_cycles - listened_in_warmup;
  EXPECT_EQ(listened, 10U * 1'099U);
  EXPECT_EQ(h.link().counters().raw_commands_sent + h.sink().listening_cycles,
            static_cast<std::uint64_t>(kSteps + warmup));
  EXPECT_GT(h.core().imu().samples_total, static_cast<std::uint64_t>(kSteps) * 9U / 10U);
}

}  // namespace
}  // namespace qrecover::daemon::test
