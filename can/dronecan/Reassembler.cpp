#include "can/dronecan/Reassembler.hpp"

#include <algorithm>
#include <optional>
#include <span>

#include "can/dronecan/Crc16.hpp"
#include "can/dronecan/FrameId.hpp"

namespace qrecover::dronecan {

Reassembler::Reassembler(ReassemblerConfig config) noexcept : config_(config) {
  config_.transfer_timeout_ns = std::max<std::int64_t>(config_.transfer_timeout_ns, 0);
}

bool Reassembler::registerType(const DataTypeDescriptor& type) noexcept {
  if (type_count_ == kMaxDataTypes || type.max_payload_bytes > kMaxPayloadBytes ||
      findType(type.data_type_id) != nullptr) {
    return false;
  }
  types_[type_count_++] = type;
  return true;
}

bool Reassembler::reserveSession(std::uint8_t source_node_id) noexcept {
  const auto reserved = std::span(reserved_sources_).first(reserved_count_);
  if (reserved_count_ == kMaxReservedSessions || source_node_id < kNodeIdMin ||
      source_node_id > kNodeIdMax ||
      std::find(reserved.begin(), reserved.end(), source_node_id) != reserved.end()) {
    return false;
  }
  reserved_sources_[reserved_count_++] = source_node_id;
  return true;
}

RxResult Reassembler::accept(const can::CanFrame& frame) noexcept {
  ++stats_.frames;
  expire(frame.timestamp_ns);
  Piece piece{};
  const RxOutcome screened = takeApart(frame, piece);
  if (screened != RxOutcome::kAccepted) {
    return record(screened);
  }
  Session* session = findSession(piece.id.data_type_id, piece.id.source_node_id);
  return piece.tail.start_of_transfer ? acceptStart(piece, session)
                                      : acceptContinuation(piece, session);
}

RxOutcome Reassembler::takeApart(const can::CanFrame& frame, Piece& piece) const noexcept {
  if (frame.dlc == 0 || frame.dlc > can::CanFrame::kMaxDataLength ||
      frame.id > can::CanFrame::kExtendedIdMask) {
    return RxOutcome::kMalformed;
  }
  switch (frameKind(frame.id)) {
    case FrameKind::kService:
      return RxOutcome::kServiceFrame;
    case FrameKind::kAnonymousMessage:
      return RxOutcome::kAnonymousFrame;
    case FrameKind::kMessage:
      break;
  }
  const std::optional<MessageFrameId> id = parseMessageFrameId(frame.id);
  const DataTypeDescriptor* type = id ? findType(id->data_type_id) : nullptr;
  if (type == nullptr) {
    return RxOutcome::kUnknownType;
  }
  const std::size_t data_length = frame.dlc - 1U;
  piece = Piece{.id = *id,
                .type = type,
                .tail = decodeTailByte(frame.data[data_length]),
                .data = std::span<const std::uint8_t>(frame.data.data(), data_length),
                .now_ns = frame.timestamp_ns};
  return RxOutcome::kAccepted;
}

RxResult Reassembler::acceptStart(const Piece& piece, Session* under_way) noexcept {
  if (piece.tail.toggle) {
    return record(RxOutcome::kToggleError);  // a first frame always has toggle 0
  }
  if (!piece.tail.end_of_transfer && piece.data.size() < 2) {
    return record(RxOutcome::kMalformed);  // no room for the transfer CRC
  }
  if (under_way != nullptr) {
    // The source has moved on to a new transfer: the one under way will never complete.
    under_way->active = false;
    ++stats_.restarts;
  }
  return piece.tail.end_of_transfer ? completeSingleFrame(piece) : startSession(piece);
}

RxResult Reassembler::completeSingleFrame(const Piece& piece) noexcept {
  if (piece.data.size() > piece.type->max_payload_bytes) {
    return record(RxOutcome::kPayloadTooLong);
  }
  std::copy(piece.data.begin(), piece.data.end(), single_frame_payload_.begin());
  return complete(Transfer{.data_type_id = piece.id.data_type_id,
                           .source_node_id = piece.id.source_node_id,
                           .transfer_id = piece.tail.transfer_id,
                           .priority = piece.id.priority,
                           .timestamp_ns = piece.now_ns,
                           .payload = {single_frame_payload_.data(), piece.data.size()}});
}

RxResult Reassembler::startSession(const Piece& piece) noexcept {
  const std::span<const std::uint8_t> first_payload = piece.data.subspan(2);
  if (first_payload.size() > piece.type->max_payload_bytes) {
    return record(RxOutcome::kPayloadTooLong);
  }
  Session* session = freeSession(piece.id.source_node_id);
  if (session == nullptr) {
    return record(RxOutcome::kNoFreeSession);
  }
  *session = Session{
      .active = true,
      .data_type_id = piece.id.data_type_id,
      .source_node_id = piece.id.source_node_id,
      .transfer_id = piece.tail.transfer_id,
      .priority = piece.id.priority,
      .next_toggle = true,
      .expected_crc = static_cast<std::uint16_t>(piece.data[0] | (piece.data[1] << 8)),  // LE
      .started_ns = piece.now_ns,
      .length = first_payload.size(),
  };
  std::copy(first_payload.begin(), first_payload.end(), session->payload.begin());
  ++stats_.sessions_started;
  return record(RxOutcome::kAccepted);
}

RxResult Reassembler::acceptContinuation(const Piece& piece, Session* session) noexcept {
  if (session == nullptr) {
    return record(RxOutcome::kMissingStart);
  }
  if (piece.tail.transfer_id != session->transfer_id) {
    return record(RxOutcome::kTransferIdMismatch);
  }
  if (piece.tail.toggle != session->next_toggle) {
    return record(RxOutcome::kToggleError);
  }
  if (session->length + piece.data.size() > piece.type->max_payload_bytes) {
    session->active = false;
    return record(RxOutcome::kPayloadTooLong);
  }
  std::copy(piece.data.begin(), piece.data.end(), session->payload.begin() + session->length);
  session->length += piece.data.size();
  session->next_toggle = !session->next_toggle;
  if (!piece.tail.end_of_transfer) {
    return record(RxOutcome::kAccepted);
  }
  return finishSession(*session, *piece.type);
}

RxResult Reassembler::finishSession(Session& session, const DataTypeDescriptor& type) noexcept {
  // The payload stays in the session's buffer, which no one reuses before the next accept().
  session.active = false;
  const std::span<const std::uint8_t> payload(session.payload.data(), session.length);
  if (transferCrc(type.signature, payload) != session.expected_crc) {
    return record(RxOutcome::kCrcMismatch);
  }
  return complete(Transfer{.data_type_id = session.data_type_id,
                           .source_node_id = session.source_node_id,
                           .transfer_id = session.transfer_id,
                           .priority = session.priority,
                           .timestamp_ns = session.started_ns,
                           .payload = payload});
}

std::size_t Reassembler::expire(std::int64_t now_ns) noexcept {
  std::size_t dropped = 0;
  for (Session& session : sessions_) {
    if (session.active && timedOut(session, now_ns)) {
      session.active = false;
      ++stats_.timeouts;
      ++dropped;
    }
  }
  return dropped;
}

std::size_t Reassembler::activeSessions() const noexcept {
  return static_cast<std::size_t>(
      std::count_if(sessions_.begin(), sessions_.end(), [](const Session& s) { return s.active; }));
}

RxResult Reassembler::record(RxOutcome outcome) noexcept {
  ++stats_.by_outcome[static_cast<std::size_t>(outcome)];
  return RxResult{.outcome = outcome, .transfer = {}};
}

RxResult Reassembler::complete(const Transfer& transfer) noexcept {
  RxResult result = record(RxOutcome::kTransferComplete);
  result.transfer = transfer;
  return result;
}

const DataTypeDescriptor* Reassembler::findType(std::uint16_t data_type_id) const noexcept {
  const auto end = types_.begin() + static_cast<std::ptrdiff_t>(type_count_);
  const auto it = std::find_if(types_.begin(), end, [&](const DataTypeDescriptor& type) {
    return type.data_type_id == data_type_id;
  });
  return it == end ? nullptr : &*it;
}

Reassembler::Session* Reassembler::findSession(std::uint16_t data_type_id,
                                               std::uint8_t source_node_id) noexcept {
  for (Session& session : sessions_) {
    if (session.active && session.data_type_id == data_type_id &&
        session.source_node_id == source_node_id) {
      return &session;
    }
  }
  return nullptr;
}

Reassembler::Session* Reassembler::freeSession(std::uint8_t source_node_id) noexcept {
  for (std::size_t i = 0; i < reserved_count_; ++i) {
    if (reserved_sources_[i] == source_node_id && !sessions_[i].active) {
      return &sessions_[i];
    }
  }
  const auto shared = std::span(sessions_).subspan(reserved_count_);
  const auto it = std::find_if(shared.begin(), shared.end(),
                               [](const Session& session) { return !session.active; });
  return it == shared.end() ? nullptr : &*it;
}

bool Reassembler::timedOut(const Session& session, std::int64_t now_ns) const noexcept {
  if (now_ns <= session.started_ns) {
    return false;  // a frame stamped earlier than the start says nothing about the age
  }
  // In unsigned arithmetic the difference cannot overflow, whatever the two stamps are.
  const std::uint64_t age =
      static_cast<std::uint64_t>(now_ns) - static_cast<std::uint64_t>(session.started_ns);
  return age > static_cast<std::uint64_t>(config_.transfer_timeout_ns);
}

}  // namespace qrecover::dronecan
