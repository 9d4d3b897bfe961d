#include "daemon/command/LineAssembler.hpp"

namespace qrecover::daemon {

void LineAssembler::append(std::string_view bytes) {
  // Compacting here, not in next(), keeps the views next() returns valid until this call and
  // costs one move per read rather than one per line.
  buffer_.erase(0, start_);
  start_ = 0;
  buffer_.append(bytes);
}

std::optional<Line> LineAssembler::next() {
  const std::string_view unread = std::string_view(buffer_).substr(start_);
  const std::size_t newline = unread.find('\n');
  if (discarding_) {
    if (newline == std::string_view::npos) {
      start_ = buffer_.size();
      return std::nullopt;
    }
    discarding_ = false;
    start_ += newline + 1;
    return next();
  }
  if (newline != std::string_view::npos) {
    start_ += newline + 1;
    const std::string_view line = unread.substr(0, newline);
    return Line{line.substr(0, max_line_ + 1), line.size() > max_line_};
  }
  if (unread.size() > max_line_) {
    start_ = buffer_.size();
    discarding_ = true;
    return Line{unread.substr(0, max_line_ + 1), true};
  }
  return std::nullopt;
}

std::optional<Line> LineAssembler::finish() {
  if (discarding_ || buffered() == 0) {
    return std::nullopt;
  }
  const std::string_view rest = std::string_view(buffer_).substr(start_);
  start_ = buffer_.size();
  return Line{rest, false};
}

}  // namespace qrecover::daemon
