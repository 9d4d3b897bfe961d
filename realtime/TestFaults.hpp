#pragma once
// Ways to break the loop on purpose, for the tests that prove the overrun accounting, the
// systemd watchdog and the in-flight resume in the software-emulated VM. Set only from the
// --test-only-* command-line options, never from the configuration, and compiled in only where
// QRECOVER_TEST_HOOKS is 1: in qrecoverd-test-hooks (the CMake option of the same name), never in
// qrecoverd. Elsewhere the options are unknown, the faults stay zero and the loop has no code
// that would act on them.
#include <cstdint>

#ifndef QRECOVER_TEST_HOOKS
#define QRECOVER_TEST_HOOKS 0
#endif

namespace qrecover::daemon {

/// Whether this build has the test hooks (qrecoverd-test-hooks).
inline constexpr bool kTestHooks = QRECOVER_TEST_HOOKS != 0;

struct TestFaults {
  std::uint64_t stall_at_cycle = 0;  ///< 0: never; else sleep stall_ns in that cycle
  std::int64_t stall_ns = 0;
  std::int64_t burn_ns = 0;  ///< busy-wait this long in every cycle
  /// --test-only-resume-within-ms: how old the predecessor's flight-state file may be for an
  /// in-flight resume, and how long the resume waits for the IMU and the ESCs [ns]; 0: the
  /// shipped 1 s. For the test VM, where a restart takes seconds (software emulation).
  std::int64_t resume_within_ns = 0;
};

}  // namespace qrecover::daemon
