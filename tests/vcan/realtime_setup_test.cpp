// What qrecoverd asks of the kernel before its loop starts, checked against the kernel itself (a
// Debian kernel in the test VM: the host's container has no /dev/cpu_dma_latency): the CPU
// wake-up latency request holds at 0 while the process lives, and the memory setup leaves no
// warning on a kernel configured as the package configures it (systemd/sysctl.d).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <cstdint>
#include <string>

#include "realtime/RealtimeSetup.hpp"

namespace {

std::int32_t currentCpuLatencyTargetUs() {
  const int fd = open("/dev/cpu_dma_latency", O_RDONLY | O_CLOEXEC);
  std::int32_t value = -1;
  if (fd >= 0) {
    if (read(fd, &value, sizeof value) != static_cast<ssize_t>(sizeof value)) {
      value = -1;
    }
    close(fd);
  }
  return value;
}

TEST(RealtimeSetupOnDebianKernel, CpuWakeupLatencyIsHeldAtZero) {
  ASSERT_EQ(access("/dev/cpu_dma_latency", F_OK), 0) << "the test VM's kernel has PM QoS";
  EXPECT_GT(currentCpuLatencyTargetUs(), 0) << "nothing holds it before";
  EXPECT_EQ(qrecover::daemon::holdCpuWakeupLatency(0), "");
  EXPECT_EQ(currentCpuLatencyTargetUs(), 0);
}

TEST(RealtimeSetupOnDebianKernel, MemoryLockedWithoutHugePagesAndWithoutWarning) {
  qrecover::daemon::RealtimeOptions options;
  options.heap_prefault_bytes = 1 << 20;
  const qrecover::daemon::RealtimeStatus status = qrecover::daemon::lockProcessMemory(options);
  EXPECT_TRUE(status.memory_locked) << status.message;
  EXPECT_EQ(status.warning, "");
  EXPECT_EQ(prctl(PR_GET_THP_DISABLE, 0, 0, 0, 0), 1);
}

}  // namespace
