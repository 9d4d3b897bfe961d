#pragma once
// Puts the calling thread into real-time shape before its loop starts:
// SCHED_FIFO at the configured priority, pinned to a CPU, all memory locked,
// stack and heap prefaulted so that the loop takes no page fault later.
#include <cstdint>
#include <string>

namespace qrecover::daemon {

struct RealtimeOptions {
  int priority = 80;                ///< SCHED_FIFO priority [1, 99]
  int cpu = -1;                     ///< CPU to pin to, -1 for none
  bool allow_non_realtime = false;  ///< go on without SCHED_FIFO/mlockall (tests, demo)
  std::size_t stack_prefault_bytes = 256 * 1024;
  std::size_t heap_prefault_bytes = 8 * 1024 * 1024;
};

struct RealtimeStatus {
  bool ok = false;        ///< the loop may run
  bool realtime = false;  ///< SCHED_FIFO was granted
  bool memory_locked = false;
  bool pinned = false;
  std::string message;  ///< what was refused and why, for the journal
  std::string
      warning;  ///< what was granted but will not hold as well as it should, for the journal
};

/// Locks memory, turns transparent huge pages off and tunes malloc for the whole process (call
/// once, early). Warns when the kernel may still move locked pages (memory compaction).
RealtimeStatus lockProcessMemory(const RealtimeOptions& options);

/// Asks the kernel's PM QoS for a CPU wake-up latency of `microseconds` (0: no deep C-states) for
/// as long as the process lives, by holding /dev/cpu_dma_latency open: an idle loop CPU in a deep
/// sleep state takes tens to hundreds of microseconds to wake for the next period. Returns "" or
/// what failed, for the journal (a missing device is not fatal: VMs and containers lack it).
std::string holdCpuWakeupLatency(std::int32_t microseconds);

/// Makes the calling thread the real-time one. Without SCHED_FIFO the result
/// is not ok unless options.allow_non_realtime.
RealtimeStatus makeThreadRealtime(const RealtimeOptions& options);

}  // namespace qrecover::daemon
