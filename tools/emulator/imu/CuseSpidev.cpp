#include "tools/emulator/imu/CuseSpidev.hpp"

// libfuse 3.14's API (Debian 12).
#define FUSE_USE_VERSION 314
#include <cuse_lowlevel.h>
#include <fcntl.h>
#include <linux/spi/spidev.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/eventfd.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <system_error>
#include <thread>
#include <vector>

namespace qrecover::emu {
namespace {

constexpr const char* kCuseDevice = "/dev/cuse";
constexpr std::uint32_t kSupportedModeBits = SPI_CPHA | SPI_CPOL;
constexpr std::uint32_t kDefaultSpeedHz = 500'000;
constexpr std::uint8_t kBitsPerWord = 8;
constexpr auto kStartTimeout = std::chrono::seconds(5);
constexpr auto kNodeTimeout = std::chrono::seconds(2);
// SPI_IOC_MESSAGE(n) is _IOW(SPI_IOC_MAGIC, 0, char[n * sizeof(spi_ioc_transfer)]).
constexpr unsigned int kMessageNumber = 0;

bool validDeviceName(const std::string& name) {
  if (name.empty() || name.size() > 64) {
    return false;
  }
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
  });
}

bool pathExists(const std::string& path) {
  struct stat status {};
  return ::stat(path.c_str(), &status) == 0;
}

// Waits until pathExists(path) == exists, polling every millisecond, at most `timeout`.
bool waitForPath(const std::string& path, bool exists, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (pathExists(path) != exists) {
    if (std::chrono::steady_clock::now() >= deadline) {
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

void* userPointer(std::uint64_t address) {
  return reinterpret_cast<void*>(static_cast<std::uintptr_t>(address));
}

}  // namespace

struct CuseSpidev::Server {
  Server(std::string name, spi::SpiBus& bus)
      : device_name(std::move(name)), path("/dev/" + device_name), peripheral(bus) {}

  ~Server() {
    if (session != nullptr) {
      fuse_session_destroy(session);  // closes the /dev/cuse descriptor: the node goes away
    }
    if (wake_fd >= 0) {
      ::close(wake_fd);
    }
  }
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  const std::string device_name;
  const std::string path;
  spi::SpiBus& peripheral;

  fuse_session* session = nullptr;
  int cuse_fd = -1;  // owned by the session once mounted
  int wake_fd = -1;  // eventfd: stop() wakes the loop through it
  std::thread thread;

  // Start-up handshake between start() and the server thread.
  std::mutex state_mutex;
  std::condition_variable state_changed;
  bool init_done = false;
  bool init_refused = false;  // the kernel aborted the connection after CUSE_INIT
  bool loop_ended = false;

  // Set by clients, read by anyone.
  std::atomic<std::uint32_t> mode{0};
  std::atomic<std::uint32_t> speed_hz{kDefaultSpeedHz};

  std::atomic<std::uint64_t> messages{0};
  std::atomic<std::uint64_t> transfers{0};
  std::atomic<std::uint64_t> bytes{0};
  std::atomic<std::uint64_t> errors{0};
  std::atomic<std::uint64_t> rejected{0};

  // Server-thread buffers, allocated once: the message's bytes laid end to end.
  std::vector<std::uint8_t> tx = std::vector<std::uint8_t>(kMaxMessageBytes);
  std::vector<std::uint8_t> rx = std::vector<std::uint8_t>(kMaxMessageBytes);
  std::vector<std::uint8_t> out = std::vector<std::uint8_t>(kMaxMessageBytes);
  std::array<spi_ioc_transfer, kMaxTransfersPerMessage> xfers{};
  std::array<iovec, 1 + kMaxTransfersPerMessage> in_iov{};
  std::array<iovec, kMaxTransfersPerMessage> out_iov{};

  static Server& of(fuse_req_t req) { return *static_cast<Server*>(fuse_req_userdata(req)); }

  void reject(fuse_req_t req, int error_number) {
    rejected.fetch_add(1, std::memory_order_relaxed);
    fuse_reply_err(req, error_number);
  }

  // One chip-select assertion: the peripheral sees tx[offset, offset + length).
  bool assertion(std::size_t offset, std::size_t length) {
    if (length == 0) {
      return true;
    }
    transfers.fetch_add(1, std::memory_order_relaxed);
    bytes.fetch_add(length, std::memory_order_relaxed);
    const bool ok = peripheral.transfer(std::span(tx).subspan(offset, length),
                                        std::span(rx).subspan(offset, length));
    if (!ok) {
      errors.fetch_add(1, std::memory_order_relaxed);
    }
    return ok;
  }

  // The unrestricted-ioctl protocol: the first call carries no data; the handler answers with
  // the user buffers it wants to read (in) and write (out), and the kernel calls again with the
  // in-buffers copied in, concatenated, and room for the out-buffers. True if the data is here.
  static bool haveData(fuse_req_t req, void* arg, std::size_t in_len, std::size_t out_len,
                       std::size_t in_size, std::size_t out_size) {
    if (in_size >= in_len && out_size >= out_len) {
      return true;
    }
    const iovec in{arg, in_len};
    const iovec out{arg, out_len};
    fuse_reply_ioctl_retry(req, in_len > 0 ? &in : nullptr, in_len > 0 ? 1 : 0,
                           out_len > 0 ? &out : nullptr, out_len > 0 ? 1 : 0);
    return false;
  }

  template <typename T>
  static bool readArgument(fuse_req_t req, void* arg, const void* in_buf, std::size_t in_size,
                           T& value) {
    if (!haveData(req, arg, sizeof(T), 0, in_size, 0)) {
      return false;
    }
    std::memcpy(&value, in_buf, sizeof(T));
    return true;
  }

  template <typename T>
  static void replyValue(fuse_req_t req, void* arg, std::size_t out_size, T value) {
    if (haveData(req, arg, 0, sizeof(T), 0, out_size)) {
      fuse_reply_ioctl(req, 0, &value, sizeof(T));
    }
  }

  void setMode(fuse_req_t req, std::uint32_t value) {
    // spidev refuses bits outside SPI_MODE_MASK; spi_setup() those the controller lacks.
    if ((value & ~kSupportedModeBits) != 0) {
      reject(req, EINVAL);
      return;
    }
    mode.store(value, std::memory_order_relaxed);
    fuse_reply_ioctl(req, 0, nullptr, 0);
  }

  void message(fuse_req_t req, unsigned int cmd, void* arg, const void* in_buf, std::size_t in_size,
               std::size_t out_size) {
    const std::size_t array_size = _IOC_SIZE(cmd);
    if (array_size % sizeof(spi_ioc_transfer) != 0) {
      reject(req, EINVAL);
      return;
    }
    const std::size_t count = array_size / sizeof(spi_ioc_transfer);
    if (count == 0) {  // spidev: an empty message does nothing and returns 0
      fuse_reply_ioctl(req, 0, nullptr, 0);
      return;
    }
    if (count > kMaxTransfersPerMessage) {
      reject(req, EMSGSIZE);
      return;
    }
    // Phase 1: fetch the transfer array.
    if (!haveData(req, arg, array_size, 0, in_size, 0)) {
      return;
    }
    std::memcpy(xfers.data(), in_buf, array_size);
    std::size_t total = 0;
    std::size_t tx_total = 0;
    std::size_t rx_total = 0;
    for (std::size_t i = 0; i < count; ++i) {
      const spi_ioc_transfer& x = xfers[i];
      if ((x.bits_per_word != 0 && x.bits_per_word != kBitsPerWord) || x.tx_nbits > 1 ||
          x.rx_nbits > 1) {
        reject(req, EINVAL);
        return;
      }
      total += x.len;
      tx_total += x.tx_buf != 0 ? x.len : 0;
      rx_total += x.rx_buf != 0 ? x.len : 0;
    }
    if (total > kMaxMessageBytes) {
      reject(req, EMSGSIZE);
      return;
    }
    // Phase 2: fetch every tx buffer and prepare every rx buffer.
    if (in_size < array_size + tx_total || out_size < rx_total) {
      std::size_t in_count = 0;
      std::size_t out_count = 0;
      in_iov[in_count++] = iovec{arg, array_size};
      for (std::size_t i = 0; i < count; ++i) {
        const spi_ioc_transfer& x = xfers[i];
        if (x.len == 0) {
          continue;
        }
        if (x.tx_buf != 0) {
          in_iov[in_count++] = iovec{userPointer(x.tx_buf), x.len};
        }
        if (x.rx_buf != 0) {
          out_iov[out_count++] = iovec{userPointer(x.rx_buf), x.len};
        }
      }
      fuse_reply_ioctl_retry(req, in_iov.data(), in_count, out_iov.data(), out_count);
      return;
    }
    // Phase 3: everything is here. Lay the tx bytes end to end (zeros where tx_buf == 0).
    const auto* tx_data = static_cast<const std::uint8_t*>(in_buf) + array_size;
    std::size_t offset = 0;
    for (std::size_t i = 0; i < count; ++i) {
      const spi_ioc_transfer& x = xfers[i];
      if (x.tx_buf != 0) {
        std::memcpy(tx.data() + offset, tx_data, x.len);
        tx_data += x.len;
      } else {
        std::memset(tx.data() + offset, 0, x.len);
      }
      offset += x.len;
    }
    // One peripheral transfer per chip-select assertion: cs_change on a transfer other than
    // the last deselects after it (on the last it would only keep CS asserted afterwards).
    messages.fetch_add(1, std::memory_order_relaxed);
    std::size_t start = 0;
    offset = 0;
    for (std::size_t i = 0; i < count; ++i) {
      offset += xfers[i].len;
      const bool last = i + 1 == count;
      if (last || xfers[i].cs_change != 0) {
        if (!assertion(start, offset - start)) {
          fuse_reply_err(req, EIO);
          return;
        }
        start = offset;
      }
    }
    // The received bytes of every transfer with an rx buffer, in order, fill the out-iovecs.
    std::size_t out_length = 0;
    offset = 0;
    for (std::size_t i = 0; i < count; ++i) {
      const spi_ioc_transfer& x = xfers[i];
      if (x.rx_buf != 0) {
        std::memcpy(out.data() + out_length, rx.data() + offset, x.len);
        out_length += x.len;
      }
      offset += x.len;
    }
    fuse_reply_ioctl(req, static_cast<int>(total), out.data(), out_length);
  }

  // --- the CUSE operations ---

  static void onInitDone(void* userdata) {
    auto& self = *static_cast<Server*>(userdata);
    // cuse.ko creates the device while it takes our CUSE_INIT reply, in the writing thread, and
    // aborts the connection when it cannot (a name in use): poll() then reports POLLERR.
    pollfd check{self.cuse_fd, POLLIN, 0};
    const bool refused = ::poll(&check, 1, 0) == 1 && (check.revents & (POLLERR | POLLHUP)) != 0;
    const std::lock_guard lock(self.state_mutex);
    self.init_done = true;
    self.init_refused = refused;
    self.state_changed.notify_all();
  }

  static void onOpen(fuse_req_t req, fuse_file_info* fi) {
    fi->nonseekable = 1;
    fuse_reply_open(req, fi);
  }

  static void onRead(fuse_req_t req, std::size_t size, off_t /*offset*/, fuse_file_info*) {
    Server& self = of(req);
    if (size > kMaxMessageBytes) {
      self.reject(req, EMSGSIZE);
      return;
    }
    std::memset(self.tx.data(), 0, size);
    self.messages.fetch_add(1, std::memory_order_relaxed);
    if (!self.assertion(0, size)) {
      fuse_reply_err(req, EIO);
      return;
    }
    fuse_reply_buf(req, reinterpret_cast<const char*>(self.rx.data()), size);
  }

  static void onWrite(fuse_req_t req, const char* buf, std::size_t size, off_t /*offset*/,
                      fuse_file_info*) {
    Server& self = of(req);
    if (size > kMaxMessageBytes) {
      self.reject(req, EMSGSIZE);
      return;
    }
    std::memcpy(self.tx.data(), buf, size);
    self.messages.fetch_add(1, std::memory_order_relaxed);
    if (!self.assertion(0, size)) {
      fuse_reply_err(req, EIO);
      return;
    }
    fuse_reply_write(req, size);
  }

  static void onIoctl(fuse_req_t req, int signed_cmd, void* arg, fuse_file_info*,
                      unsigned int /*flags*/, const void* in_buf, std::size_t in_size,
                      std::size_t out_size) {
    Server& self = of(req);
    const auto cmd = static_cast<unsigned int>(signed_cmd);
    std::uint8_t byte = 0;
    std::uint32_t word = 0;
    switch (cmd) {
      case SPI_IOC_RD_MODE:
        replyValue(req, arg, out_size, static_cast<std::uint8_t>(self.mode.load()));
        return;
      case SPI_IOC_RD_MODE32:
        replyValue(req, arg, out_size, self.mode.load());
        return;
      case SPI_IOC_WR_MODE:
        if (readArgument(req, arg, in_buf, in_size, byte)) {
          self.setMode(req, byte);
        }
        return;
      case SPI_IOC_WR_MODE32:
        if (readArgument(req, arg, in_buf, in_size, word)) {
          self.setMode(req, word);
        }
        return;
      case SPI_IOC_RD_LSB_FIRST:
        replyValue(req, arg, out_size, std::uint8_t{0});
        return;
      case SPI_IOC_WR_LSB_FIRST:
        if (readArgument(req, arg, in_buf, in_size, byte)) {
          if (byte != 0) {
            self.reject(req, EINVAL);  // the emulated controller shifts MSB first only
          } else {
            fuse_reply_ioctl(req, 0, nullptr, 0);
          }
        }
        return;
      case SPI_IOC_RD_BITS_PER_WORD:
        replyValue(req, arg, out_size, kBitsPerWord);
        return;
      case SPI_IOC_WR_BITS_PER_WORD:
        if (readArgument(req, arg, in_buf, in_size, byte)) {
          if (byte != 0 && byte != kBitsPerWord) {
            self.reject(req, EINVAL);
          } else {
            fuse_reply_ioctl(req, 0, nullptr, 0);
          }
        }
        return;
      case SPI_IOC_RD_MAX_SPEED_HZ:
        replyValue(req, arg, out_size, self.speed_hz.load());
        return;
      case SPI_IOC_WR_MAX_SPEED_HZ:
        if (readArgument(req, arg, in_buf, in_size, word)) {
          if (word == 0) {
            self.reject(req, EINVAL);
          } else {
            self.speed_hz.store(word);
            fuse_reply_ioctl(req, 0, nullptr, 0);
          }
        }
        return;
      default:
        break;
    }
    // SPI_IOC_MESSAGE(n): spidev matches type, number and direction, whatever the size.
    if (_IOC_TYPE(cmd) == SPI_IOC_MAGIC && _IOC_NR(cmd) == kMessageNumber &&
        _IOC_DIR(cmd) == _IOC_WRITE) {
      self.message(req, cmd, arg, in_buf, in_size, out_size);
      return;
    }
    self.reject(req, ENOTTY);
  }

  // The session loop, single-threaded: waits on the CUSE channel and on wake_fd, so that stop()
  // ends it without a request having to arrive.
  void run() {
    fuse_buf buffer{};
    std::array<pollfd, 2> fds{pollfd{cuse_fd, POLLIN, 0}, pollfd{wake_fd, POLLIN, 0}};
    while (fuse_session_exited(session) == 0) {
      fds[0].revents = 0;
      fds[1].revents = 0;
      if (::poll(fds.data(), fds.size(), -1) < 0) {
        if (errno == EINTR) {
          continue;
        }
        break;
      }
      if (fds[1].revents != 0) {
        fuse_session_exit(session);
        break;
      }
      if ((fds[0].revents & (POLLERR | POLLHUP | POLLNVAL)) != 0) {
        break;  // the kernel aborted the connection
      }
      if ((fds[0].revents & POLLIN) == 0) {
        continue;
      }
      const int received = fuse_session_receive_buf(session, &buffer);
      if (received == -EINTR || received == -EAGAIN) {
        continue;
      }
      if (received <= 0) {
        break;  // 0: the connection is gone (ENODEV)
      }
      fuse_session_process_buf(session, &buffer);
    }
    std::free(buffer.mem);
    const std::lock_guard lock(state_mutex);
    loop_ended = true;
    state_changed.notify_all();
  }
};

std::unique_ptr<CuseSpidev> CuseSpidev::start(const std::string& device_name,
                                              spi::SpiBus& peripheral, std::string* error) {
  const auto fail = [&](const std::string& why) -> std::unique_ptr<CuseSpidev> {
    if (error != nullptr) {
      *error = "CUSE spidev \"/dev/" + device_name + "\": " + why;
    }
    return nullptr;
  };
  if (!validDeviceName(device_name)) {
    return fail("a device name has 1 to 64 characters of A-Z a-z 0-9 . _ -");
  }
  auto server = std::make_unique<Server>(device_name, peripheral);
  if (pathExists(server->path)) {
    return fail("the node already exists (another device of that name)");
  }
  server->cuse_fd = ::open(kCuseDevice, O_RDWR | O_CLOEXEC);
  if (server->cuse_fd < 0) {
    const int open_errno = errno;
    if (open_errno == ENOENT || open_errno == ENODEV || open_errno == ENXIO) {
      return fail(
          "/dev/cuse not found: load the cuse module (modprobe cuse); the test VM does "
          "this");
    }
    if (open_errno == EACCES || open_errno == EPERM) {
      return fail("cannot open /dev/cuse: a CUSE device needs root (" +
                  std::system_category().message(open_errno) + ")");
    }
    return fail("cannot open /dev/cuse: " + std::system_category().message(open_errno));
  }
  server->wake_fd = ::eventfd(0, EFD_CLOEXEC);
  if (server->wake_fd < 0) {
    const int eventfd_errno = errno;
    ::close(server->cuse_fd);
    return fail("eventfd: " + std::system_category().message(eventfd_errno));
  }

  // CUSE_INIT announces the name; major and minor 0 let the kernel choose the numbers.
  const std::string dev_info = "DEVNAME=" + device_name;
  const char* dev_info_argv[] = {dev_info.c_str()};
  cuse_info info{};
  info.dev_info_argc = 1;
  info.dev_info_argv = dev_info_argv;
  info.flags = CUSE_UNRESTRICTED_IOCTL;  // SPI_IOC_MESSAGE points at further user buffers
  cuse_lowlevel_ops ops{};
  ops.init_done = &Server::onInitDone;
  ops.open = &Server::onOpen;
  ops.read = &Server::onRead;
  ops.write = &Server::onWrite;
  ops.ioctl = &Server::onIoctl;
  // No cuse_lowlevel_setup(): it installs process-wide signal handlers and may daemonize.
  std::string program = "qrecover-cuse-spidev";
  std::array<char*, 2> argv{program.data(), nullptr};
  fuse_args args{1, argv.data(), 0};
  server->session = cuse_lowlevel_new(&args, &info, &ops, server.get());
  fuse_opt_free_args(&args);
  if (server->session == nullptr) {
    ::close(server->cuse_fd);
    return fail("cuse_lowlevel_new failed");
  }
  // "/dev/fd/N" hands the session a channel opened already; it closes it when destroyed.
  const std::string channel = "/dev/fd/" + std::to_string(server->cuse_fd);
  if (fuse_session_mount(server->session, channel.c_str()) != 0) {
    ::close(server->cuse_fd);
    return fail("fuse_session_mount(" + channel + ") failed");
  }

  Server* raw = server.get();
  raw->thread = std::thread([raw] { raw->run(); });
  std::unique_ptr<CuseSpidev> device(new CuseSpidev(std::move(server)));
  {
    std::unique_lock lock(raw->state_mutex);
    if (!raw->state_changed.wait_for(lock, kStartTimeout,
                                     [raw] { return raw->init_done || raw->loop_ended; })) {
      lock.unlock();
      return fail("no CUSE_INIT from the kernel within 5 s");
    }
    if (raw->init_refused || !raw->init_done) {
      lock.unlock();
      return fail("the kernel refused the device (is the name in use?)");
    }
  }
  if (!waitForPath(raw->path, true, kNodeTimeout)) {
    return fail("the node did not appear within 2 s (is devtmpfs mounted on /dev?)");
  }
  return device;
}

CuseSpidev::CuseSpidev(std::unique_ptr<Server> server) noexcept : server_(std::move(server)) {}

CuseSpidev::~CuseSpidev() {
  stop();
}

void CuseSpidev::stop() noexcept {
  if (!server_->thread.joinable()) {
    return;
  }
  const std::uint64_t one = 1;
  // An eventfd write of 1 cannot block or fail short here (the counter is far from overflow).
  [[maybe_unused]] const ssize_t written = ::write(server_->wake_fd, &one, sizeof one);
  server_->thread.join();
  if (server_->session != nullptr) {
    fuse_session_destroy(server_->session);
    server_->session = nullptr;
  }
  waitForPath(server_->path, false, kNodeTimeout);
}

bool CuseSpidev::pinServerThread(int cpu, std::string* error) {
  const auto fail = [&](const std::string& why) {
    if (error != nullptr) {
      *error = "CUSE spidev \"" + server_->path + "\": pin the server thread to CPU " +
               std::to_string(cpu) + ": " + why;
    }
    return false;
  };
  if (cpu < 0 || cpu >= CPU_SETSIZE) {
    return fail("no such CPU");
  }
  if (!server_->thread.joinable()) {
    return fail("the device is stopped");
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(static_cast<std::size_t>(cpu), &set);
  const int result = ::pthread_setaffinity_np(server_->thread.native_handle(), sizeof set, &set);
  if (result != 0) {
    return fail(std::system_category().message(result));
  }
  return true;
}

const std::string& CuseSpidev::devicePath() const noexcept {
  return server_->path;
}

CuseSpidevCounters CuseSpidev::counters() const noexcept {
  CuseSpidevCounters c;
  c.messages = server_->messages.load(std::memory_order_relaxed);
  c.transfers = server_->transfers.load(std::memory_order_relaxed);
  c.bytes = server_->bytes.load(std::memory_order_relaxed);
  c.errors = server_->errors.load(std::memory_order_relaxed);
  c.rejected = server_->rejected.load(std::memory_order_relaxed);
  return c;
}

std::uint32_t CuseSpidev::mode() const noexcept {
  return server_->mode.load();
}

std::uint32_t CuseSpidev::speedHz() const noexcept {
  return server_->speed_hz.load();
}

}  // namespace qrecover::emu
