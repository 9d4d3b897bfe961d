// The DroneCAN receive path on any sequence of frames: the daemon's EscLink (its reassembler,
// the message decoders, the report bookkeeping) behind an in-process bus, polled as the loop
// polls it. Beside it a second reassembler built as the link builds its own sees the same frames,
// and every transfer it completes is decoded by the reference decoder
// (tests/support/DroneCanReference.hpp, bit by bit from the DSDL, nothing shared with the codec).
// Invariants:
//   - every frame gets exactly one reassembler outcome, and the mirror's outcomes are the link's;
//   - the production decoders agree with the reference on every completed transfer: the same
//     transfers decode, to the same values (floats bit for bit);
//   - after every poll each ESC's report holds the reference values of the latest esc.Status and
//     NodeStatus from its node id, and the link's counts of statuses, heartbeats, unknown nodes
//     and foreign masters are the reference's.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "can/dronecan/ArmingStatus.hpp"
#include "can/dronecan/EscStatus.hpp"
#include "can/dronecan/FrameId.hpp"
#include "can/dronecan/MessageCodec.hpp"
#include "can/dronecan/NodeStatus.hpp"
#include "can/dronecan/RawCommand.hpp"
#include "can/dronecan/TransferEncoder.hpp"
#include "can/esc/EscLink.hpp"
#include "can/memory/MemoryCanBus.hpp"
#include "tests/fuzz/FuzzInput.hpp"
#include "tests/support/DroneCanReference.hpp"

namespace {

using namespace qrecover;
namespace ref = qrecover::testing::reference;

constexpr std::array<dronecan::DataTypeDescriptor, 4> kTypes{
    dronecan::EscStatus::kDescriptor, dronecan::NodeStatus::kDescriptor,
    dronecan::RawCommand::kDescriptor, dronecan::ArmingStatus::kDescriptor};

// Mostly one of the ESCs' node ids, else any.
std::uint8_t sourceNode(std::uint8_t choice, fuzz::FuzzInput& in) {
  return (choice & 0x8U) != 0 ? static_cast<std::uint8_t>(20 + (choice >> 6))
                              : static_cast<std::uint8_t>(1 + (in.byte() % 127));
}

// Mostly frames of the types and nodes the link cares about (else almost every input would be
// an unknown type), sometimes any 29-bit identifier.
std::uint32_t frameId(fuzz::FuzzInput& in) {
  const std::uint8_t choice = in.byte();
  if ((choice & 0x7U) == 0) {
    return in.value<std::uint32_t>() & can::CanFrame::kExtendedIdMask;
  }
  const std::uint8_t node = sourceNode(choice, in);
  return *dronecan::composeMessageFrameId({.priority = static_cast<std::uint8_t>(in.byte() & 31U),
                                           .data_type_id = kTypes[(choice >> 4) % 4].data_type_id,
                                           .source_node_id = node});
}

// One well-formed transfer (tail bytes, toggles and CRC right) of a type the link registers,
// with a payload of any content and of any length up to the type's largest: random frames
// almost never complete a multi-frame transfer, so the decoders would see few esc.Status.
std::size_t transferFrames(fuzz::FuzzInput& in, std::span<can::CanFrame> out) {
  const std::uint8_t choice = in.byte();
  const dronecan::DataTypeDescriptor& type = kTypes[(choice >> 4) % 4];
  const dronecan::TransmitHeader header{.priority = static_cast<std::uint8_t>(in.byte() & 31U),
                                        .source_node_id = sourceNode(choice, in),
                                        .transfer_id = static_cast<std::uint8_t>(in.byte() & 31U)};
  std::array<std::uint8_t, dronecan::Reassembler::kMaxPayloadBytes> payload{};
  const std::size_t length = in.byte() % (type.max_payload_bytes + 1U);
  for (std::size_t k = 0; k < length; ++k) {
    payload[k] = in.byte();
  }
  return dronecan::encodeTransfer(type, header, std::span(payload).first(length), out);
}

// What the link must report, from the reference decoder's reading of the mirror's transfers.
struct Expected {
  std::array<std::optional<ref::EscStatus>, can::kMotorCount> status{};
  std::array<std::optional<ref::NodeStatus>, can::kMotorCount> node_status{};
  std::array<std::uint64_t, can::kMotorCount> status_count{};
  std::array<std::uint64_t, can::kMotorCount> node_status_count{};
  std::uint64_t unknown_node_frames = 0;
  std::uint64_t other_node_status = 0;
  std::uint64_t foreign_raw_commands = 0;
  std::uint64_t foreign_arming_status = 0;
};

std::size_t motorOf(const can::EscLinkConfig& config, std::uint8_t node_id) {
  for (std::size_t motor = 0; motor < can::kMotorCount; ++motor) {
    if (config.node_ids[motor] == node_id) {
      return motor;
    }
  }
  return can::kMotorCount;
}

// An esc.Status as the codec decoded it, or as the link reports it (the same field names), holds
// the reference's values.
template <class Status>
bool sameValues(const Status& got, const ref::EscStatus& want) {
  return got.error_count == want.error_count && ref::sameFloat(got.voltage_v, want.voltage_v) &&
         ref::sameFloat(got.current_a, want.current_a) &&
         ref::sameFloat(got.temperature_k, want.temperature_k) && got.rpm == want.rpm &&
         got.power_rating_pct == want.power_rating_pct && got.esc_index == want.esc_index;
}

// The production decoder of the transfer's type against the reference: the same verdict, the
// same values.
void checkDecoders(const dronecan::Transfer& transfer) {
  const auto payload = transfer.payload;
  switch (transfer.data_type_id) {
    case dronecan::EscStatus::kDataTypeId: {
      const auto got = dronecan::EscStatus::decode(payload);
      const auto want = ref::decodeEscStatus(payload);
      fuzz::require(got.has_value() == want.has_value());
      fuzz::require(!got || sameValues(*got, *want));
      break;
    }
    case dronecan::NodeStatus::kDataTypeId: {
      const auto got = dronecan::NodeStatus::decode(payload);
      const auto want = ref::decodeNodeStatus(payload);
      fuzz::require(got.has_value() == want.has_value());
      if (got) {
        fuzz::require(got->uptime_sec == want->uptime_s);
        fuzz::require(static_cast<std::uint8_t>(got->health) == want->health);
        fuzz::require(static_cast<std::uint8_t>(got->mode) == want->mode);
        fuzz::require(got->sub_mode == want->sub_mode);
        fuzz::require(got->vendor_specific_status_code == want->vendor_specific_status_code);
      }
      break;
    }
    case dronecan::RawCommand::kDataTypeId: {
      const auto got = dronecan::RawCommand::decode(payload);
      const auto want = ref::decodeRawCommand(payload);
      fuzz::require(got.has_value() == want.has_value());
      if (got) {
        fuzz::require(got->count == want->count);
        for (std::size_t i = 0; i < want->count; ++i) {
          fuzz::require(got->cmd[i] == want->cmd[i]);
        }
      }
      break;
    }
    case dronecan::ArmingStatus::kDataTypeId: {
      const auto got = dronecan::ArmingStatus::decode(payload);
      const auto want = ref::decodeArmingStatus(payload);
      fuzz::require(got.has_value() == want.has_value());
      fuzz::require(!got || got->status == *want);
      break;
    }
    default:
      fuzz::require(false);  // the mirror completes only the types the link registers
  }
}

// What the link does with a completed transfer (EscLink::accept), in the reference's words.
void expect(const can::EscLinkConfig& config, const dronecan::Transfer& transfer,
            Expected& expected) {
  const std::size_t motor = motorOf(config, transfer.source_node_id);
  switch (transfer.data_type_id) {
    case dronecan::EscStatus::kDataTypeId:
      if (const auto status = ref::decodeEscStatus(transfer.payload)) {
        if (motor == can::kMotorCount) {
          ++expected.unknown_node_frames;
        } else {
          expected.status[motor] = status;
          ++expected.status_count[motor];
        }
      }
      break;
    case dronecan::NodeStatus::kDataTypeId:
      if (const auto status = ref::decodeNodeStatus(transfer.payload)) {
        if (motor == can::kMotorCount) {
          ++expected.other_node_status;
        } else {
          expected.node_status[motor] = status;
          ++expected.node_status_count[motor];
        }
      }
      break;
    case dronecan::RawCommand::kDataTypeId:
      ++expected.foreign_raw_commands;
      break;
    case dronecan::ArmingStatus::kDataTypeId:
      ++expected.foreign_arming_status;
      break;
    default:
      break;
  }
}

void checkReports(const can::EscLink& link, const Expected& expected) {
  for (std::size_t motor = 0; motor < can::kMotorCount; ++motor) {
    const can::EscReport& report = link.report(motor);
    fuzz::require(report.status_count == expected.status_count[motor]);
    fuzz::require(report.status_seen == expected.status[motor].has_value());
    if (const auto& want = expected.status[motor]) {
      fuzz::require(sameValues(report, *want));
    }
    fuzz::require(report.node_status_count == expected.node_status_count[motor]);
    fuzz::require(report.node_status_seen == expected.node_status[motor].has_value());
    if (const auto& want = expected.node_status[motor]) {
      fuzz::require(report.uptime_s == want->uptime_s);
      fuzz::require(report.health == want->health);
      fuzz::require(report.mode == want->mode);
    }
    // A reboot needs a heartbeat that counted it; esc.Status restarts alone count none.
    fuzz::require(report.reboots <= report.node_status_count);
  }
  const can::EscLinkCounters& counters = link.counters();
  fuzz::require(counters.unknown_node_frames == expected.unknown_node_frames);
  fuzz::require(counters.other_node_status == expected.other_node_status);
  fuzz::require(counters.foreign_raw_commands == expected.foreign_raw_commands);
  fuzz::require(counters.foreign_arming_status == expected.foreign_arming_status);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::FuzzInput in(data, size);
  can::MemoryCanBus bus(2);
  can::MemoryCanBus::Port& daemon_port = bus.addPort();
  can::MemoryCanBus::Port& wire = bus.addPort();
  const can::EscLinkConfig config{};
  can::EscLink link(daemon_port, config);
  dronecan::Reassembler mirror = can::makeEscLinkReassembler(config);
  Expected expected;
  std::int64_t now_ns = 1'000'000'000;
  std::uint64_t frames_sent = 0;
  while (!in.empty()) {
    now_ns += static_cast<std::int64_t>(in.byte()) * 100'000;  // up to 25.5 ms apart
    bus.setTime(now_ns);
    // A burst is at most 8 frames: one poll takes them all.
    std::array<can::CanFrame, 8> frames{};
    const std::uint8_t mode = in.byte();
    std::size_t burst = 0;
    if ((mode & 0x3U) == 0) {
      burst = transferFrames(in, frames);
    } else {
      burst = 1U + mode % 8U;
      for (can::CanFrame& frame : std::span(frames).first(burst)) {
        frame.id = frameId(in);
        frame.dlc = static_cast<std::uint8_t>(in.byte() % 10);  // 9: an invalid DLC
        for (std::uint8_t& b : frame.data) {
          b = in.byte();
        }
      }
    }
    for (can::CanFrame& frame : std::span(frames).first(burst)) {
      if (wire.send(frame) != can::SendResult::kSent) {
        continue;
      }
      ++frames_sent;
      frame.timestamp_ns = now_ns;  // as the bus stamps it
      const dronecan::RxResult result = mirror.accept(frame);
      if (result.outcome == dronecan::RxOutcome::kTransferComplete) {
        checkDecoders(result.transfer);
        expect(config, result.transfer, expected);
      }
    }
    link.poll(now_ns);
    mirror.expire(now_ns);
    checkReports(link, expected);
  }
  link.poll(now_ns + 3'000'000'000);  // expire what is left
  mirror.expire(now_ns + 3'000'000'000);

  const dronecan::RxStats& rx = link.counters().rx;
  std::uint64_t outcomes = 0;
  for (const std::uint64_t n : rx.by_outcome) {
    outcomes += n;
  }
  fuzz::require(outcomes == rx.frames);
  fuzz::require(rx.frames == frames_sent);
  fuzz::require(rx.by_outcome == mirror.stats().by_outcome);
  fuzz::require(rx.timeouts == mirror.stats().timeouts);
  checkReports(link, expected);
  return 0;
}
