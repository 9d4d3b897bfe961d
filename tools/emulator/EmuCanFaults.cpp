#include "tools/emulator/EmuCanFaults.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cstring>
#include <utility>

namespace qrecover::emu {

EmuCanFaults::EmuCanFaults(std::string interface) : interface_(std::move(interface)) {}

EmuCanFaults::~EmuCanFaults() {
  stopFlood();
  closeSocket();
}

void EmuCanFaults::closeSocket() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

void EmuCanFaults::stopFlood() noexcept {
  if (flooder_.joinable()) {
    stop_flood_.store(true);
    flooder_.join();
    stop_flood_.store(false);
  }
}

EmuCanFaultCounters EmuCanFaults::counters() const noexcept {
  EmuCanFaultCounters out = counters_;
  out.flood_frames_sent = flood_sent_.load();
  out.flood_frames_refused = flood_refused_.load();
  return out;
}

int EmuCanFaults::openSocket(const std::string& interface) noexcept {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    return -1;
  }
  // It only writes: receiving nothing keeps its queue from filling with the bus's traffic.
  (void)::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, nullptr, 0);
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(::if_nametoindex(interface.c_str()));
  if (address.can_ifindex == 0 ||
      ::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) < 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

bool EmuCanFaults::canErrorFrames(int count) noexcept {
  if (fd_ < 0) {
    fd_ = openSocket(interface_);
  }
  const int fd = fd_;
  if (fd < 0) {
    return false;
  }
  // A stuff error seen by the controller in a frame's data field: a bus error.
  can_frame frame{};
  frame.can_id = CAN_ERR_FLAG | CAN_ERR_PROT | CAN_ERR_BUSERROR;
  frame.len = CAN_ERR_DLC;
  frame.data[2] = CAN_ERR_PROT_STUFF;
  frame.data[3] = CAN_ERR_PROT_LOC_DATA;
  for (int i = 0; i < count; ++i) {
    if (::write(fd, &frame, sizeof frame) == static_cast<ssize_t>(sizeof frame)) {
      ++counters_.error_frames_sent;
    } else {
      ++counters_.error_frames_failed;
    }
  }
  return counters_.error_frames_sent > 0;
}

bool EmuCanFaults::canLink(bool up) noexcept {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    return false;
  }
  ifreq request{};
  std::strncpy(request.ifr_name, interface_.c_str(), IFNAMSIZ - 1);
  bool done = ::ioctl(fd, SIOCGIFFLAGS, &request) == 0;
  if (done) {
    request.ifr_flags =
        static_cast<short>(up ? (request.ifr_flags | IFF_UP) : (request.ifr_flags & ~IFF_UP));
    done = ::ioctl(fd, SIOCSIFFLAGS, &request) == 0;
  }
  ::close(fd);
  if (done) {
    ++counters_.link_changes;
    closeSocket();  // the link's loss leaves an error pending on it: start afresh
  }
  return done;
}

bool EmuCanFaults::canFlood(std::int64_t duration_ns) noexcept {
  stopFlood();
  const int fd = openSocket(interface_);
  if (fd < 0) {
    return false;
  }
  flooder_ = std::thread([this, fd, duration_ns] { flood(fd, duration_ns); });
  return true;
}

void EmuCanFaults::flood(int fd, std::int64_t duration_ns) noexcept {
  const auto monotonic_ns = [] {
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    return std::int64_t{now.tv_sec} * 1'000'000'000 + now.tv_nsec;
  };
  const std::int64_t until_ns = monotonic_ns() + duration_ns;
  can_frame frame{};
  frame.can_id = kFloodFrameId | CAN_EFF_FLAG;
  frame.len = 8;
  while (!stop_flood_.load() && monotonic_ns() < until_ns) {
    while (::write(fd, &frame, sizeof frame) == static_cast<ssize_t>(sizeof frame)) {
      flood_sent_.fetch_add(1);
    }
    flood_refused_.fetch_add(1);  // ENOBUFS: the queue is full, as intended
    // Back at once when the bus has carried a frame: a sleep, however short, lasts milliseconds
    // on a loaded machine, long enough for the queue to drain.
    sched_yield();
  }
  ::close(fd);
}

}  // namespace qrecover::emu
