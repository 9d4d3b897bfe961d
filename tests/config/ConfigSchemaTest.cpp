// The schema table is self-consistent: what it says about each key agrees with the member the
// key is bound to, and its defaults are valid.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <utility>

#include "config/Config.hpp"
#include "config/Schema.hpp"
#include "tests/config/SchemaSamples.hpp"

namespace qrecover::config {
namespace {

std::vector<Scalar> elementsOf(const Value& value) {
  if (const auto* scalar = std::get_if<Scalar>(&value)) {
    return {*scalar};
  }
  return std::get<std::vector<Scalar>>(value);
}

TEST(ConfigSchemaTest, CoversEverySectionAndNamesEachKeyOnce) {
  std::set<std::pair<std::string_view, std::string_view>> seen;
  std::set<std::string_view> sections_with_keys;
  for (const auto& spec : schema()) {
    EXPECT_TRUE(seen.emplace(spec.section, spec.name).second) << spec.dottedKey() << " twice";
    EXPECT_NE(findSection(spec.section), nullptr) << spec.dottedKey();
    EXPECT_EQ(findKey(spec.section, spec.name), &spec);
    sections_with_keys.insert(spec.section);
  }
  EXPECT_EQ(sections_with_keys.size(), sections().size());
}

TEST(ConfigSchemaTest, ConstraintTypeMatchesTheBoundMember) {
  for (const auto& spec : schema()) {
    EXPECT_EQ(constrainedType(spec.allowed), spec.binding.type) << spec.dottedKey();
  }
}

TEST(ConfigSchemaTest, DefaultsHaveTheShapeOfTheKeyAndAreAllowed) {
  for (const auto& spec : schema()) {
    ASSERT_EQ(std::holds_alternative<std::vector<Scalar>>(spec.default_value), spec.isArray())
        << spec.dottedKey();
    const auto elements = elementsOf(spec.default_value);
    if (spec.isArray()) {
      EXPECT_EQ(elements.size(), spec.arrayLength()) << spec.dottedKey();
    }
    for (const auto& element : elements) {
      ASSERT_EQ(typeOf(element), spec.type()) << spec.dottedKey();
      EXPECT_EQ(violation(spec.allowed, element), std::nullopt) << spec.dottedKey();
    }
  }
}

TEST(ConfigSchemaTest, IntegerRangesFitTheMemberType) {
  for (const auto& spec : schema()) {
    if (const auto* range = std::get_if<IntegerRange>(&spec.allowed)) {
      EXPECT_GE(range->min, spec.binding.integer_min) << spec.dottedKey();
      EXPECT_LE(range->max, spec.binding.integer_max) << spec.dottedKey();
      EXPECT_LE(range->min, range->max) << spec.dottedKey();
    }
    if (const auto* set = std::get_if<IntegerSet>(&spec.allowed)) {
      ASSERT_FALSE(set->allowed.empty()) << spec.dottedKey();
      for (const auto number : set->allowed) {
        EXPECT_GE(number, spec.binding.integer_min) << spec.dottedKey();
        EXPECT_LE(number, spec.binding.integer_max) << spec.dottedKey();
      }
    }
  }
}

TEST(ConfigSchemaTest, DescriptionsAreOneSentenceOnOneLine) {
  for (const auto& spec : schema()) {
    ASSERT_FALSE(spec.description.empty()) << spec.dottedKey();
    EXPECT_EQ(spec.description.find('\n'), std::string_view::npos) << spec.dottedKey();
    EXPECT_EQ(spec.description.back(), '.') << spec.dottedKey();
    EXPECT_EQ(spec.description.find('|'), std::string_view::npos)
        << spec.dottedKey() << ": a '|' would break the markdown table";
  }
}

// A name that ends in a unit carries that unit, so `mass_kg` cannot be documented in grams.
TEST(ConfigSchemaTest, UnitSuffixOfTheNameMatchesTheUnit) {
  const std::vector<std::pair<std::string_view, std::string_view>> suffixes = {
      {"_kg_m2", "kg m^2"}, {"_n_m", "N m"},     {"_kg", "kg"},      {"_m", "m"},
      {"_n", "N"},          {"_deg_s", "deg/s"}, {"_m_s2", "m/s^2"}, {"_m_s", "m/s"},
      {"_deg", "deg"},      {"_s", "s"},         {"_ms", "ms"},      {"_hz", "Hz"},
  };
  for (const auto& spec : schema()) {
    for (const auto& [suffix, unit] : suffixes) {
      if (spec.name.ends_with(suffix)) {
        EXPECT_EQ(spec.unit, unit) << spec.dottedKey();
        break;
      }
    }
  }
}

TEST(ConfigSchemaTest, DefaultsComeFromTheTable) {
  const Config config = defaults();
  for (const auto& spec : schema()) {
    EXPECT_EQ(spec.binding.read(config), spec.default_value) << spec.dottedKey();
  }
  // The paper's airframe, spelt out once more by hand.
  EXPECT_DOUBLE_EQ(config.airframe.mass_kg, 0.536);
  EXPECT_DOUBLE_EQ(config.airframe.max_thrust_per_motor_n, 16.95);
  EXPECT_EQ(config.esc.node_ids, (std::array<int, 4>{20, 21, 22, 23}));
  EXPECT_EQ(config.loop.ring_capacity, 4096U);
  EXPECT_EQ(config.can.interface, "can0");
}

// Each key's binding writes a member no other key reads: setting one key changes only it.
TEST(ConfigSchemaTest, EveryKeyIsBoundToItsOwnMember) {
  for (const auto& spec : schema()) {
    Config config = defaults();
    const Value value = test::nonDefaultValue(spec);
    spec.binding.assign(config, value);
    EXPECT_EQ(spec.binding.read(config), value) << spec.dottedKey();
    for (const auto& other : schema()) {
      if (&other != &spec) {
        EXPECT_EQ(other.binding.read(config), other.default_value)
            << spec.dottedKey() << " and " << other.dottedKey() << " share a member";
      }
    }
  }
}

}  // namespace
}  // namespace qrecover::config
