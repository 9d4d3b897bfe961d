#pragma once
// Reading a small input file that a person names (the configuration, the guard table) without
// trusting what the path points at: a FIFO or a character device would block or never end, and
// a huge file would be read whole. Only a regular file of at most `max_bytes` is read.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

namespace qrecover::config {

/// The largest configuration file qrecoverd reads (the shipped one is about 12 KiB).
inline constexpr std::size_t kMaxConfigBytes = 1U << 20;

/// The contents of `path`, or nothing and `error` ("cannot open: ...", "not a regular file (a
/// FIFO)", "larger than 1048576 bytes"). Opened non-blocking, so a FIFO never blocks the caller.
std::optional<std::string> readBoundedRegularFile(const std::filesystem::path& path,
                                                  std::size_t max_bytes, std::string& error);

}  // namespace qrecover::config
