#pragma once
// The loop's side of the in-process CAN bus with the CAN faults of a fault script, as
// SocketCanTransport reports them on a kernel (can/SocketCanTransport.hpp): an interface that is
// down (sends refused with kInterfaceDown, nothing received, one link loss counted, and one
// reopen once it is up again), error frames on the bus (counted by class, never returned as
// data), and a flood that keeps the transmit queue full (sends dropped with kDroppedQueueFull).
// Without a fault it passes everything through: the simulation is the same as without it.
#include <cstdint>

#include "can/CanTransport.hpp"

namespace qrecover::emu {

class FaultyCanTransport final : public can::CanTransport {
 public:
  explicit FaultyCanTransport(can::CanTransport& inner) noexcept : inner_(inner) {}

  /// The time the flood's end is judged against [ns].
  void setTime(std::int64_t now_ns) noexcept { now_ns_ = now_ns; }
  /// `count` bus-error frames (a protocol violation seen by the controller) arrive.
  void addErrorFrames(int count) noexcept;
  void setLinkUp(bool up) noexcept;
  /// Every send is dropped as on a full queue until `until_ns`.
  void floodUntil(std::int64_t until_ns) noexcept { flood_until_ns_ = until_ns; }

  can::SendResult send(const can::CanFrame& frame) noexcept override;
  bool receive(can::CanFrame& frame) noexcept override;
  const can::TransportCounters& counters() const noexcept override;

 private:
  can::CanTransport& inner_;
  bool up_ = true;
  std::int64_t now_ns_ = 0;
  std::int64_t flood_until_ns_ = 0;
  can::TransportCounters added_{};  // what the faults added to the inner transport's counts
  mutable can::TransportCounters merged_{};
};

}  // namespace qrecover::emu
