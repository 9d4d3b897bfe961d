// control::GuardTable: validation of the file's bytes and the bilinear lookup, on tables built
// here byte by byte from the format (control/GuardTableFormat.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <vector>

#include "control/GuardTable.hpp"

namespace qrecover::control {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr std::size_t kTilt = 36;
constexpr std::size_t kRate = 11;
constexpr double kRateMax = 10.0;

// V = 0.1 tilt + 0.05 rate - 0.2 away from the wrap (linear: bilinear interpolation is exact).
double linear(double tilt, double rate) {
  return 0.1 * tilt + 0.05 * rate - 0.2;
}

std::vector<std::byte> makeTable(const std::vector<GuardParameter>& parameters) {
  GuardTableHeader h;
  std::memset(&h, 0, sizeof h);
  std::memcpy(h.magic, kGuardTableMagic, sizeof h.magic);
  h.version = kGuardTableVersion;
  h.headerBytes = sizeof h;
  h.dims = 2;
  h.valueType = static_cast<std::uint32_t>(GuardValueType::kFloat64);
  h.setKind = static_cast<std::uint32_t>(GuardSetKind::kReachableTube);
  h.roles = kGuardDisturbanceMaximizes;
  h.signConvention = static_cast<std::uint32_t>(GuardSignConvention::kInsideNonPositive);
  h.nodes[0] = kTilt;
  h.nodes[1] = kRate;
  h.min[0] = -kPi;
  h.max[0] = kPi;
  h.min[1] = -kRateMax;
  h.max[1] = kRateMax;
  h.periodicMask = 1;
  h.parameterCount = static_cast<std::uint32_t>(parameters.size());
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    std::strncpy(h.parameters[i].name, parameters[i].name.c_str(), sizeof h.parameters[i].name - 1);
    h.parameters[i].value = parameters[i].value;
  }
  std::vector<double> values(kTilt * kRate);
  for (std::size_t i = 0; i < kTilt; ++i) {
    for (std::size_t j = 0; j < kRate; ++j) {
      const double tilt = -kPi + 2.0 * kPi * static_cast<double>(i) / kTilt;
      const double rate = -kRateMax + 2.0 * kRateMax * static_cast<double>(j) / (kRate - 1);
      values[i * kRate + j] = linear(tilt, rate);
    }
  }
  h.payloadBytes = values.size() * sizeof(double);
  h.payloadChecksum = fnv1a64(values.data(), h.payloadBytes);
  h.headerChecksum = guardHeaderChecksum(h);
  std::vector<std::byte> bytes(sizeof h + h.payloadBytes);
  std::memcpy(bytes.data(), &h, sizeof h);
  std::memcpy(bytes.data() + sizeof h, values.data(), h.payloadBytes);
  return bytes;
}

const std::vector<GuardParameter> kParams{{"recovery.attitude_gain", 8.0},
                                          {"airframe.inertia_kg_m2[0]", 2.4e-3}};

TEST(GuardTable, ParsesAndInterpolatesBilinearly) {
  const auto bytes = makeTable(kParams);
  std::string error;
  const auto table = GuardTable::parse(bytes, kParams, "t.qrt", &error);
  ASSERT_TRUE(table) << error;
  EXPECT_EQ(table->tiltNodes(), kTilt);
  for (const double tilt : {-2.0, -0.33, 0.0, 0.71, 2.5}) {
    for (const double rate : {-9.9, -3.3, 0.0, 4.25, 10.0}) {
      EXPECT_NEAR(table->axisValue(tilt, rate), linear(tilt, rate), 1e-12) << tilt << " " << rate;
    }
  }
  EXPECT_EQ(table->parameter("recovery.attitude_gain"), 8.0);
}

TEST(GuardTable, TiltWrapsAndRateOutsideTheGridIsOutside) {
  const auto bytes = makeTable(kParams);
  const auto table = GuardTable::parse(bytes, kParams, "t.qrt", nullptr);
  ASSERT_TRUE(table);
  EXPECT_NEAR(table->axisValue(0.3 + 2.0 * kPi, 1.0), table->axisValue(0.3, 1.0), 1e-12);
  EXPECT_NEAR(table->axisValue(0.3 - 4.0 * kPi, 1.0), table->axisValue(0.3, 1.0), 1e-12);
  // Between the last node (pi - step) and the first (-pi): a mix of both.
  const double last = table->nodeValue(kTilt - 1, 5);
  const double first = table->nodeValue(0, 5);
  const double step = 2.0 * kPi / kTilt;
  EXPECT_NEAR(table->axisValue(kPi - step / 2.0, 0.0), 0.5 * (last + first), 1e-12);
  EXPECT_EQ(table->axisValue(0.0, 10.01), GuardTable::kOutsideGrid);
  EXPECT_EQ(table->axisValue(0.0, -10.01), GuardTable::kOutsideGrid);
  EXPECT_EQ(table->axisValue(std::nan(""), 0.0), GuardTable::kOutsideGrid);
}

TEST(GuardTable, TheGuardIsTheWorseOfTheTwoAxes) {
  const auto bytes = makeTable(kParams);
  const auto table = GuardTable::parse(bytes, kParams, "t.qrt", nullptr);
  ASSERT_TRUE(table);
  GuardState s;
  s.tilt_rad = {0.5, -1.0};
  s.rate_rad_s = {1.0, 2.0};
  // The table interpolates and linear() computes the same plane by other expressions: with FMA
  // contraction (GCC's default on aarch64) they round apart by a few ulps (5 on arm64).
  EXPECT_NEAR(table->value(s), std::max(linear(0.5, 1.0), linear(-1.0, 2.0)), 1e-12);
  s.rate_rad_s.y() = 20.0;
  EXPECT_EQ(table->value(s), GuardTable::kOutsideGrid);
  EXPECT_FALSE(table->inside(s));
}

std::string parseError(const std::vector<std::byte>& bytes,
                       const std::vector<GuardParameter>& expected) {
  std::string error;
  EXPECT_FALSE(GuardTable::parse(bytes, expected, "/x/guard.qrt", &error));
  return error;
}

TEST(GuardTable, RefusesACorruptedPayloadOrHeader) {
  auto bytes = makeTable(kParams);
  bytes[sizeof(GuardTableHeader) + 100] ^= std::byte{0x01};
  EXPECT_NE(parseError(bytes, kParams).find("payload checksum"), std::string::npos);
  bytes = makeTable(kParams);
  bytes[40] ^= std::byte{0x10};
  EXPECT_NE(parseError(bytes, kParams).find("header checksum"), std::string::npos);
  bytes = makeTable(kParams);
  bytes.pop_back();
  EXPECT_NE(parseError(bytes, kParams).find("size"), std::string::npos);
  bytes = makeTable(kParams);
  bytes[0] = std::byte{'X'};
  EXPECT_NE(parseError(bytes, kParams).find("magic"), std::string::npos);
  bytes.resize(100);
  EXPECT_NE(parseError(bytes, kParams).find("shorter"), std::string::npos);
}

// Rewrites both checksums after an edit: what a file altered on purpose (or a solver bug) looks
// like, so that the checks behind the checksums are what refuses it.
void reseal(std::vector<std::byte>& bytes) {
  GuardTableHeader h;
  std::memcpy(&h, bytes.data(), sizeof h);
  h.payloadChecksum = fnv1a64(bytes.data() + sizeof h, bytes.size() - sizeof h);
  h.headerChecksum = guardHeaderChecksum(h);
  std::memcpy(bytes.data(), &h, sizeof h);
}

template <typename Edit>
std::vector<std::byte> editedHeader(Edit edit) {
  auto bytes = makeTable(kParams);
  GuardTableHeader h;
  std::memcpy(&h, bytes.data(), sizeof h);
  edit(h);
  std::memcpy(bytes.data(), &h, sizeof h);
  reseal(bytes);
  return bytes;
}

// Found by tests/fuzz/fuzz_guard_table: a sealed table with a NaN value was accepted, and its
// lookup returned NaN (for which "value <= 0" is false: a guard that silently never holds).
TEST(GuardTable, RefusesNonFiniteValuesAndBoundsAndWrappingNodeCountsEvenWhenSealed) {
  auto bytes = makeTable(kParams);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(bytes.data() + sizeof(GuardTableHeader) + 8 * 17, &nan, sizeof nan);
  reseal(bytes);
  EXPECT_NE(parseError(bytes, kParams).find("node 17 is not finite"), std::string::npos);

  bytes = editedHeader(
      [](GuardTableHeader& h) { h.min[1] = -std::numeric_limits<double>::infinity(); });
  EXPECT_NE(parseError(bytes, kParams).find("not a per-axis tilt table"), std::string::npos);

  // 2^33 x 2^31 nodes of 8 bytes wrap around to a payload of 0 bytes.
  bytes = editedHeader([](GuardTableHeader& h) {
    h.nodes[0] = 1ULL << 33;
    h.nodes[1] = 1ULL << 31;
    h.payloadBytes = h.nodes[0] * h.nodes[1] * 8;
  });
  bytes.resize(sizeof(GuardTableHeader));
  reseal(bytes);
  EXPECT_NE(parseError(bytes, kParams).find("not a per-axis tilt table"), std::string::npos);
}

TEST(GuardTable, RefusesOtherParametersNamingBothValuesAndTheFile) {
  const auto bytes = makeTable(kParams);
  std::vector<GuardParameter> running = kParams;
  running[0].value = 9.5;
  const std::string error = parseError(bytes, running);
  EXPECT_NE(error.find("/x/guard.qrt"), std::string::npos) << error;
  EXPECT_NE(error.find("recovery.attitude_gain = 8"), std::string::npos) << error;
  EXPECT_NE(error.find("recovery.attitude_gain = 9.5"), std::string::npos) << error;

  running = kParams;
  running.push_back({"airframe.mass_kg", 0.536});
  EXPECT_NE(parseError(bytes, running).find("has no parameter airframe.mass_kg"),
            std::string::npos);
  running = {kParams[0]};
  EXPECT_NE(parseError(bytes, running).find("airframe.inertia_kg_m2[0]"), std::string::npos);
}

}  // namespace
}  // namespace qrecover::control
