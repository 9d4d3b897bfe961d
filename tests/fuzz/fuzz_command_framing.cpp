// The command server's framing (LineAssembler) on any byte stream cut into reads of any sizes:
// the lines it gives are the stream's '\n'-separated lines whatever the cuts, an over-long line
// comes once as its first max_line + 1 bytes (which the parser refuses as too long), and the
// buffer never holds more than one line's bound between reads.
//
// Input: one byte for the bound (0: the protocol's kMaxLineLength), then the read sizes up to
// a zero byte (used in turn; none: one read), then the stream itself.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "daemon/command/LineAssembler.hpp"
#include "tests/fuzz/FuzzInput.hpp"

namespace {

using qrecover::daemon::Line;
using qrecover::daemon::LineAssembler;
using qrecover::fuzz::require;

struct Expected {
  std::string text;
  bool too_long = false;
};

// What the framing must give for `stream`, computed by splitting it whole; the last entry is
// the unterminated tail, if any, which only finish() (or its length) may report.
struct Reference {
  std::vector<Expected> lines;
  std::string tail;
};

Reference split(std::string_view stream, std::size_t max_line) {
  Reference reference;
  std::size_t start = 0;
  for (std::size_t newline = stream.find('\n'); newline != std::string_view::npos;
       newline = stream.find('\n', start)) {
    const std::string_view line = stream.substr(start, newline - start);
    reference.lines.push_back({std::string(line.substr(0, max_line + 1)), line.size() > max_line});
    start = newline + 1;
  }
  const std::string_view tail = stream.substr(start);
  if (tail.size() > max_line) {
    reference.lines.push_back({std::string(tail.substr(0, max_line + 1)), true});
  } else {
    reference.tail = tail;
  }
  return reference;
}

void check(const Line& got, const Expected& expected, std::size_t max_line) {
  require(got.text == expected.text && got.too_long == expected.too_long);
  require(got.text.find('\n') == std::string_view::npos);
  if (got.too_long && max_line == qrecover::daemon::kMaxLineLength) {
    // The contract with the parser: these bytes are enough for it to say why.
    const qrecover::daemon::ParseResult parsed = qrecover::daemon::parseRequest(got.text);
    require(!parsed.request && parsed.error.rfind("line too long", 0) == 0);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  qrecover::fuzz::FuzzInput input(data, size);
  const std::uint8_t bound = input.byte();
  const std::size_t max_line = bound == 0 ? qrecover::daemon::kMaxLineLength : bound;
  std::vector<std::size_t> reads;
  for (std::uint8_t n = input.byte(); n != 0; n = input.byte()) {
    reads.push_back(n);
  }
  const std::span<const std::uint8_t> rest = input.rest();
  const std::string_view stream(reinterpret_cast<const char*>(rest.data()), rest.size());
  const Reference reference = split(stream, max_line);

  LineAssembler lines(max_line);
  std::size_t next_expected = 0;
  std::size_t offset = 0;
  for (std::size_t i = 0; offset < stream.size(); ++i) {
    const std::size_t length = reads.empty() ? stream.size() : reads[i % reads.size()];
    lines.append(stream.substr(offset, length));
    offset += std::min(length, stream.size() - offset);
    while (const std::optional<Line> line = lines.next()) {
      require(next_expected < reference.lines.size());
      check(*line, reference.lines[next_expected++], max_line);
    }
    require(lines.buffered() <= max_line);
  }
  require(next_expected == reference.lines.size());
  const std::optional<Line> last = lines.finish();
  require(last.has_value() == !reference.tail.empty());
  if (last) {
    require(last->text == reference.tail && !last->too_long);
  }
  require(!lines.finish().has_value());
  return 0;
}
