// The real-time shell's promise, proved on the real I/O path: qrecoverd's
// own loop (RealtimeLoop + LoopCore + ImuPipeline over SpidevBus + EscLink +
// SocketCanTransport) runs on vcan against qrecover-emu's ESCs and its
// ICM-42688-P served as spidev (CUSE), armed, for thousands of cycles after a
// warm-up, and in that window its thread
//   - makes no system call outside the allow-list (its CAN I/O, its SPI
//     ioctl and its sleep): a seccomp filter on the loop thread traps any other;
//   - allocates nothing: malloc and operator new are counted per thread;
//   - takes no page fault: the thread's minflt/majflt stay put.
// A binary of its own because it replaces the global allocation functions
// (tests/support/AllocationCounter).
#include <gtest/gtest.h>
#include <linux/audit.h>
#include <linux/filter.h>
#include <linux/seccomp.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <ucontext.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <sstream>
#include <thread>

#include "can/SocketCanTransport.hpp"
#include "can/dronecan/EscStatus.hpp"
#include "can/dronecan/NodeStatus.hpp"
#include "can/dronecan/RawCommand.hpp"
#include "can/esc/EscLink.hpp"
#include "can/esc/EscLinkFromConfig.hpp"
#include "config/ConfigLoader.hpp"
#include "daemon/core/ImuPipeline.hpp"
#include "daemon/core/LoopCore.hpp"
#include "realtime/MonotonicClock.hpp"
#include "realtime/RealtimeLoop.hpp"
#include "realtime/RealtimeSetup.hpp"
#include "realtime/RingSink.hpp"
#include "spi/SpidevBus.hpp"
#include "tests/support/AllocationCounter.hpp"
#include "tests/support/PageFaultSampler.hpp"
#include "tests/support/ShippedFiles.hpp"
#include "tests/support/Subprocess.hpp"
#include "tests/support/VcanLink.hpp"

namespace {

using namespace std::chrono_literals;
using namespace qrecover;

// ---- the system-call allow-list -------------------------------------------
// The loop's I/O (SocketCAN: sendto/write, recvmsg/recvfrom/read; spidev:
// ioctl SPI_IOC_MESSAGE) and its sleep; rt_sigreturn lets the trap handler
// below return. Everything else is trapped, recorded and answered with ENOSYS.
constexpr std::array<int, 9> kAllowed{SYS_clock_nanosleep, SYS_sendto,   SYS_sendmsg, SYS_write,
                                      SYS_recvmsg,         SYS_recvfrom, SYS_read,    SYS_ioctl,
                                      SYS_rt_sigreturn};

std::atomic<int> trapped_count{0};
std::array<std::atomic<int>, 16> trapped_numbers{};

void onSigsys(int, siginfo_t* info, void* context) {
  const int n = trapped_count.fetch_add(1);
  if (n < static_cast<int>(trapped_numbers.size())) {
    trapped_numbers[static_cast<std::size_t>(n)].store(info->si_syscall);
  }
  auto* uc = static_cast<ucontext_t*>(context);
  uc->uc_mcontext.gregs[REG_RAX] = -ENOSYS;
}

bool installAllowList() {
  std::array<sock_filter, 4 + 2 * kAllowed.size() + 1> program{};
  std::size_t i = 0;
  auto statement = [&](std::uint16_t code, std::uint32_t k) {
    program[i++] = sock_filter{code, 0, 0, k};
  };
  statement(BPF_LD | BPF_W | BPF_ABS, offsetof(seccomp_data, arch));
  program[i++] = sock_filter{BPF_JMP | BPF_JEQ | BPF_K, 1, 0, AUDIT_ARCH_X86_64};
  statement(BPF_RET | BPF_K, SECCOMP_RET_TRAP);
  statement(BPF_LD | BPF_W | BPF_ABS, offsetof(seccomp_data, nr));
  for (const int nr : kAllowed) {
    program[i++] = sock_filter{BPF_JMP | BPF_JEQ | BPF_K, 0, 1, static_cast<std::uint32_t>(nr)};
    statement(BPF_RET | BPF_K, SECCOMP_RET_ALLOW);
  }
  statement(BPF_RET | BPF_K, SECCOMP_RET_TRAP);
  sock_fprog fprog{static_cast<unsigned short>(i), program.data()};
  if (prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) != 0) {
    return false;
  }
  // Without SECCOMP_FILTER_FLAG_TSYNC the filter binds this thread only.
  return syscall(SYS_seccomp, SECCOMP_SET_MODE_FILTER, 0, &fprog) == 0;
}

// ---- the loop thread's page faults, read from another thread --------------
struct Faults {
  long minor = -1, major = -1;
};
Faults faultsOf(pid_t tid) {
  const std::string path = "/proc/self/task/" + std::to_string(tid) + "/stat";
  std::array<char, 1024> buffer{};
  std::FILE* file = std::fopen(path.c_str(), "r");
  if (file == nullptr) {
    return {};
  }
  const std::size_t length = std::fread(buffer.data(), 1, buffer.size() - 1, file);
  std::fclose(file);
  const std::string text(buffer.data(), length);
  // Fields after the ")" closing comm: state(3) ppid pgrp session tty tpgid flags minflt(10)
  // cminflt majflt(12).
  std::istringstream rest(text.substr(text.rfind(')') + 2));
  std::string field;
  Faults f;
  for (int index = 3; rest >> field; ++index) {
    if (index == 10) {
      f.minor = std::stol(field);
    } else if (index == 12) {
      f.major = std::stol(field);
      break;
    }
  }
  return f;
}

struct Probe {
  std::atomic<bool> armed_window{false};
  std::atomic<pid_t> tid{0};
  std::atomic<bool> seccomp_ok{false};
  qrecover::testing::AllocationCounts allocations_at_warmup;  // written and read on the loop thread
  std::atomic<std::uint64_t> allocations_in_window{~0ULL};
};

void afterWarmup(void* context) {
  auto* probe = static_cast<Probe*>(context);
  probe->tid.store(static_cast<pid_t>(syscall(SYS_gettid)));
  probe->seccomp_ok.store(installAllowList());
  probe->allocations_at_warmup = qrecover::testing::threadAllocationCounts();
  probe->armed_window.store(true);
}

TEST(RealtimeLoopOnVcan, NoSyscallOutsideAllowListNoAllocationNoPageFault) {
  if (!qrecover::testing::VcanLink::available()) {
    GTEST_SKIP() << "needs vcan: run in tools/vm-run";
  }
  qrecover::testing::VcanLink link("vcrtloop0");
  {  // the counter is linked in and sees an allocation on this thread
    const auto before = qrecover::testing::threadAllocationCounts();
    auto* volatile probe_allocation = new int(1);
    delete probe_allocation;
    ASSERT_EQ(qrecover::testing::allocationsSince(before).allocations, 1U);
  }
  const auto dir = std::filesystem::temp_directory_path() / "qrecover-rt-loop-test";
  std::filesystem::create_directories(dir);
  const std::string config_path = (dir / "qrecoverd.toml").string();
  std::ofstream(config_path) << "[can]\ninterface = \"vcrtloop0\"\n"
                             << "[esc]\nstatus_timeout_ms = 500\n"
                             << qrecover::testing::shippedGuardTableToml()
                             << "[imu]\nspi_device = \"/dev/spidev-qrt-" << getpid() << "\"\n"
                             << "gyro_calibration_s = 0.3\n";
  const auto loaded = config::loadFile(config_path);
  ASSERT_TRUE(loaded.ok());
  const config::Config& cfg = *loaded.config;

  qrecover::testing::Subprocess emulator({QRECOVER_EMU_PATH, "--config", config_path},
                                         (dir / "emu.log").string());
  ASSERT_TRUE(emulator.waitForOutput("ready on", 20s)) << emulator.output();

  // Everything the daemon sets up before its loop, in the same order.
  daemon::RealtimeOptions rt;
  rt.priority = cfg.loop.priority;
  rt.cpu = cfg.loop.cpu;
  rt.allow_non_realtime = true;
  const daemon::RealtimeStatus memory = daemon::lockProcessMemory(rt);
  ASSERT_TRUE(memory.memory_locked);
  // tools/vm-run applies the package's sysctl file, as the vehicle does.
  EXPECT_EQ(memory.warning, "");
  std::string error;
  auto transport = can::SocketCanTransport::open(cfg.can.interface, {}, &error);
  ASSERT_TRUE(transport) << error;
  const std::array<std::uint16_t, 3> wanted{dronecan::EscStatus::kDescriptor.data_type_id,
                                            dronecan::NodeStatus::kDescriptor.data_type_id,
                                            dronecan::RawCommand::kDescriptor.data_type_id};
  ASSERT_TRUE(transport->setDataTypeFilter(wanted));
  can::EscLink esc(*transport, can::escLinkConfigFrom(cfg));
  rt::SpscRing<daemon::Command> commands(64);
  rt::SpscRing<daemon::Record> records(1 << 16);
  daemon::RingSink sink(records);
  daemon::MonotonicClock clock;
  auto imu_bus = spi::SpidevBus::open(cfg.imu.spi_device, cfg.imu.spi_mode,
                                      static_cast<std::uint32_t>(cfg.imu.spi_speed_hz), &error);
  ASSERT_TRUE(imu_bus) << error;
  daemon::ImuPipeline imu(*imu_bus, daemon::imuPipelineConfigFrom(cfg));
  daemon::LoopCore core(daemon::loopCoreConfigFrom(cfg), clock, imu, esc, commands, sink);

  constexpr std::uint64_t kWarmupCycles = 1500;
  Probe probe;
  daemon::LoopHooks hooks{kWarmupCycles, &afterWarmup, &probe};
  daemon::RealtimeLoop<daemon::LoopCore> loop(core, 1'000'000, {}, hooks);
  std::atomic<bool> stop{false};
  std::atomic<bool> loop_done{false};

  struct sigaction action {};
  action.sa_sigaction = &onSigsys;
  action.sa_flags = SA_SIGINFO;
  sigaction(SIGSYS, &action, nullptr);

  std::thread loop_thread([&] {
    daemon::makeThreadRealtime(rt);
    loop.run(stop);
    // The window ends with run(): the shutdown's sends are inside it too.
    probe.allocations_in_window.store(
        qrecover::testing::allocationsSince(probe.allocations_at_warmup).allocations);
    loop_done.store(true);
    // The filter stays on this thread for good, and exiting a thread takes
    // system calls outside the list (exit, munmap, futex): park it in an
    // allowed sleep instead; the process's exit ends it.
    for (;;) {
      daemon::sleepUntil(daemon::monotonicNowNs() + 3'600'000'000'000);
    }
  });

  // Arm once the ESCs report, so the window covers the armed path (idle
  // commands, broadcasts at their rates, status tracking).
  bool armed = false;
  for (int attempt = 0; attempt < 100 && !armed; ++attempt) {
    std::this_thread::sleep_for(100ms);
    daemon::Command arm;
    arm.kind = daemon::CommandKind::kArm;
    arm.request_id = static_cast<std::uint32_t>(attempt + 1);
    commands.tryPush(arm);
    daemon::Record record;
    while (records.tryPop(record)) {
      armed = armed || (record.kind == daemon::Record::Kind::kCycle &&
                        record.cycle.state == daemon::VehicleState::kArmed);
    }
  }
  for (int waited = 0; !probe.armed_window.load(); ++waited) {
    ASSERT_LT(waited, 3000) << "the loop did not reach its warm-up: " << loop.cycles() << " cycles";
    std::this_thread::sleep_for(10ms);
  }
  // Says where a fault happened if one does (the counters below say only that one did).
  qrecover::testing::PageFaultSampler fault_sampler(probe.tid.load());
  const Faults before = faultsOf(probe.tid.load());
  const std::uint64_t window_start = loop.cycles();
  for (int waited = 0; loop.cycles() < window_start + 5000; ++waited) {
    if (waited > 3000) {
      stop.store(true);
      loop_thread.detach();
      FAIL() << "the loop stalled in the window at " << loop.cycles() << " cycles; trapped "
             << trapped_count.load();
    }
    std::this_thread::sleep_for(20ms);
    daemon::Record record;
    while (records.tryPop(record)) {  // keep the ring from overflowing
    }
  }
  const Faults after = faultsOf(probe.tid.load());
  stop.store(true);
  while (!loop_done.load()) {
    std::this_thread::sleep_for(10ms);
  }
  loop_thread.detach();

  EXPECT_TRUE(armed) << "the loop never armed: the window did not cover the armed path";
  ASSERT_TRUE(probe.seccomp_ok.load()) << "could not install the seccomp allow-list";
  std::string numbers;
  for (int i = 0; i < std::min<int>(trapped_count.load(), 16); ++i) {
    numbers += " " + std::to_string(trapped_numbers[static_cast<std::size_t>(i)].load());
  }
  EXPECT_EQ(trapped_count.load(), 0) << "system calls outside the allow-list:" << numbers;
  EXPECT_EQ(probe.allocations_in_window.load(), 0U);
  ASSERT_GE(before.minor, 0);
  EXPECT_EQ(after.minor - before.minor, 0)
      << "minor page faults in the loop:"
      << (fault_sampler.ok() ? qrecover::testing::PageFaultSampler::describe(fault_sampler.faults())
                             : " (no sampler: " + fault_sampler.error() + ")");
  EXPECT_EQ(after.major - before.major, 0) << "major page faults in the loop";
  EXPECT_GE(loop.cycles(), window_start + 5000);
  // The window covered the IMU path: the sensor was read and the estimate was valid.
  EXPECT_EQ(imu.view().status, daemon::ImuStatus::kReady);
  EXPECT_GT(imu.view().samples_total, 5000U);
  emulator.signal(SIGTERM);
  emulator.wait(5s);
  std::filesystem::remove_all(dir);
}

}  // namespace
