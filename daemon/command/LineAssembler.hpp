#pragma once
// The command socket's framing: the bytes of one client as they arrive, in reads of any size,
// cut into request lines (CommandProtocol.hpp: one request per '\n'-terminated line of at most
// kMaxLineLength bytes). Pure, so that it is fuzzed apart from the socket.
//
// An over-long line is reported once, as soon as it is known to be one (before its '\n' has
// arrived), and the rest of it up to its '\n' is dropped: the buffer never holds more than the
// last read plus one line's bound.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "daemon/command/CommandProtocol.hpp"

namespace qrecover::daemon {

struct Line {
  /// Without its '\n'. An over-long line: its first max_line + 1 bytes, which is enough for
  /// the parser to word the error. Valid until the assembler is next called.
  std::string_view text;
  bool too_long = false;
};

class LineAssembler {
 public:
  explicit LineAssembler(std::size_t max_line = kMaxLineLength) : max_line_(max_line) {}

  /// The bytes of one read, in order.
  void append(std::string_view bytes);

  /// The next line, or empty while the line being received is incomplete (and not too long).
  std::optional<Line> next();

  /// At end of input, after next() came back empty: the last line if it had no '\n' (a
  /// `printf status | socat ...` request), once.
  std::optional<Line> finish();

  /// Bytes held, counting none of a line being dropped.
  std::size_t buffered() const { return buffer_.size() - start_; }

 private:
  std::size_t max_line_;
  std::string buffer_;
  std::size_t start_ = 0;    ///< where the unread bytes begin
  bool discarding_ = false;  ///< inside an over-long line already reported
};

}  // namespace qrecover::daemon
