#pragma once
// The CAN interface the ESC link, the emulator and the bench tool are written
// against (ArduPilot's AP_HAL::CANIface in spirit): SocketCanTransport is the
// Linux backend, MemoryCanBus the in-process one for deterministic tests.
// Non-blocking and allocation-free: the real-time loop calls it every cycle.
#include <array>
#include <cstddef>
#include <cstdint>

#include "can/CanFrame.hpp"

namespace qrecover::can {

enum class SendResult : std::uint8_t {
  kSent,
  kDroppedQueueFull,  ///< ENOBUFS/EAGAIN: dropped, never retried (no stale motor commands).
  kInterfaceDown,     ///< the link is down; the transport tries to reopen it.
  kError,             ///< any other failure (counted).
};

/// Classes of CAN error frames (linux/can/error.h), counted separately.
enum class CanErrorClass : std::uint8_t {
  kTxTimeout,
  kLostArbitration,
  kController,  ///< controller problems, e.g. error-passive, rx/tx overflow
  kProtocol,
  kTransceiver,
  kNoAck,
  kBusOff,
  kBusError,
  kRestarted,
  kCount,
};

/// Controller problems an error frame of class kController reports in data[1]
/// (CAN_ERR_CRTL_*), counted separately: they tell a saturated receive FIFO
/// from a controller that is losing the bus.
enum class CanControllerProblem : std::uint8_t {
  kRxOverflow,
  kTxOverflow,
  kRxWarning,  ///< receive error counter reached the warning level (96)
  kTxWarning,
  kRxPassive,  ///< receive error counter reached error-passive (128)
  kTxPassive,
  kActive,  ///< recovered to error-active
  kCount,
};

struct TransportCounters {
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_received = 0;
  std::uint64_t tx_dropped_queue_full = 0;  ///< ENOBUFS / EAGAIN on send
  std::uint64_t tx_dropped_link_down = 0;   ///< send while the interface was down
  std::uint64_t tx_errors = 0;              ///< other send failures
  std::uint64_t rx_errors = 0;              ///< failed reads
  std::uint64_t rx_kernel_drops = 0;        ///< SO_RXQ_OVFL: frames the kernel dropped for us
  std::uint64_t link_losses = 0;            ///< the interface was found down or gone
  std::uint64_t reopens = 0;                ///< the interface went down and was reopened
  std::uint64_t error_frames_received = 0;  ///< error frames taken in (each once)
  /// Error frames by class: a frame with several class bits counts in each.
  std::array<std::uint64_t, static_cast<std::size_t>(CanErrorClass::kCount)> error_frames{};
  /// kController error frames by the problems their data[1] reports.
  std::array<std::uint64_t, static_cast<std::size_t>(CanControllerProblem::kCount)>
      controller_problems{};
};

class CanTransport {
 public:
  virtual ~CanTransport() = default;
  /// Sends one frame now or drops it; never blocks, never queues in user space.
  virtual SendResult send(const CanFrame& frame) noexcept = 0;
  /// Takes one received data frame if there is one (error frames are counted,
  /// not returned); its timestamp_ns is the kernel's receive time converted to
  /// CLOCK_MONOTONIC [ns], the clock the loop runs on.
  virtual bool receive(CanFrame& frame) noexcept = 0;
  virtual const TransportCounters& counters() const noexcept = 0;
};

}  // namespace qrecover::can
