#include "daemon/command/ControlSocket.hpp"

#include <grp.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace qrecover::daemon {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what, int error) {
  throw std::runtime_error("command socket " + path + ": " + what +
                           (error != 0 ? std::string(": ") + std::strerror(error) : ""));
}

sockaddr_un addressOf(const std::string& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof(address.sun_path)) {
    fail(path, "path must have 1.." + std::to_string(sizeof(address.sun_path) - 1) + " characters",
         0);
  }
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  return address;
}

// bind() and connect() take the generic sockaddr; the cast is the sockets API's own idiom.
const sockaddr* generic(const sockaddr_un& address) {
  return reinterpret_cast<const sockaddr*>(&address);
}

void createParentDirectories(const std::string& path) {
  for (std::size_t slash = path.find('/', 1); slash != std::string::npos;
       slash = path.find('/', slash + 1)) {
    const std::string directory = path.substr(0, slash);
    // 0755: the socket's own mode and group are what restrict access.
    if (::mkdir(directory.c_str(), 0755) != 0 && errno != EEXIST) {
      fail(path, "cannot create directory " + directory, errno);
    }
  }
}

// A socket file nobody listens on is left over from a daemon that died: replace it. One that
// answers belongs to a running daemon, and anything else is not ours to delete.
void removeStaleSocket(const std::string& path, const sockaddr_un& address) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) {
      return;
    }
    fail(path, "cannot stat", errno);
  }
  if (!S_ISSOCK(st.st_mode)) {
    fail(path, "exists and is not a socket; not replacing it", 0);
  }
  // Non-blocking, so that a live daemon with a full backlog answers EAGAIN instead of hanging us.
  const Fd probe(::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
  if (!probe) {
    fail(path, "cannot create a socket", errno);
  }
  if (::connect(probe.get(), generic(address), sizeof(address)) == 0 || errno == EAGAIN) {
    fail(path, "another process is serving it (is qrecoverd already running?)", 0);
  }
  if (errno != ECONNREFUSED) {
    fail(path, "cannot probe the existing socket", errno);
  }
  if (::unlink(path.c_str()) != 0 && errno != ENOENT) {
    fail(path, "cannot remove the stale socket", errno);
  }
}

std::optional<gid_t> lookUpGroup(const std::string& name) {
  std::vector<char> buffer(1024);
  for (;;) {
    group entry{};
    group* result = nullptr;
    const int error = ::getgrnam_r(name.c_str(), &entry, buffer.data(), buffer.size(), &result);
    if (error == ERANGE && buffer.size() < (1U << 20U)) {
      buffer.resize(buffer.size() * 2);
      continue;
    }
    if (error != 0 || result == nullptr) {
      return std::nullopt;
    }
    return entry.gr_gid;
  }
}

// Gives the file to the group (0660) or, failing that, keeps it to its owner (0600). A socket
// made under the group (the unit's Group=) has it already and is not chowned: the unit denies
// the privileged system calls (@privileged), chown among them.
std::optional<gid_t> restrictAccess(const std::string& path, const std::string& group_name,
                                    const WarnFn& warn) {
  std::optional<gid_t> group = lookUpGroup(group_name);
  const std::string fallback = "; falling back to mode 0600 (root and qrecoverd's own user only)";
  if (!group) {
    warn("command socket " + path + ": group '" + group_name + "' does not exist" + fallback);
  } else if (*group != ::getegid() && ::chown(path.c_str(), static_cast<uid_t>(-1), *group) != 0) {
    warn("command socket " + path + ": cannot give it to group '" + group_name +
         "': " + std::strerror(errno) + fallback);
    group.reset();
  }
  if (::chmod(path.c_str(), group ? 0660 : 0600) != 0) {
    fail(path, "cannot set its mode", errno);
  }
  return group;
}

}  // namespace

ControlSocket openControlSocket(const std::string& path, const std::string& group,
                                const WarnFn& warn) {
  const sockaddr_un address = addressOf(path);
  createParentDirectories(path);
  removeStaleSocket(path, address);

  ControlSocket socket;
  socket.path = path;
  socket.fd.reset(::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
  if (!socket.fd) {
    fail(path, "cannot create a socket", errno);
  }
  if (::bind(socket.fd.get(), generic(address), sizeof(address)) != 0) {
    fail(path, "cannot bind", errno);
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    fail(path, "cannot stat after bind", errno);
  }
  socket.dev = st.st_dev;
  socket.ino = st.st_ino;
  try {
    // Before listen(): until then a connect() is refused, so the mode is right before anyone
    // can get in.
    socket.group = restrictAccess(path, group, warn);
    if (::listen(socket.fd.get(), 16) != 0) {
      fail(path, "cannot listen", errno);
    }
  } catch (...) {
    removeControlSocket(socket);
    throw;
  }
  return socket;
}

void removeControlSocket(const ControlSocket& socket) {
  struct stat st {};
  if (::lstat(socket.path.c_str(), &st) == 0 && st.st_dev == socket.dev &&
      st.st_ino == socket.ino) {
    ::unlink(socket.path.c_str());
  }
}

}  // namespace qrecover::daemon
