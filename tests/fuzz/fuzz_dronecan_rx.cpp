// The DroneCAN receive path on any sequence of frames: the daemon's EscLink (its reassembler,
// the message decoders, the report bookkeeping) behind an in-process bus, polled as the loop
// polls it. Invariants: every frame gets exactly one reassembler outcome, and a report's
// esc.Status count never exceeds the transfers that completed.
#include <cstddef>
#include <cstdint>

#include "can/dronecan/EscStatus.hpp"
#include "can/dronecan/FrameId.hpp"
#include "can/dronecan/NodeStatus.hpp"
#include "can/dronecan/RawCommand.hpp"
#include "can/esc/EscLink.hpp"
#include "can/memory/MemoryCanBus.hpp"
#include "tests/fuzz/FuzzInput.hpp"

namespace {

using namespace qrecover;

// Mostly frames of the types and nodes the link cares about (else almost every input would be
// an unknown type), sometimes any 29-bit identifier.
std::uint32_t frameId(fuzz::FuzzInput& in) {
  const std::uint8_t choice = in.byte();
  if ((choice & 0x7U) == 0) {
    return in.value<std::uint32_t>() & can::CanFrame::kExtendedIdMask;
  }
  constexpr std::uint16_t kTypes[] = {dronecan::EscStatus::kDescriptor.data_type_id,
                                      dronecan::NodeStatus::kDescriptor.data_type_id,
                                      dronecan::RawCommand::kDescriptor.data_type_id};
  const std::uint8_t node = (choice & 0x8U) != 0 ? static_cast<std::uint8_t>(20 + (choice >> 6))
                                                 : static_cast<std::uint8_t>(1 + (in.byte() % 127));
  return *dronecan::composeMessageFrameId({.priority = static_cast<std::uint8_t>(in.byte() & 31U),
                                           .data_type_id = kTypes[(choice >> 4) % 3],
                                           .source_node_id = node});
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::FuzzInput in(data, size);
  can::MemoryCanBus bus(2);
  can::MemoryCanBus::Port& daemon_port = bus.addPort();
  can::MemoryCanBus::Port& wire = bus.addPort();
  can::EscLink link(daemon_port, can::EscLinkConfig{});
  std::int64_t now_ns = 1'000'000'000;
  std::uint64_t frames_sent = 0;
  while (!in.empty()) {
    now_ns += static_cast<std::int64_t>(in.byte()) * 100'000;  // up to 25.5 ms apart
    bus.setTime(now_ns);
    const std::uint8_t burst = static_cast<std::uint8_t>(1 + in.byte() % 8);
    for (std::uint8_t i = 0; i < burst && !in.empty(); ++i) {
      can::CanFrame frame;
      frame.id = frameId(in);
      frame.dlc = static_cast<std::uint8_t>(in.byte() % 10);  // 9: an invalid DLC
      for (std::uint8_t& b : frame.data) {
        b = in.byte();
      }
      if (wire.send(frame) == can::SendResult::kSent) {
        ++frames_sent;
      }
    }
    link.poll(now_ns);
  }
  link.poll(now_ns + 3'000'000'000);  // expire what is left

  const dronecan::RxStats& rx = link.counters().rx;
  std::uint64_t outcomes = 0;
  for (const std::uint64_t n : rx.by_outcome) {
    outcomes += n;
  }
  fuzz::require(outcomes == rx.frames);
  fuzz::require(rx.frames <= frames_sent);
  std::uint64_t statuses = 0;
  for (std::size_t motor = 0; motor < can::kMotorCount; ++motor) {
    statuses += link.report(motor).status_count;
  }
  fuzz::require(statuses <= rx.count(dronecan::RxOutcome::kTransferComplete));
  return 0;
}
