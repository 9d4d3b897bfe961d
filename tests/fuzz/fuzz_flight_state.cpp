// The flight-state file's parser (daemon/shell/FlightStateFile.hpp) on any bytes: what a
// successor reads from /run before it may arm. The first input byte picks how: bit 0 re-seals the
// checksum line over the mutated body (else nearly every mutation would stop at the checksum and
// the checks behind it would never run). Invariants: a state or a reason, never both nor
// neither; an accepted state is plausible (a unit attitude, a bounded finite bias, a positive
// time, a known state and mode) and survives formatting and parsing again unchanged.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "control/GuardTableFormat.hpp"
#include "daemon/shell/FlightStateFile.hpp"
#include "tests/fuzz/FuzzInput.hpp"

namespace {

using namespace qrecover;

// Replaces the 16 hex digits after "\nchecksum " by the checksum of everything before that line.
void resealChecksum(std::string& text) {
  const std::size_t line = text.find("\nchecksum ");
  if (line == std::string::npos || line + 10 + 16 > text.size()) {
    return;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx",
                static_cast<unsigned long long>(control::fnv1a64(text.data(), line + 1)));
  text.replace(line + 10, 16, hex);
}

void requirePlausible(const daemon::FlightState& state) {
  double norm_squared = 0.0;
  for (const double q : state.attitude_wxyz) {
    fuzz::require(std::isfinite(q));
    norm_squared += q * q;
  }
  fuzz::require(std::fabs(std::sqrt(norm_squared) - 1.0) <= daemon::kUnitQuaternionTolerance);
  for (const double b : state.gyro_bias_rad_s) {
    fuzz::require(std::isfinite(b) && std::fabs(b) <= daemon::kMaxGyroBiasRadS);
  }
  fuzz::require(state.written_ns > 0);
  fuzz::require(std::string_view(daemon::toString(state.state)) != "?");
  fuzz::require(std::string_view(control::toString(state.mode)) != "?");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) {
    return 0;
  }
  std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  if ((data[0] & 1U) != 0) {
    resealChecksum(text);
  }
  std::string why;
  const auto state = daemon::parseFlightState(text, &why);
  fuzz::require(state.has_value() == why.empty());
  if (!state) {
    return 0;
  }
  requirePlausible(*state);
  const auto again = daemon::parseFlightState(daemon::formatFlightState(*state));
  fuzz::require(again.has_value());
  fuzz::require(again->written_ns == state->written_ns && again->state == state->state &&
                again->mode == state->mode);
  fuzz::require(again->attitude_wxyz == state->attitude_wxyz);  // %.17g: exact
  fuzz::require(again->gyro_bias_rad_s == state->gyro_bias_rad_s);
  return 0;
}
