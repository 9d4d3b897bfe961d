#include "config/BoundedFile.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace qrecover::config {
namespace {

const char* fileTypeName(mode_t mode) {
  if (S_ISDIR(mode)) {
    return "a directory";
  }
  if (S_ISFIFO(mode)) {
    return "a FIFO";
  }
  if (S_ISCHR(mode)) {
    return "a character device";
  }
  if (S_ISBLK(mode)) {
    return "a block device";
  }
  if (S_ISSOCK(mode)) {
    return "a socket";
  }
  return "of another kind";
}

struct FdCloser {
  int fd;
  ~FdCloser() { ::close(fd); }
};

}  // namespace

std::optional<std::string> readBoundedRegularFile(const std::filesystem::path& path,
                                                  std::size_t max_bytes, std::string& error) {
  // O_NONBLOCK: opening a FIFO with no writer returns at once instead of waiting for one.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) {
    error = std::string("cannot open: ") + std::strerror(errno);
    return std::nullopt;
  }
  const FdCloser closer{fd};
  struct stat status {};
  if (::fstat(fd, &status) != 0) {
    error = std::string("cannot read: ") + std::strerror(errno);
    return std::nullopt;
  }
  if (!S_ISREG(status.st_mode)) {
    error = std::string("cannot read: is ") + fileTypeName(status.st_mode) + ", not a regular file";
    return std::nullopt;
  }
  if (static_cast<std::size_t>(status.st_size) > max_bytes) {
    error = "cannot read: " + std::to_string(status.st_size) + " bytes, larger than the " +
            std::to_string(max_bytes) + " allowed";
    return std::nullopt;
  }
  // One byte more than allowed, so that a file that grew since fstat is caught too.
  std::string contents(max_bytes + 1, '\0');
  std::size_t size = 0;
  while (size < contents.size()) {
    const ssize_t got = ::read(fd, contents.data() + size, contents.size() - size);
    if (got < 0 && errno == EINTR) {
      continue;
    }
    if (got < 0) {
      error = std::string("cannot read: ") + std::strerror(errno);
      return std::nullopt;
    }
    if (got == 0) {
      break;
    }
    size += static_cast<std::size_t>(got);
  }
  if (size > max_bytes) {
    error = "cannot read: larger than the " + std::to_string(max_bytes) + " bytes allowed";
    return std::nullopt;
  }
  contents.resize(size);
  return contents;
}

}  // namespace qrecover::config
