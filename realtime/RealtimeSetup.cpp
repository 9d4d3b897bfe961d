#include "realtime/RealtimeSetup.hpp"

#include <fcntl.h>
#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>

namespace qrecover::daemon {
namespace {

// Touches a stack region of `bytes` once so its pages are resident (with
// mlockall(MCL_FUTURE) they stay so): the loop's deepest call then faults nothing.
[[gnu::noinline]] void prefaultStack(std::size_t bytes) {
  constexpr std::size_t kChunk = 4096;
  volatile char buffer[kChunk];
  std::memset(const_cast<char*>(buffer), 0, kChunk);
  if (bytes > kChunk) {
    prefaultStack(bytes - kChunk);
  }
}

std::string describe(const char* what, int error) {
  return std::string(what) + ": " + std::strerror(error);
}

// A kernel setting that lets locked memory move, or "" if it is as the loop needs it.
std::string compactionWarning() {
  std::ifstream file("/proc/sys/vm/compact_unevictable_allowed");
  int allowed = 0;
  if (!(file >> allowed) || allowed == 0) {
    return "";
  }
  return "vm.compact_unevictable_allowed = 1: memory compaction may migrate the locked pages and "
         "the loop then takes a page fault; set it to 0 (systemd/sysctl.d/60-qrecoverd.conf)";
}

}  // namespace

RealtimeStatus lockProcessMemory(const RealtimeOptions& options) {
  RealtimeStatus status;
  // Keep freed memory in the process and never satisfy malloc with a fresh
  // mmap: what was prefaulted once stays mapped and locked.
  mallopt(M_TRIM_THRESHOLD, -1);
  mallopt(M_MMAP_MAX, 0);
  // No transparent huge pages: khugepaged collapsing the locked pages into huge ones (and
  // splitting them back) would make the loop fault on the range it is rewriting.
  if (prctl(PR_SET_THP_DISABLE, 1, 0, 0, 0) != 0) {
    status.warning = describe("PR_SET_THP_DISABLE", errno);
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    status.memory_locked = true;
  } else {
    status.message = describe("mlockall", errno);
  }
  // Grow the heap once and touch it, then give it back to malloc (not to the
  // kernel, see M_TRIM_THRESHOLD).
  if (options.heap_prefault_bytes > 0) {
    if (void* block = std::malloc(options.heap_prefault_bytes)) {
      std::memset(block, 0, options.heap_prefault_bytes);
      std::free(block);
    }
  }
  if (const std::string compaction = compactionWarning(); !compaction.empty()) {
    status.warning += (status.warning.empty() ? "" : "; ") + compaction;
  }
  status.ok = status.memory_locked || options.allow_non_realtime;
  return status;
}

std::string holdCpuWakeupLatency(std::int32_t microseconds) {
  // The request holds while the descriptor is open; it is never closed (the process's exit does).
  const int fd = open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    return describe("/dev/cpu_dma_latency", errno) + ": CPU wake-up latency not held";
  }
  if (write(fd, &microseconds, sizeof microseconds) != static_cast<ssize_t>(sizeof microseconds)) {
    const int error = errno;
    close(fd);
    return describe("writing /dev/cpu_dma_latency", error);
  }
  return "";
}

RealtimeStatus makeThreadRealtime(const RealtimeOptions& options) {
  RealtimeStatus status;
  std::string problems;
  if (options.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<std::size_t>(options.cpu), &set);
    const int error = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    status.pinned = error == 0;
    if (error != 0) {
      problems += describe(("pinning to CPU " + std::to_string(options.cpu)).c_str(), error) + "; ";
    }
  }
  sched_param param{};
  param.sched_priority = options.priority;
  const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  status.realtime = error == 0;
  if (error != 0) {
    problems +=
        describe(("SCHED_FIFO priority " + std::to_string(options.priority)).c_str(), error) +
        " (needs CAP_SYS_NICE or an RLIMIT_RTPRIO of at least the priority)";
  }
  prefaultStack(options.stack_prefault_bytes);
  status.ok = status.realtime || options.allow_non_realtime;
  status.message = problems;
  return status;
}

}  // namespace qrecover::daemon
