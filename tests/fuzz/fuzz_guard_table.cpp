// The guard-table loader on any bytes. The first input byte picks how: bit 0 recomputes both
// checksums over the mutated bytes (else nearly every mutation would stop at the checksum and
// the checks behind it would never run), bit 1 expects exactly the parameters the header lists
// (so the value checks and the lookup are reached). Invariants: parse() either returns a table
// or an error naming the source, and a table it accepts gives a finite value (or "outside the
// grid") for every state.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "control/GuardTable.hpp"
#include "tests/fuzz/FuzzInput.hpp"

namespace {

using namespace qrecover;
using control::GuardTableHeader;

void fixChecksums(std::vector<std::byte>& bytes) {
  if (bytes.size() < sizeof(GuardTableHeader)) {
    return;
  }
  GuardTableHeader header;
  std::memcpy(&header, bytes.data(), sizeof header);
  const std::size_t payload = std::min<std::size_t>(static_cast<std::size_t>(header.payloadBytes),
                                                    bytes.size() - sizeof header);
  header.payloadChecksum = control::fnv1a64(bytes.data() + sizeof header, payload);
  header.headerChecksum = control::guardHeaderChecksum(header);
  std::memcpy(bytes.data(), &header, sizeof header);
}

std::vector<control::GuardParameter> parametersOf(const std::vector<std::byte>& bytes) {
  std::vector<control::GuardParameter> out;
  if (bytes.size() < sizeof(GuardTableHeader)) {
    return out;
  }
  GuardTableHeader header;
  std::memcpy(&header, bytes.data(), sizeof header);
  for (std::size_t i = 0;
       i < std::min<std::size_t>(header.parameterCount, control::kGuardTableMaxParameters); ++i) {
    const auto& p = header.parameters[i];
    out.push_back({std::string(p.name, strnlen(p.name, sizeof p.name)), p.value});
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) {
    return 0;
  }
  const std::uint8_t mode = data[0];
  const auto* first = reinterpret_cast<const std::byte*>(data + 1);
  std::vector<std::byte> bytes(first, first + (size - 1));
  if ((mode & 1U) != 0) {
    fixChecksums(bytes);
  }
  const std::vector<control::GuardParameter> expected =
      (mode & 2U) != 0 ? parametersOf(bytes) : std::vector<control::GuardParameter>{};
  std::string error;
  const auto table = control::GuardTable::parse(bytes, expected, "fuzz.qrt", &error);
  fuzz::require(table.has_value() == error.empty());
  if (!table) {
    fuzz::require(error.find("fuzz.qrt") != std::string::npos);
    return 0;
  }
  for (int i = -8; i <= 8; ++i) {
    const double tilt = 0.4 * i;
    for (int j = -8; j <= 8; ++j) {
      const double value = table->axisValue(tilt, 2.5 * j);
      fuzz::require(std::isfinite(value));
    }
  }
  return 0;
}
