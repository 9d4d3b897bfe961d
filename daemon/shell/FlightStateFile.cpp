#include "daemon/shell/FlightStateFile.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <syslog.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "control/GuardTableFormat.hpp"

namespace qrecover::daemon {
namespace {

constexpr std::string_view kMagic = "qrecover-flight-state";
constexpr int kVersion = 2;
constexpr std::string_view kChecksumKey = "checksum";

template <class Enum, std::size_t N>
std::optional<Enum> enumNamed(std::string_view name, const std::array<Enum, N>& values) {
  for (const Enum value : values) {
    if (name == toString(value)) {
      return value;
    }
  }
  return std::nullopt;
}

constexpr std::array<VehicleState, 4> kStates{VehicleState::kDisarmed, VehicleState::kArmed,
                                              VehicleState::kFailsafe, VehicleState::kKilled};
constexpr std::array<control::FlightMode, control::kFlightModeCount> kModes{
    control::FlightMode::kNormal, control::FlightMode::kCollision, control::FlightMode::kIdling,
    control::FlightMode::kRecovery};

// FNV-1a (the guard table's): catches a torn or hand-edited file; not a signature (the
// directory's owner is the only writer, and the open checks that).
std::uint64_t checksumOf(std::string_view bytes) noexcept {
  return control::fnv1a64(bytes.data(), bytes.size());
}

double norm(const std::array<double, 4>& q) noexcept {
  return std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
}

bool motionSeen(const CycleRecord& cycle) noexcept {
  const auto magnitude = [](const std::array<float, 3>& v) {
    const auto x = static_cast<double>(v[0]), y = static_cast<double>(v[1]),
               z = static_cast<double>(v[2]);
    return std::sqrt(x * x + y * y + z * z);
  };
  return magnitude(cycle.rate_rad_s) >= FlightEvidence::kMovingRateRadS ||
         magnitude(cycle.accel_world_m_s2) >= FlightEvidence::kMovingAccelMS2;
}

// One line "key v1 v2 ..." split at single spaces; the writer never writes anything else.
std::vector<std::string_view> fieldsOf(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (start <= line.size()) {
    const std::size_t space = line.find(' ', start);
    const std::size_t end = space == std::string_view::npos ? line.size() : space;
    fields.push_back(line.substr(start, end - start));
    start = end + 1;
  }
  return fields;
}

template <class Number>
bool numberOf(std::string_view text, Number& value) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  return ec == std::errc{} && ptr == end && !text.empty();
}

// Reads the line `key v...` with exactly `values.size()` numbers.
template <class Number, std::size_t N>
bool numbersLine(std::string_view line, std::string_view key, std::array<Number, N>& values) {
  const std::vector<std::string_view> fields = fieldsOf(line);
  if (fields.size() != N + 1 || fields[0] != key) {
    return false;
  }
  for (std::size_t i = 0; i < N; ++i) {
    if (!numberOf(fields[i + 1], values[i])) {
      return false;
    }
  }
  return true;
}

bool wordLine(std::string_view line, std::string_view key, std::string_view& word) {
  const std::vector<std::string_view> fields = fieldsOf(line);
  if (fields.size() != 2 || fields[0] != key) {
    return false;
  }
  word = fields[1];
  return true;
}

std::optional<FlightState> fail(std::string* why, const char* reason) {
  if (why != nullptr) {
    *why = reason;
  }
  return std::nullopt;
}

// The lines of `text`, which must end with a newline.
std::optional<std::vector<std::string_view>> linesOf(std::string_view text) {
  if (text.empty() || text.back() != '\n') {
    return std::nullopt;
  }
  std::vector<std::string_view> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return lines;
}

// The values a successor will fly with: a unit attitude, a bias a calibration could have given.
const char* implausibility(const FlightState& state) noexcept {
  if (state.written_ns <= 0) {
    return "its time is not a CLOCK_MONOTONIC time";
  }
  for (const double v : state.attitude_wxyz) {
    if (!std::isfinite(v)) {
      return "its attitude is not finite";
    }
  }
  if (std::fabs(norm(state.attitude_wxyz) - 1.0) > kUnitQuaternionTolerance) {
    return "its attitude is not a unit quaternion";
  }
  for (const double b : state.gyro_bias_rad_s) {
    if (!std::isfinite(b) || std::fabs(b) > kMaxGyroBiasRadS) {
      return "its gyro bias is not finite or beyond 0.35 rad/s";
    }
  }
  return nullptr;
}

}  // namespace

bool FlightEvidence::update(const CycleRecord& cycle) noexcept {
  const bool armed = cycle.state == VehicleState::kArmed || cycle.state == VehicleState::kFailsafe;
  const bool near_hover =
      static_cast<double>(cycle.collective_setpoint_n) >= kAirborneThrustFraction * hover_thrust_n_;
  if (!armed) {
    in_flight_ = false;
  } else if (cycle.mode != control::FlightMode::kNormal) {
    in_flight_ = true;  // a collision or a recovery in progress: the vehicle was hit in the air
  } else if (near_hover && motionSeen(cycle)) {
    in_flight_ = true;
  } else if (cycle.state == VehicleState::kArmed && !near_hover) {
    in_flight_ = false;  // landed or the thrust cut; FAILSAFE's open-loop descent keeps it
  }
  return in_flight_;
}

FlightState flightStateOf(const CycleRecord& cycle, std::int64_t now_ns) noexcept {
  FlightState state;
  state.written_ns = now_ns;
  state.state = cycle.state;
  state.mode = cycle.mode;
  for (std::size_t i = 0; i < 4; ++i) {
    state.attitude_wxyz[i] = static_cast<double>(cycle.attitude_wxyz[i]);
  }
  for (std::size_t i = 0; i < 3; ++i) {
    state.gyro_bias_rad_s[i] = static_cast<double>(cycle.gyro_bias_rad_s[i]);
  }
  return state;
}

std::string formatFlightState(const FlightState& state) {
  std::string body = std::string(kMagic) + ' ' + std::to_string(kVersion) + '\n';
  body += "written_ns " + std::to_string(state.written_ns) + '\n';
  body += std::string("state ") + toString(state.state) + '\n';
  body += std::string("mode ") + control::toString(state.mode) + '\n';
  char number[32];
  body += "attitude_wxyz";
  for (const double v : state.attitude_wxyz) {
    std::snprintf(number, sizeof number, " %.17g", v);
    body += number;
  }
  body += "\ngyro_bias_rad_s";
  for (const double v : state.gyro_bias_rad_s) {
    std::snprintf(number, sizeof number, " %.17g", v);
    body += number;
  }
  body += '\n';
  std::snprintf(number, sizeof number, "%016llx",
                static_cast<unsigned long long>(checksumOf(body)));
  return body + std::string(kChecksumKey) + ' ' + number + "\nend\n";  // a cut file lacks "end"
}

std::optional<FlightState> parseFlightState(std::string_view text, std::string* why) {
  if (text.size() > kFlightStateMaxBytes) {
    return fail(why, "it is too large");
  }
  const auto lines = linesOf(text);
  if (!lines || lines->size() != 8 || (*lines)[7] != "end") {
    return fail(why, "it is incomplete or not of this format");
  }
  const std::vector<std::string_view>& line = *lines;
  std::array<int, 1> version{};
  if (!numbersLine(line[0], kMagic, version) || version[0] != kVersion) {
    return fail(why, "it is not a flight-state file of version 2");
  }
  std::array<std::uint64_t, 1> checksum{};
  const std::vector<std::string_view> checksum_fields = fieldsOf(line[6]);
  const std::string_view body =
      text.substr(0, static_cast<std::size_t>(line[6].data() - text.data()));
  if (checksum_fields.size() != 2 || checksum_fields[0] != kChecksumKey ||
      checksum_fields[1].size() != 16 ||
      std::from_chars(checksum_fields[1].data(),
                      checksum_fields[1].data() + checksum_fields[1].size(), checksum[0], 16)
              .ptr != checksum_fields[1].data() + 16 ||
      checksum[0] != checksumOf(body)) {
    return fail(why, "its checksum is wrong");
  }
  FlightState state;
  std::array<std::int64_t, 1> written{};
  std::string_view state_name, mode_name;
  if (!numbersLine(line[1], "written_ns", written) || !wordLine(line[2], "state", state_name) ||
      !wordLine(line[3], "mode", mode_name) ||
      !numbersLine(line[4], "attitude_wxyz", state.attitude_wxyz) ||
      !numbersLine(line[5], "gyro_bias_rad_s", state.gyro_bias_rad_s)) {
    return fail(why, "a line is malformed");
  }
  state.written_ns = written[0];
  const auto vehicle = enumNamed(state_name, kStates);
  const auto mode = enumNamed(mode_name, kModes);
  if (!vehicle || !mode) {
    return fail(why, "its state or mode is unknown");
  }
  state.state = *vehicle;
  state.mode = *mode;
  if (const char* reason = implausibility(state); reason != nullptr) {
    return fail(why, reason);
  }
  return state;
}

namespace {

// A new file at `path` for writing only: never an existing one, never through a symbolic link.
// A temporary file left by a writer that died is replaced once.
int createExclusive(const std::string& path) {
  constexpr int kFlags = O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC;
  int fd = ::open(path.c_str(), kFlags, 0600);
  if (fd < 0 && errno == EEXIST && ::unlink(path.c_str()) == 0) {
    fd = ::open(path.c_str(), kFlags, 0600);
  }
  return fd;
}

bool writeAll(int fd, std::string_view text) {
  while (!text.empty()) {
    const ssize_t n = ::write(fd, text.data(), text.size());
    if (n < 0 && errno == EINTR) {
      continue;
    }
    if (n <= 0) {
      return false;
    }
    text.remove_prefix(static_cast<std::size_t>(n));
  }
  return true;
}

}  // namespace

bool writeFlightState(const std::string& path, const FlightState& state, std::string& error) {
  const std::string temporary = path + ".new";
  const int fd = createExclusive(temporary);
  if (fd < 0) {
    error = "cannot write " + temporary + ": " + std::strerror(errno);
    return false;
  }
  const bool written = writeAll(fd, formatFlightState(state));
  const bool closed = ::close(fd) == 0;
  if (!written || !closed) {
    error = "cannot write " + temporary;
    ::unlink(temporary.c_str());
    return false;
  }
  // rename() is atomic: a successor reads the old file or the new one, never half of one. (No
  // fsync: /run is a tmpfs, and a file from before a power loss is of no use anyway.)
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    error = "cannot rename " + temporary + " to " + path + ": " + std::strerror(errno);
    ::unlink(temporary.c_str());
    return false;
  }
  return true;
}

namespace {

// Why the open file `fd` is not one our own writer made, or "".
std::string foreignFileReason(int fd) {
  struct stat info {};
  if (::fstat(fd, &info) != 0) {
    return std::string("it cannot be examined: ") + std::strerror(errno);
  }
  if (!S_ISREG(info.st_mode)) {
    return "it is not a regular file";
  }
  if (info.st_uid != ::geteuid()) {
    return "it is owned by uid " + std::to_string(info.st_uid) + ", not by the daemon's " +
           std::to_string(::geteuid());
  }
  if (info.st_size > static_cast<off_t>(kFlightStateMaxBytes)) {
    return "it is too large (" + std::to_string(info.st_size) + " bytes)";
  }
  return "";
}

}  // namespace

FlightStateRead readFlightState(const std::string& path) {
  // O_NONBLOCK: a FIFO put in its place opens and reads without waiting for a writer (and then
  // fails the type check); O_NOFOLLOW: a symbolic link does not open at all.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) {
      return {};
    }
    return {.state = std::nullopt,
            .ignored_because = errno == ELOOP
                                   ? std::string("it is a symbolic link")
                                   : std::string("it cannot be opened: ") + std::strerror(errno)};
  }
  FlightStateRead result;
  result.ignored_because = foreignFileReason(fd);
  if (result.ignored_because.empty()) {
    std::array<char, kFlightStateMaxBytes + 1> buffer{};
    const ssize_t size = ::read(fd, buffer.data(), buffer.size());
    if (size < 0) {
      result.ignored_because = std::string("it cannot be read: ") + std::strerror(errno);
    } else {
      result.state = parseFlightState(
          std::string_view(buffer.data(), static_cast<std::size_t>(size)), &result.ignored_because);
    }
  }
  ::close(fd);
  return result;
}

bool resumesInFlight(const std::optional<FlightState>& state, std::int64_t now_ns,
                     std::int64_t max_age_ns) noexcept {
  if (!state) {
    return false;
  }
  const std::int64_t age_ns = now_ns - state->written_ns;
  const bool armed =
      state->state == VehicleState::kArmed || state->state == VehicleState::kFailsafe;
  return armed && age_ns >= 0 && age_ns <= max_age_ns;
}

bool claimResume(const std::string& marker_path, std::string& why) {
  const int fd =
      ::open(marker_path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) {
    why = errno == EEXIST
              ? "this service has resumed once already since it started (" + marker_path +
                    "): a crash loop re-arms at most once"
              : "the resume cannot be recorded in " + marker_path + ": " + std::strerror(errno);
    return false;
  }
  ::close(fd);
  return true;
}

namespace {

std::string describe(const FlightState& state, std::int64_t age_ns) {
  return std::string(toString(state.state)) + ", " + control::toString(state.mode) + ", " +
         std::to_string(age_ns / 1'000'000) + " ms ago";
}

}  // namespace

ResumeDecision takePredecessorFlightState(const std::string& path, const std::string& marker_path,
                                          std::int64_t now_ns, std::int64_t max_age_ns) {
  FlightStateRead read = readFlightState(path);
  ::unlink(path.c_str());
  ResumeDecision decision;
  decision.priority = LOG_NOTICE;
  if (!read.state) {
    if (!read.ignored_because.empty()) {
      decision.priority = LOG_WARNING;
      decision.message = "ignoring the state file " + path + ": " + read.ignored_because;
    }
    return decision;
  }
  const FlightState& state = *read.state;
  const std::int64_t age_ns = now_ns - state.written_ns;
  if (!resumesInFlight(state, now_ns, max_age_ns)) {
    decision.message = "found the state file of a daemon that was " + describe(state, age_ns) +
                       ": not resuming (only within " + std::to_string(max_age_ns / 1'000'000) +
                       " ms and armed in flight)";
    return decision;
  }
  decision.priority = LOG_WARNING;
  std::string why;
  if (!claimResume(marker_path, why)) {
    decision.message = "the previous daemon died armed in flight (" + describe(state, age_ns) +
                       "), but " + why + ": starting DISARMED";
    return decision;
  }
  const bool failsafe = state.state == VehicleState::kFailsafe;
  decision.state = state;
  decision.command = failsafe ? CommandKind::kResumeInFailsafe : CommandKind::kResumeInFlight;
  decision.message = "the previous daemon died armed in flight (" + describe(state, age_ns) +
                     "): resuming " + (failsafe ? "in FAILSAFE" : "armed in RECOVERY") +
                     " once the IMU and the ESCs are up";
  return decision;
}

}  // namespace qrecover::daemon
