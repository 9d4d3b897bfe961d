#pragma once
// qrecover-emu's CAN faults on the kernel's interface (emu::FaultHooks): error frames written
// with CAN_ERR_FLAG on a raw socket (vcan loops them back to every socket whose
// CAN_RAW_ERR_FILTER takes their class, as a controller's driver would report them), the
// interface set down and up (SIOCSIFFLAGS, as `ip link set` does; needs CAP_NET_ADMIN), and a
// flood of priority-0 frames from a babbling node that keeps the interface's transmit queue full
// (on vcan a qdisc with a rate, e.g. tbf, stands for the bus's bandwidth: without one the queue
// never fills), from a thread of its own that refills the queue as soon as it can while it lasts.
// The daemon's side of a script (setpoint_stop, loop_stall) is not played here.
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "tools/emulator/FaultInjector.hpp"

namespace qrecover::emu {

struct EmuCanFaultCounters {
  std::uint64_t error_frames_sent = 0;
  std::uint64_t error_frames_failed = 0;
  std::uint64_t link_changes = 0;
  std::uint64_t flood_frames_sent = 0;
  std::uint64_t flood_frames_refused = 0;  ///< the queue was full: the flood saturates it
};

class EmuCanFaults final : public FaultHooks {
 public:
  /// A priority-0 DroneCAN message of a type no ESC, and no filter of the daemon, takes.
  static constexpr std::uint32_t kFloodFrameId = (20000U << 8U) | 100U;

  explicit EmuCanFaults(std::string interface);
  ~EmuCanFaults() override;
  EmuCanFaults(const EmuCanFaults&) = delete;
  EmuCanFaults& operator=(const EmuCanFaults&) = delete;

  bool canErrorFrames(int count) noexcept override;
  bool canLink(bool up) noexcept override;
  bool canFlood(std::int64_t duration_ns) noexcept override;
  bool stopSetpoints() noexcept override { return false; }
  bool stallLoop(std::int64_t /*duration_ns*/) noexcept override { return false; }

  /// What was injected so far (the flood's counts once it has ended).
  [[nodiscard]] EmuCanFaultCounters counters() const noexcept;

 private:
  /// A raw socket bound to the interface, opened again after the link went down.
  static int openSocket(const std::string& interface) noexcept;
  void closeSocket() noexcept;
  void stopFlood() noexcept;
  /// The flood's thread: writes frames until the queue refuses one, yields the CPU, again,
  /// for `duration_ns` from its own start (a loaded machine may start it late).
  void flood(int fd, std::int64_t duration_ns) noexcept;

  std::string interface_;
  int fd_ = -1;
  EmuCanFaultCounters counters_;
  std::thread flooder_;
  std::atomic<bool> stop_flood_{false};
  std::atomic<std::uint64_t> flood_sent_{0};
  std::atomic<std::uint64_t> flood_refused_{0};
};

}  // namespace qrecover::emu
