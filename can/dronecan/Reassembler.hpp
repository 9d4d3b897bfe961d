#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "can/CanFrame.hpp"
#include "can/dronecan/DataType.hpp"
#include "can/dronecan/FrameId.hpp"
#include "can/dronecan/TailByte.hpp"

namespace qrecover::dronecan {

/// A message transfer put back together from its frames.
struct Transfer {
  std::uint16_t data_type_id = 0;
  std::uint8_t source_node_id = 0;
  std::uint8_t transfer_id = 0;
  std::uint8_t priority = 0;
  /// Receive time of its first frame [ns, monotonic].
  std::int64_t timestamp_ns = 0;
  /// The payload, CRC removed. Points into the Reassembler: valid until its next accept().
  std::span<const std::uint8_t> payload;
};

/// What accept() did with one frame. Every frame gets exactly one outcome.
enum class RxOutcome : std::uint8_t {
  kAccepted,            ///< Part of a multi-frame transfer still under way.
  kTransferComplete,    ///< Completed a transfer; RxResult::transfer holds it.
  kMalformed,           ///< DLC 0 or above 8, id wider than 29 bits, or a first frame too short.
  kServiceFrame,        ///< A service request or response: not supported.
  kAnonymousFrame,      ///< An anonymous message: not supported.
  kUnknownType,         ///< A data type the owner did not register.
  kMissingStart,        ///< A continuation frame without a transfer under way.
  kToggleError,         ///< The toggle bit is not the expected one (lost or repeated frame).
  kTransferIdMismatch,  ///< A continuation frame of another transfer than the one under way.
  kCrcMismatch,         ///< The last frame arrived but the transfer CRC does not match.
  kPayloadTooLong,      ///< More payload than the type's max_payload_bytes.
  kNoFreeSession,       ///< A multi-frame transfer starts but every session is in use.
};

inline constexpr std::size_t kRxOutcomeCount = 12;

struct RxResult {
  RxOutcome outcome = RxOutcome::kAccepted;
  Transfer transfer;  ///< Meaningful only when outcome is kTransferComplete.
};

/// Counters of a Reassembler, by frame outcome and by reason a partial transfer was dropped.
struct RxStats {
  std::uint64_t frames = 0;
  /// Frames by RxOutcome, indexed by its value; they sum to `frames`.
  std::array<std::uint64_t, kRxOutcomeCount> by_outcome{};
  /// Multi-frame transfers that got a session.
  std::uint64_t sessions_started = 0;
  /// Partial transfers dropped because they did not complete within the timeout.
  std::uint64_t timeouts = 0;
  /// Partial transfers dropped because a new start of transfer from the same source arrived.
  std::uint64_t restarts = 0;

  [[nodiscard]] std::uint64_t count(RxOutcome outcome) const noexcept {
    return by_outcome[static_cast<std::size_t>(outcome)];
  }
};

struct ReassemblerConfig {
  /// A transfer not completed this long after its first frame is dropped [ns].
  std::int64_t transfer_timeout_ns = 2'000'000'000;
};

/// Puts DroneCAN message transfers back together from their frames (spec 4.1 "Transfer
/// reassembly"), for the data types its owner registered. Fixed storage, no allocation, no clock:
/// time comes from the frames' timestamps and from expire(now).
///
/// A session is kept per (data type id, source node id) of a multi-frame transfer under way;
/// single-frame transfers need none. A start of transfer from a source with a transfer under way
/// replaces it. A frame with the wrong toggle or transfer id is rejected but leaves the transfer
/// under way, so that a frame a CAN controller delivered twice does not cost the transfer.
/// Partial transfers older than the timeout are dropped at each accept() and at expire().
///
/// Sessions can be reserved for known sources (the configured ESCs): a reserved source starts its
/// multi-frame transfers in its own session first, and every other source shares the sessions
/// nobody reserved, so that start frames from any number of unknown (or spoofed) source ids can
/// never take the session a known node's next transfer needs.
class Reassembler {
 public:
  static constexpr std::size_t kMaxDataTypes = 8;
  static constexpr std::size_t kMaxSessions = 16;
  /// At most this many sessions are reserved; the rest stay shared.
  static constexpr std::size_t kMaxReservedSessions = 8;
  /// Largest payload a session can hold [bytes]; RawCommand's 35 is the largest type here.
  static constexpr std::size_t kMaxPayloadBytes = 64;

  explicit Reassembler(ReassemblerConfig config = {}) noexcept;

  /// Accepts transfers of `type` from now on. False (nothing registered) when the table is full,
  /// the id is already registered, or max_payload_bytes exceeds kMaxPayloadBytes.
  bool registerType(const DataTypeDescriptor& type) noexcept;

  /// Reserves one session for multi-frame transfers from `source_node_id` [1, 127]. False
  /// (nothing reserved) when kMaxReservedSessions are reserved, the id is out of range or
  /// already has one.
  bool reserveSession(std::uint8_t source_node_id) noexcept;

  /// Takes one received frame. Its timestamp_ns is the time the timeout is measured against.
  [[nodiscard]] RxResult accept(const can::CanFrame& frame) noexcept;

  /// Drops the partial transfers that started more than the timeout before `now_ns`; returns how
  /// many it dropped.
  std::size_t expire(std::int64_t now_ns) noexcept;

  [[nodiscard]] const RxStats& stats() const noexcept { return stats_; }
  [[nodiscard]] std::size_t activeSessions() const noexcept;

 private:
  struct Session {
    bool active = false;
    std::uint16_t data_type_id = 0;
    std::uint8_t source_node_id = 0;
    std::uint8_t transfer_id = 0;
    std::uint8_t priority = 0;
    bool next_toggle = false;
    std::uint16_t expected_crc = 0;
    std::int64_t started_ns = 0;
    std::size_t length = 0;
    std::array<std::uint8_t, kMaxPayloadBytes> payload{};
  };

  // One message frame of a registered type, taken apart.
  struct Piece {
    MessageFrameId id;
    const DataTypeDescriptor* type = nullptr;
    TailByte tail;
    std::span<const std::uint8_t> data;  ///< the frame's data without the tail byte
    std::int64_t now_ns = 0;             ///< the frame's receive time
  };

  /// kAccepted with `piece` set, or why the frame is no part of a transfer here.
  RxOutcome takeApart(const can::CanFrame& frame, Piece& piece) const noexcept;
  /// A first frame; `under_way` is the source's transfer of that type still open, if any.
  RxResult acceptStart(const Piece& piece, Session* under_way) noexcept;
  RxResult completeSingleFrame(const Piece& piece) noexcept;
  RxResult startSession(const Piece& piece) noexcept;
  RxResult acceptContinuation(const Piece& piece, Session* session) noexcept;
  RxResult finishSession(Session& session, const DataTypeDescriptor& type) noexcept;
  RxResult record(RxOutcome outcome) noexcept;
  RxResult complete(const Transfer& transfer) noexcept;
  [[nodiscard]] const DataTypeDescriptor* findType(std::uint16_t data_type_id) const noexcept;
  Session* findSession(std::uint16_t data_type_id, std::uint8_t source_node_id) noexcept;
  /// A free session for a transfer from `source_node_id`: its reserved one, else a shared one.
  Session* freeSession(std::uint8_t source_node_id) noexcept;
  [[nodiscard]] bool timedOut(const Session& session, std::int64_t now_ns) const noexcept;

  ReassemblerConfig config_;
  std::array<DataTypeDescriptor, kMaxDataTypes> types_{};
  std::size_t type_count_ = 0;
  // sessions_[i] for i < reserved_count_ belongs to reserved_sources_[i]; the rest are shared.
  std::array<Session, kMaxSessions> sessions_{};
  std::array<std::uint8_t, kMaxReservedSessions> reserved_sources_{};
  std::size_t reserved_count_ = 0;
  std::array<std::uint8_t, kSingleFramePayloadBytes> single_frame_payload_{};
  RxStats stats_;
};

}  // namespace qrecover::dronecan
