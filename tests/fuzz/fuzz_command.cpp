// The command socket's request parser on any line: it never throws or crashes, it either parses
// or says why not, and a setpoint it accepts is a unit quaternion and a thrust in [0, 1] that
// formats back to a line parsing to the same request (up to float rounding).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "daemon/command/CommandProtocol.hpp"
#include "tests/fuzz/FuzzInput.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace qrecover;
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  const daemon::ParseResult parsed = daemon::parseRequest(line);
  fuzz::require(parsed.request.has_value() == parsed.error.empty());
  if (!parsed.request || parsed.request->kind != daemon::RequestKind::kSetpoint) {
    return 0;
  }
  const daemon::Request& request = *parsed.request;
  double norm2 = 0.0;
  for (const float c : request.attitude_wxyz) {
    fuzz::require(std::isfinite(c));
    norm2 += static_cast<double>(c) * static_cast<double>(c);
  }
  fuzz::require(std::abs(norm2 - 1.0) < 1e-5);
  fuzz::require(request.collective_thrust >= 0.0F && request.collective_thrust <= 1.0F);
  // Printed and parsed back, the request is the same up to the re-normalisation's rounding.
  const daemon::ParseResult again = daemon::parseRequest(
      daemon::formatSetpoint(request.attitude_wxyz, request.collective_thrust));
  fuzz::require(again.request.has_value() &&
                again.request->kind == daemon::RequestKind::kSetpoint &&
                again.request->collective_thrust == request.collective_thrust);
  for (std::size_t i = 0; i < 4; ++i) {
    fuzz::require(std::abs(again.request->attitude_wxyz[i] - request.attitude_wxyz[i]) <= 1e-6F);
  }
  return 0;
}
