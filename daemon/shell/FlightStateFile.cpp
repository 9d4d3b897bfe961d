#include "daemon/shell/FlightStateFile.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>

namespace qrecover::daemon {
namespace {

constexpr const char* kMagic = "qrecover-flight-state";
constexpr int kVersion = 1;

template <class Enum, std::size_t N>
std::optional<Enum> enumNamed(const std::string& name, const std::array<Enum, N>& values) {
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

}  // namespace

bool armedInFlight(const CycleRecord& cycle) noexcept {
  const bool armed = cycle.state == VehicleState::kArmed || cycle.state == VehicleState::kFailsafe;
  return armed && (cycle.mode != control::FlightMode::kNormal || cycle.setpoint_from_stream ||
                   cycle.collective_setpoint_n > 0.0F);
}

FlightState flightStateOf(const CycleRecord& cycle, std::int64_t now_ns) noexcept {
  FlightState state;
  state.written_ns = now_ns;
  state.state = cycle.state;
  state.mode = cycle.mode;
  for (std::size_t i = 0; i < 4; ++i) {
    state.attitude_wxyz[i] = double{cycle.attitude_wxyz[i]};
  }
  for (std::size_t i = 0; i < 3; ++i) {
    state.gyro_bias_rad_s[i] = double{cycle.gyro_bias_rad_s[i]};
  }
  return state;
}

std::string formatFlightState(const FlightState& state) {
  std::ostringstream out;
  out.precision(9);
  out << kMagic << ' ' << kVersion << '\n'
      << "written_ns " << state.written_ns << '\n'
      << "state " << toString(state.state) << '\n'
      << "mode " << control::toString(state.mode) << '\n'
      << "attitude_wxyz";
  for (const double v : state.attitude_wxyz) {
    out << ' ' << v;
  }
  out << "\ngyro_bias_rad_s";
  for (const double v : state.gyro_bias_rad_s) {
    out << ' ' << v;
  }
  out << "\nend\n";  // a file cut short lacks it
  return out.str();
}

std::optional<FlightState> parseFlightState(std::string_view text) {
  std::istringstream in{std::string(text)};
  std::string magic;
  int version = 0;
  if (!(in >> magic >> version) || magic != kMagic || version != kVersion) {
    return std::nullopt;
  }
  FlightState state;
  std::string key, state_name, mode_name, attitude_key, bias_key;
  if (!(in >> key >> state.written_ns) || key != "written_ns") {
    return std::nullopt;
  }
  if (!(in >> key >> state_name) || key != "state") {
    return std::nullopt;
  }
  if (!(in >> key >> mode_name) || key != "mode") {
    return std::nullopt;
  }
  auto& q = state.attitude_wxyz;
  if (!(in >> attitude_key >> q[0] >> q[1] >> q[2] >> q[3]) || attitude_key != "attitude_wxyz") {
    return std::nullopt;
  }
  auto& b = state.gyro_bias_rad_s;
  if (!(in >> bias_key >> b[0] >> b[1] >> b[2]) || bias_key != "gyro_bias_rad_s") {
    return std::nullopt;
  }
  if (!(in >> key) || key != "end") {
    return std::nullopt;
  }
  const auto vehicle = enumNamed(state_name, kStates);
  const auto mode = enumNamed(mode_name, kModes);
  if (!vehicle || !mode) {
    return std::nullopt;
  }
  state.state = *vehicle;
  state.mode = *mode;
  return state;
}

bool writeFlightState(const std::string& path, const FlightState& state, std::string& error) {
  const std::string temporary = path + ".new";
  std::FILE* file = std::fopen(temporary.c_str(), "w");
  if (file == nullptr) {
    error = "cannot write " + temporary + ": " + std::strerror(errno);
    return false;
  }
  const std::string text = formatFlightState(state);
  const bool written = std::fwrite(text.data(), 1, text.size(), file) == text.size();
  const bool closed = std::fclose(file) == 0;
  if (!written || !closed) {
    error = "cannot write " + temporary;
    std::remove(temporary.c_str());
    return false;
  }
  // rename() is atomic: a successor reads the old file or the new one, never half of one.
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    error = "cannot rename " + temporary + " to " + path + ": " + std::strerror(errno);
    std::remove(temporary.c_str());
    return false;
  }
  return true;
}

std::optional<FlightState> readFlightState(const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "r");
  if (file == nullptr) {
    return std::nullopt;
  }
  // The file is a few hundred bytes; a longer one is not ours.
  std::array<char, 4096> buffer{};
  const std::size_t size = std::fread(buffer.data(), 1, buffer.size(), file);
  std::fclose(file);
  return parseFlightState(std::string_view(buffer.data(), size));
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

}  // namespace qrecover::daemon
