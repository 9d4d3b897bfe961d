#pragma once
// The cycle record's field table as a reader wants it (records/CycleFields.hpp): one markdown row
// per CSV column group, with its member of Cycle_, the IDL type, the unit, the CSV format and
// how qrecover-replay compares it. qrecover-cycle-fields writes it at build time into
// build/docs/cycle-fields.md (docs/TELEMETRY.md points there), so that a new field touches the
// record, the table and the IDL only; tests/telemetry/cycle_fields_test.cpp checks the IDL
// against the same IDL types.
#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>

namespace qrecover::daemon::fields {

/// A member as the IDL declares it.
struct IdlMember {
  std::string type;  ///< "float", "ImuRaw_", ...
  std::string name;
  std::size_t count = 0;  ///< 0: a value, else the array's length
  bool operator==(const IdlMember&) const = default;
};

/// The IDL type of a record member's C++ type (an enumeration travels as its uint8).
template <class T>
std::string idlType() {
  if constexpr (std::is_enum_v<T>) {
    static_assert(std::is_same_v<std::underlying_type_t<T>, std::uint8_t>);
    return "uint8";
  } else if constexpr (std::is_same_v<T, bool>) {
    return "boolean";
  } else if constexpr (std::is_same_v<T, float>) {
    return "float";
  } else if constexpr (std::is_same_v<T, std::int16_t>) {
    return "int16";
  } else if constexpr (std::is_same_v<T, std::uint8_t>) {
    return "uint8";
  } else if constexpr (std::is_same_v<T, std::int32_t>) {
    return "int32";
  } else if constexpr (std::is_same_v<T, std::uint32_t>) {
    return "uint32";
  } else if constexpr (std::is_same_v<T, std::int64_t>) {
    return "int64";
  } else {
    static_assert(std::is_same_v<T, std::uint64_t>, "a type the IDL mapping does not know");
    return "uint64";
  }
}

/// The IDL member of a record member of type T (a std::array: an IDL array).
template <class T>
IdlMember idlMember(const char* name) {
  if constexpr (requires(T t) { t.size(); }) {
    return {idlType<typename T::value_type>(), name, T{}.size()};
  } else {
    return {idlType<T>(), name, 0};
  }
}

/// The markdown table: a header, then one row per field in CSV order.
std::string cycleFieldsMarkdown();

}  // namespace qrecover::daemon::fields
