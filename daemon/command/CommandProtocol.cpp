#include "daemon/command/CommandProtocol.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <numbers>
#include <system_error>

namespace qrecover::daemon {
namespace {

// More words than any request has, so that "too many" is still reported with a count.
constexpr std::size_t kMaxWords = 8;

struct Words {
  std::array<std::string_view, kMaxWords> word{};
  std::size_t count = 0;  // all words, even those beyond kMaxWords
};

bool isBlank(char c) {
  return c == ' ' || c == '\t';
}

Words split(std::string_view line) {
  Words words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isBlank(line[i])) {
      ++i;
    }
    const std::size_t start = i;
    while (i < line.size() && !isBlank(line[i])) {
      ++i;
    }
    if (i > start) {
      if (words.count < kMaxWords) {
        words.word[words.count] = line.substr(start, i - start);
      }
      ++words.count;
    }
  }
  return words;
}

// An echo of client input in an error reply, short enough to keep the reply readable.
std::string quoted(std::string_view word) {
  constexpr std::size_t kMaxEcho = 24;
  // Appended, not "'" + std::string: GCC 12 at -O3 (Release) warns a false -Wrestrict on that.
  std::string echo = "'";
  echo += word.substr(0, kMaxEcho);
  echo += word.size() > kMaxEcho ? "...'" : "'";
  return echo;
}

std::string formatDouble(double value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value,
                                    std::chars_format::general, 4);
  return std::string(buffer.data(), result.ptr);
}

// A strict decimal number: the whole word must parse, and the value must be finite.
bool parseNumber(std::string_view word, double& value, std::string& error) {
  const char* const end = word.data() + word.size();
  const auto [ptr, ec] = std::from_chars(word.data(), end, value);
  if (ec == std::errc::result_out_of_range) {
    error = "setpoint: " + quoted(word) + " is out of range";
    return false;
  }
  if (ec != std::errc{} || ptr != end) {
    error = "setpoint: " + quoted(word) + " is not a number";
    return false;
  }
  if (!std::isfinite(value)) {
    error = "setpoint: " + quoted(word) + " is not finite";
    return false;
  }
  return true;
}

ParseResult fail(std::string error) {
  return ParseResult{std::nullopt, std::move(error)};
}

ParseResult parseSetpoint(const Words& words) {
  if (words.count != 6) {
    return fail("setpoint needs 5 numbers: W X Y Z THRUST (got " + std::to_string(words.count - 1) +
                ")");
  }
  std::array<double, 5> v{};
  std::string error;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!parseNumber(words.word[i + 1], v[i], error)) {
      return fail(std::move(error));
    }
  }
  const double thrust = v[4];
  if (thrust < 0.0 || thrust > 1.0) {
    return fail("setpoint: thrust " + quoted(words.word[5]) + " is outside [0, 1]");
  }
  // Each component is finite, but their squares may still overflow: hypot does not.
  const double norm = std::hypot(std::hypot(v[0], v[1]), std::hypot(v[2], v[3]));
  if (!(std::fabs(norm - 1.0) <= kQuaternionNormTolerance)) {
    return fail("setpoint: quaternion norm " + formatDouble(norm) + " is not 1 (tolerance " +
                formatDouble(kQuaternionNormTolerance) + ")");
  }
  Request request;
  request.kind = RequestKind::kSetpoint;
  for (std::size_t i = 0; i < 4; ++i) {
    request.attitude_wxyz[i] = static_cast<float>(v[i] / norm);
  }
  request.collective_thrust = static_cast<float>(thrust + 0.0);  // + 0.0 turns -0 into 0
  return ParseResult{request, {}};
}

}  // namespace

ParseResult parseRequest(std::string_view line) {
  if (line.size() > kMaxLineLength) {
    return fail("line too long (max " + std::to_string(kMaxLineLength) + " bytes)");
  }
  if (!line.empty() && line.back() == '\r') {
    line.remove_suffix(1);
  }
  for (std::size_t i = 0; i < line.size(); ++i) {
    const auto byte = static_cast<unsigned char>(line[i]);
    if ((byte < 0x20 && byte != '\t') || byte >= 0x7F) {
      constexpr std::string_view kHex = "0123456789abcdef";
      return fail(std::string("invalid byte 0x") + kHex[byte >> 4U] + kHex[byte & 0xFU] +
                  " at column " + std::to_string(i + 1));
    }
  }
  const Words words = split(line);
  if (words.count == 0) {
    return fail("empty request");
  }
  const std::string_view verb = words.word[0];
  struct Simple {
    std::string_view verb;
    RequestKind kind;
  };
  static constexpr std::array<Simple, 4> kSimple{{{"status", RequestKind::kStatus},
                                                  {"arm", RequestKind::kArm},
                                                  {"disarm", RequestKind::kDisarm},
                                                  {"kill", RequestKind::kKill}}};
  for (const Simple& simple : kSimple) {
    if (verb == simple.verb) {
      if (words.count != 1) {
        return fail(std::string(verb) + " takes no arguments");
      }
      Request request;
      request.kind = simple.kind;
      return ParseResult{request, {}};
    }
  }
  if (verb == "setpoint") {
    return parseSetpoint(words);
  }
  return fail("unknown request " + quoted(verb) +
              " (expected status, arm, disarm, kill or setpoint)");
}

std::string formatSetpoint(const std::array<float, 4>& attitude_wxyz, float collective_thrust) {
  std::string line = "setpoint";
  std::array<char, 32> buffer{};
  const auto append = [&](float value) {
    // Shortest form that reads back as the same float: the daemon gets exactly these values.
    const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
    line += ' ';
    line.append(buffer.data(), result.ptr);
  };
  for (const float component : attitude_wxyz) {
    append(component);
  }
  append(collective_thrust);
  return line;
}

std::array<float, 4> quaternionFromEulerDeg(double roll_deg, double pitch_deg, double yaw_deg) {
  constexpr double kHalfRadPerDeg = std::numbers::pi / 360.0;
  const double cr = std::cos(roll_deg * kHalfRadPerDeg);
  const double sr = std::sin(roll_deg * kHalfRadPerDeg);
  const double cp = std::cos(pitch_deg * kHalfRadPerDeg);
  const double sp = std::sin(pitch_deg * kHalfRadPerDeg);
  const double cy = std::cos(yaw_deg * kHalfRadPerDeg);
  const double sy = std::sin(yaw_deg * kHalfRadPerDeg);
  // q = q_z(yaw) * q_y(pitch) * q_x(roll).
  return {static_cast<float>(cr * cp * cy + sr * sp * sy),
          static_cast<float>(sr * cp * cy - cr * sp * sy),
          static_cast<float>(cr * sp * cy + sr * cp * sy),
          static_cast<float>(cr * cp * sy - sr * sp * cy)};
}

// The wire's words are the journal's names (Records.cpp, the one table of
// them) in the protocol's spelling: lower case, words joined by '-'. A value
// outside the enum (Records.cpp says "?") is "unknown" on the wire.
namespace {
std::string wireSpelling(const char* name) {
  if (std::string_view(name) == "?") {
    return "unknown";
  }
  std::string token(name);
  for (char& c : token) {
    c = c == '_' ? '-' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return token;
}
}  // namespace

std::string stateToken(VehicleState state) {
  return wireSpelling(toString(state));
}

std::string reasonToken(Reason reason) {
  return wireSpelling(toString(reason));
}

}  // namespace qrecover::daemon
