#include "control/GuardTable.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>

namespace qrecover::control {
namespace {

// Two parameters are the same if they agree to this relative tolerance (a retune changes far
// more; text round trips of the config change far less).
constexpr double kParameterTolerance = 1e-9;

bool sameValue(double a, double b) {
  return std::abs(a - b) <= kParameterTolerance * std::max({1.0, std::abs(a), std::abs(b)});
}

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", v);
  return text;
}

std::string nameOf(const GuardTableParameter& p) {
  return std::string(p.name, strnlen(p.name, sizeof p.name));
}

bool fail(std::string* error, std::string_view source, const std::string& what) {
  if (error != nullptr) {
    *error = "guard table " + std::string(source) + ": " + what;
  }
  return false;
}

bool checkHeader(const GuardTableHeader& h, std::size_t size, std::string_view source,
                 std::string* error) {
  if (std::memcmp(h.magic, kGuardTableMagic, sizeof h.magic) != 0) {
    return fail(error, source, "not a guard table (bad magic)");
  }
  if (h.version != kGuardTableVersion || h.headerBytes != sizeof(GuardTableHeader)) {
    return fail(error, source,
                "format version " + std::to_string(h.version) + " (header " +
                    std::to_string(h.headerBytes) + " bytes), this build reads version " +
                    std::to_string(kGuardTableVersion));
  }
  if (guardHeaderChecksum(h) != h.headerChecksum) {
    return fail(error, source, "header checksum mismatch (the file is corrupted)");
  }
  if (size != sizeof(GuardTableHeader) + h.payloadBytes) {
    return fail(error, source,
                "size " + std::to_string(size) + " bytes, the header says " +
                    std::to_string(sizeof(GuardTableHeader) + h.payloadBytes));
  }
  // Node counts are bounded before they are multiplied: the product must not wrap around.
  constexpr std::uint64_t kMaxNodesPerAxis = 1U << 20;
  if (h.dims != 2 || h.periodicMask != 1U || h.nodes[0] < 4 || h.nodes[1] < 2 ||
      h.nodes[0] > kMaxNodesPerAxis || h.nodes[1] > kMaxNodesPerAxis ||
      std::abs(h.min[0] + std::numbers::pi) > 1e-9 ||
      std::abs(h.max[0] - std::numbers::pi) > 1e-9 || !std::isfinite(h.min[1]) ||
      !std::isfinite(h.max[1]) || !(h.max[1] > h.min[1])) {
    return fail(error, source,
                "not a per-axis tilt table (2-D, tilt periodic over [-pi, pi), then the rate)");
  }
  const std::size_t value_bytes =
      h.valueType == static_cast<std::uint32_t>(GuardValueType::kFloat32)   ? 4
      : h.valueType == static_cast<std::uint32_t>(GuardValueType::kFloat64) ? 8
                                                                            : 0;
  if (value_bytes == 0 || h.payloadBytes != h.nodes[0] * h.nodes[1] * value_bytes) {
    return fail(error, source, "value type or payload size inconsistent with the grid");
  }
  if (h.signConvention != static_cast<std::uint32_t>(GuardSignConvention::kInsideNonPositive)) {
    return fail(error, source, "unknown sign convention " + std::to_string(h.signConvention));
  }
  if (h.parameterCount > kGuardTableMaxParameters) {
    return fail(error, source, "parameter count " + std::to_string(h.parameterCount));
  }
  return true;
}

bool checkParameters(const GuardTableHeader& h, std::span<const GuardParameter> expected,
                     std::string_view source, std::string* error) {
  for (const GuardParameter& want : expected) {
    bool found = false;
    for (std::uint32_t i = 0; i < h.parameterCount; ++i) {
      if (nameOf(h.parameters[i]) == want.name) {
        found = true;
        if (!sameValue(h.parameters[i].value, want.value)) {
          return fail(error, source,
                      "computed for " + want.name + " = " + number(h.parameters[i].value) +
                          ", the running config has " + want.name + " = " + number(want.value) +
                          " (regenerate it with qrecover-reach --config)");
        }
      }
    }
    if (!found) {
      return fail(
          error, source,
          "has no parameter " + want.name + " (the running config has " + number(want.value) + ")");
    }
  }
  for (std::uint32_t i = 0; i < h.parameterCount; ++i) {
    const std::string name = nameOf(h.parameters[i]);
    const bool known = std::any_of(expected.begin(), expected.end(),
                                   [&](const GuardParameter& p) { return p.name == name; });
    if (!known) {
      return fail(error, source,
                  "computed for " + name + " = " + number(h.parameters[i].value) +
                      ", which the running config does not have");
    }
  }
  return true;
}

}  // namespace

std::optional<GuardTable> GuardTable::parse(std::span<const std::byte> bytes,
                                            std::span<const GuardParameter> expected,
                                            std::string_view source, std::string* error) {
  GuardTable table;
  if (bytes.size() < sizeof(GuardTableHeader)) {
    fail(error, source, "shorter than a header (" + std::to_string(bytes.size()) + " bytes)");
    return std::nullopt;
  }
  std::memcpy(&table.header_, bytes.data(), sizeof(GuardTableHeader));
  const GuardTableHeader& h = table.header_;
  if (!checkHeader(h, bytes.size(), source, error)) {
    return std::nullopt;
  }
  const std::byte* payload = bytes.data() + sizeof(GuardTableHeader);
  if (fnv1a64(payload, h.payloadBytes) != h.payloadChecksum) {
    fail(error, source, "payload checksum mismatch (the file is corrupted)");
    return std::nullopt;
  }
  if (!checkParameters(h, expected, source, error)) {
    return std::nullopt;
  }
  table.tilt_nodes_ = h.nodes[0];
  table.rate_nodes_ = h.nodes[1];
  const std::size_t count = table.tilt_nodes_ * table.rate_nodes_;
  table.values_.resize(count);
  if (h.valueType == static_cast<std::uint32_t>(GuardValueType::kFloat32)) {
    for (std::size_t n = 0; n < count; ++n) {
      float v = 0.0F;
      std::memcpy(&v, payload + n * sizeof v, sizeof v);
      table.values_[n] = static_cast<double>(v);
    }
  } else {
    std::memcpy(table.values_.data(), payload, count * sizeof(double));
  }
  // A NaN would make every comparison with it false (the guard never holds, silently); an
  // infinity would poison the interpolation. Neither comes out of a solve that went right.
  for (std::size_t n = 0; n < count; ++n) {
    if (!std::isfinite(table.values_[n])) {
      fail(error, source,
           "value " + number(table.values_[n]) + " at node " + std::to_string(n) +
               " is not finite (the solve diverged, or the file was altered and re-sealed)");
      return std::nullopt;
    }
  }
  table.tilt_min_ = h.min[0];
  table.tilt_step_ = (h.max[0] - h.min[0]) / static_cast<double>(table.tilt_nodes_);
  table.rate_min_ = h.min[1];
  table.rate_max_ = h.max[1];
  table.rate_step_ = (h.max[1] - h.min[1]) / static_cast<double>(table.rate_nodes_ - 1);
  return table;
}

double GuardTable::tiltAt(std::size_t i) const noexcept {
  return tilt_min_ + static_cast<double>(i) * tilt_step_;
}

double GuardTable::rateAt(std::size_t j) const noexcept {
  return rate_min_ + static_cast<double>(j) * rate_step_;
}

std::optional<double> GuardTable::parameter(std::string_view name) const noexcept {
  for (std::uint32_t i = 0; i < header_.parameterCount; ++i) {
    if (nameOf(header_.parameters[i]) == name) {
      return header_.parameters[i].value;
    }
  }
  return std::nullopt;
}

double GuardTable::axisValue(double tilt_rad, double rate_rad_s) const noexcept {
  if (!(rate_rad_s >= rate_min_ && rate_rad_s <= rate_max_) || !std::isfinite(tilt_rad)) {
    return kOutsideGrid;
  }
  // Tilt: periodic, wrapped into [0, tilt_nodes).
  const double n_tilt = static_cast<double>(tilt_nodes_);
  double u = (tilt_rad - tilt_min_) / tilt_step_;
  u -= n_tilt * std::floor(u / n_tilt);
  auto i0 = static_cast<std::size_t>(u);
  if (i0 >= tilt_nodes_) {  // u rounded up to n_tilt
    i0 = 0;
    u = 0.0;
  }
  const double fu = u - static_cast<double>(i0);
  const std::size_t i1 = i0 + 1 == tilt_nodes_ ? 0 : i0 + 1;
  // Rate: clamped to the last cell.
  const double v = (rate_rad_s - rate_min_) / rate_step_;
  const std::size_t j0 = std::min(static_cast<std::size_t>(v), rate_nodes_ - 2);
  const double fv = v - static_cast<double>(j0);
  const double* row0 = values_.data() + i0 * rate_nodes_ + j0;
  const double* row1 = values_.data() + i1 * rate_nodes_ + j0;
  const double a = row0[0] + fv * (row0[1] - row0[0]);
  const double b = row1[0] + fv * (row1[1] - row1[0]);
  return a + fu * (b - a);
}

double GuardTable::value(const GuardState& state) const noexcept {
  return std::max(axisValue(state.tilt_rad.x(), state.rate_rad_s.x()),
                  axisValue(state.tilt_rad.y(), state.rate_rad_s.y()));
}

bool GuardTable::covers(const GuardState& state) const noexcept {
  const auto on_grid = [this](double rate) { return rate >= rate_min_ && rate <= rate_max_; };
  return on_grid(state.rate_rad_s.x()) && on_grid(state.rate_rad_s.y());
}

}  // namespace qrecover::control
