#pragma once
// UDP sockets bound on 127.0.0.1, as any process may (the privileged ports as root): a squatter
// of the ports Cyclone wants. Released on destruction or by release().
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <vector>

namespace qrecover::testing {

class PortSquatter {
 public:
  explicit PortSquatter(const std::vector<int>& ports) {
    for (const int port : ports) {
      // Close-on-exec: a child started meanwhile (the daemon under test) must not hold them.
      const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
      sockaddr_in address{};
      address.sin_family = AF_INET;
      address.sin_port = htons(static_cast<std::uint16_t>(port));
      address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      if (fd >= 0 && bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0) {
        fds_.push_back(fd);
      } else if (fd >= 0) {
        close(fd);
      }
    }
  }
  ~PortSquatter() { release(); }
  PortSquatter(const PortSquatter&) = delete;
  PortSquatter& operator=(const PortSquatter&) = delete;

  /// Ports bound.
  [[nodiscard]] std::size_t held() const { return fds_.size(); }
  void release() {
    for (const int fd : fds_) {
      close(fd);
    }
    fds_.clear();
  }

 private:
  std::vector<int> fds_;
};

}  // namespace qrecover::testing
