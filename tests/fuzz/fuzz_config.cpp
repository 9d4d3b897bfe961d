// The configuration loader on any text: it never crashes, and it either yields a configuration
// or names at least one error, never both, never neither; and every error names what a person
// needs to find it: the file, a line and column inside the text (text is never a "whole file"
// error: only opening or reading a file is), and a message.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "config/ConfigLoader.hpp"
#include "tests/fuzz/FuzzInput.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const qrecover::config::LoadResult result = qrecover::config::loadString(text, "fuzz.toml");
  qrecover::fuzz::require(result.ok() == result.errors.empty());
  const auto lines = static_cast<int>(std::count(text.begin(), text.end(), '\n')) + 1;
  for (const auto& error : result.errors) {
    qrecover::fuzz::require(error.file == "fuzz.toml");
    qrecover::fuzz::require(error.line >= 1 && error.line <= lines);
    qrecover::fuzz::require(error.column >= 1);
    qrecover::fuzz::require(!error.message.empty());
    qrecover::fuzz::require(
        error.toString().rfind("fuzz.toml:" + std::to_string(error.line) + ":", 0) == 0);
  }
  return 0;
}
