#include "config/Constraint.hpp"

#include <algorithm>
#include <bit>
#include <type_traits>

namespace qrecover::config {

namespace {

template <typename... Handlers>
struct Overloaded : Handlers... {
  using Handlers::operator()...;
};
// C++20 deduces this for aggregates; clang 14 (the fuzz build) still needs the guide.
template <typename... Handlers>
Overloaded(Handlers...) -> Overloaded<Handlers...>;

std::string lengthRange(const StringRule& rule) {
  return std::to_string(rule.min_length) + ".." + std::to_string(rule.max_length) +
         " printable characters";
}

// A NUL (TOML's \u0000) would cut a path short where it reaches the C library; a newline or an
// escape sequence in a name would forge lines in the journal. No key needs either.
bool hasControlCharacter(const std::string& text) {
  return std::any_of(text.begin(), text.end(), [](char c) {
    const auto byte = static_cast<unsigned char>(c);
    return byte < 0x20 || byte == 0x7F;
  });
}

}  // namespace

ValueType constrainedType(const Constraint& constraint) {
  return std::visit(Overloaded{
                        [](const IntegerRange&) { return ValueType::kInteger; },
                        [](const IntegerSet&) { return ValueType::kInteger; },
                        [](const FloatRange&) { return ValueType::kFloat; },
                        [](const StringRule&) { return ValueType::kString; },
                        [](const AnyBoolean&) { return ValueType::kBoolean; },
                    },
                    constraint);
}

std::string describeAllowed(const Constraint& constraint) {
  return std::visit(Overloaded{
                        [](const IntegerRange& range) {
                          const std::string text =
                              std::to_string(range.min) + ".." + std::to_string(range.max);
                          return range.power_of_two ? "a power of two in " + text : text;
                        },
                        [](const IntegerSet& set) {
                          std::string text = "{";
                          for (std::size_t i = 0; i < set.allowed.size(); ++i) {
                            text += (i == 0 ? "" : ", ") + std::to_string(set.allowed[i]);
                          }
                          return text + "}";
                        },
                        [](const FloatRange& range) {
                          return formatNumber(range.min) + ".." + formatNumber(range.max);
                        },
                        [](const StringRule& rule) {
                          return rule.absolute_path ? "an absolute path of " + lengthRange(rule)
                                                    : lengthRange(rule);
                        },
                        [](const AnyBoolean&) { return std::string("true or false"); },
                    },
                    constraint);
}

std::optional<std::string> violation(const Constraint& constraint, const Scalar& scalar) {
  using Result = std::optional<std::string>;
  return std::visit(
      Overloaded{
          [&](const IntegerRange& range) -> Result {
            const auto number = std::get<std::int64_t>(scalar);
            if (number < range.min || number > range.max) {
              return "is out of range";
            }
            if (range.power_of_two && !std::has_single_bit(static_cast<std::uint64_t>(number))) {
              return "is not a power of two";
            }
            return std::nullopt;
          },
          [&](const IntegerSet& set) -> Result {
            const auto number = std::get<std::int64_t>(scalar);
            if (std::find(set.allowed.begin(), set.allowed.end(), number) == set.allowed.end()) {
              return "is not one of the allowed values";
            }
            return std::nullopt;
          },
          [&](const FloatRange& range) -> Result {
            const auto number = std::get<double>(scalar);
            // Written so that NaN, which compares false with everything, is out of range too.
            if (!(number >= range.min && number <= range.max)) {
              return "is out of range";
            }
            return std::nullopt;
          },
          [&](const StringRule& rule) -> Result {
            const auto& text = std::get<std::string>(scalar);
            if (text.size() < rule.min_length) {
              return "is too short";
            }
            if (text.size() > rule.max_length) {
              return "is too long";
            }
            if (hasControlCharacter(text)) {
              return "contains a control character";
            }
            if (rule.absolute_path && (text.empty() || text.front() != '/')) {
              return "is not an absolute path";
            }
            return std::nullopt;
          },
          [](const AnyBoolean&) -> Result { return std::nullopt; },
      },
      constraint);
}

}  // namespace qrecover::config
