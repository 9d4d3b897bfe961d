// The configuration loader on any text: it never crashes, and it either yields a configuration
// or names at least one error (file, line, key) — never both, never neither.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "config/ConfigLoader.hpp"
#include "tests/fuzz/FuzzInput.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const qrecover::config::LoadResult result = qrecover::config::loadString(text, "fuzz.toml");
  qrecover::fuzz::require(result.ok() == result.errors.empty());
  if (!result.ok()) {
    for (const auto& error : result.errors) {
      qrecover::fuzz::require(!error.message.empty());
    }
  }
  return 0;
}
