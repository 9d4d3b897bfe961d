#include "tests/command/CommandTestSupport.hpp"

#include <fcntl.h>
#include <grp.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <pwd.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "daemon/core/LoopCore.hpp"

namespace qrecover::daemon::testing {
namespace {

sockaddr_un addressOf(const std::filesystem::path& socket) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  const std::string path = socket.string();
  if (path.size() >= sizeof(address.sun_path)) {
    throw std::runtime_error("socket path too long: " + path);
  }
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  return address;
}

const sockaddr* generic(const sockaddr_un& address) {
  return reinterpret_cast<const sockaddr*>(&address);
}

// Reads everything from `fd` until end of file or the deadline.
std::string drain(int fd, std::chrono::steady_clock::time_point deadline) {
  std::string text;
  std::array<char, 4096> buffer{};
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    pollfd pfd{fd, POLLIN, 0};
    if (left.count() <= 0 || ::poll(&pfd, 1, static_cast<int>(left.count())) <= 0) {
      return text;
    }
    const ssize_t got = ::read(fd, buffer.data(), buffer.size());
    if (got <= 0) {
      return text;
    }
    text.append(buffer.data(), static_cast<std::size_t>(got));
  }
}

// Async-signal-safe pieces for the forked child: no allocation, no stdio.
void writeAll(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n <= 0) {
      return;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

void writeErrno(int fd, const char* prefix, int error) {
  writeAll(fd, prefix, std::strlen(prefix));
  std::array<char, 16> digits{};
  std::size_t n = 0;
  do {
    digits[n++] = static_cast<char>('0' + error % 10);
    error /= 10;
  } while (error > 0 && n < digits.size());
  while (n > 0) {
    writeAll(fd, &digits[--n], 1);
  }
}

}  // namespace

TempDir::TempDir() {
  std::string name = "/tmp/qrecover-cmd-XXXXXX";
  if (::mkdtemp(name.data()) == nullptr || ::chmod(name.c_str(), 0755) != 0) {
    throw std::runtime_error("mkdtemp failed");
  }
  path_ = name;
}

TempDir::~TempDir() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

void FakeLoop::start(bool publish_first_cycle) {
  if (publish_first_cycle) {
    publishCycle();
  }
  thread_ = std::thread([this] { run(); });
}

void FakeLoop::startPeriodic(std::chrono::milliseconds period) {
  publishCycle();
  thread_ = std::thread([this, period] { runPeriodic(period); });
}

void FakeLoop::stop() {
  stop_.store(true);
  if (thread_.joinable()) {
    thread_.join();
  }
}

std::vector<Command> FakeLoop::received() const {
  const std::lock_guard lock(mutex_);
  return received_;
}

bool FakeLoop::waitForCommands(std::size_t count, std::chrono::milliseconds timeout) const {
  return waitUntil([&] { return received().size() >= count; }, timeout);
}

std::optional<std::uint64_t> FakeLoop::killedInCycle() const {
  const std::lock_guard lock(mutex_);
  return killed_in_cycle_;
}

void FakeLoop::runPeriodic(std::chrono::milliseconds period) {
  auto deadline = std::chrono::steady_clock::now();
  while (!stop_.load()) {
    deadline += period;
    std::this_thread::sleep_until(deadline);
    const std::uint64_t cycle = cycles_.load() + 1;
    Command command;
    for (std::size_t taken = 0; taken < LoopCore::kMaxCommandsPerCycle && ring_.tryPop(command);
         ++taken) {
      handle(command);
      if (state_ == VehicleState::kKilled) {
        const std::lock_guard lock(mutex_);
        killed_in_cycle_ = killed_in_cycle_.value_or(cycle);
      }
    }
    cycles_.store(cycle);
  }
}

void FakeLoop::run() {
  while (!stop_.load()) {
    Command command;
    if (ring_.tryPop(command)) {
      handle(command);
    } else {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
}

void FakeLoop::handle(const Command& command) {
  {
    const std::lock_guard lock(mutex_);
    received_.push_back(command);
  }
  if (command.kind == CommandKind::kSetpoint) {
    last_setpoint_ = command;
    publishCycle();
    return;
  }
  if (!answering_.load()) {
    return;
  }
  const std::uint8_t stale = stale_mask_.load();
  EventRecord reply{.kind = EventKind::kCommandAccepted,
                    .reason = Reason::kOperator,
                    .from = state_,
                    .request_id = command.request_id};
  const auto refuse = [&reply](Reason reason) {
    reply.kind = EventKind::kCommandRefused;
    reply.reason = reason;
  };
  switch (command.kind) {
    case CommandKind::kArm:
      if (state_ == VehicleState::kKilled) {
        refuse(Reason::kKilled);
      } else if (stale != 0) {
        refuse(Reason::kEscStale);
        reply.motor = static_cast<std::uint8_t>(__builtin_ctz(stale) + 1);
        reply.value = stale;
      } else if (state_ != VehicleState::kDisarmed) {
        refuse(Reason::kAlreadyArmed);
      } else {
        state_ = VehicleState::kArmed;
      }
      break;
    case CommandKind::kDisarm:
      state_ = VehicleState::kDisarmed;
      break;
    case CommandKind::kKill:
      state_ = VehicleState::kKilled;
      break;
    case CommandKind::kSetpoint:
    case CommandKind::kResumeInFlight:  // only the daemon's own start sends it
      break;
  }
  reply.to = state_;
  publishCycle();
  board_.update(Record::of(reply));
}

void FakeLoop::publishCycle() {
  CycleRecord cycle;
  cycle.cycle = ++cycle_;
  cycle.state = state_;
  cycle.esc_stale_mask = stale_mask_.load();
  const bool armed = state_ == VehicleState::kArmed;
  cycle.esc_rpm =
      armed ? std::array<std::int32_t, 4>{1200, 1210, 1190, 1205} : std::array<std::int32_t, 4>{};
  cycle.command =
      armed ? std::array<std::int16_t, 4>{400, 401, 402, 403} : std::array<std::int16_t, 4>{};
  if (last_setpoint_) {
    cycle.setpoint_from_stream = true;
    cycle.setpoint_attitude_wxyz = last_setpoint_->attitude_wxyz;
    cycle.setpoint_collective_thrust = last_setpoint_->collective_thrust;
  }
  cycle.late_wakeups = 7;
  cycle.missed_periods = 2;
  board_.update(Record::of(cycle));
}

RawClient::RawClient(const std::filesystem::path& socket) {
  const sockaddr_un address = addressOf(socket);
  Fd fd(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (!fd || ::connect(fd.get(), generic(address), sizeof(address)) != 0) {
    ADD_FAILURE() << "cannot connect to " << socket << ": " << std::strerror(errno);
    return;
  }
  fd_ = std::move(fd);
}

void RawClient::send(const std::string& bytes) {
  ASSERT_EQ(::send(fd_.get(), bytes.data(), bytes.size(), MSG_NOSIGNAL),
            static_cast<ssize_t>(bytes.size()));
}

void RawClient::shutdownWrite() {
  ::shutdown(fd_.get(), SHUT_WR);
}

std::optional<std::string> RawClient::readLine(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (const std::size_t newline = input_.find('\n'); newline != std::string::npos) {
      std::string line = input_.substr(0, newline);
      input_.erase(0, newline + 1);
      return line;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    pollfd pfd{fd_.get(), POLLIN, 0};
    if (left.count() <= 0 || ::poll(&pfd, 1, static_cast<int>(left.count())) <= 0) {
      return std::nullopt;
    }
    std::array<char, 4096> buffer{};
    const ssize_t got = ::read(fd_.get(), buffer.data(), buffer.size());
    if (got <= 0) {
      return std::nullopt;
    }
    input_.append(buffer.data(), static_cast<std::size_t>(got));
  }
}

Pipeliner::Pipeliner(const std::filesystem::path& socket) {
  const sockaddr_un address = addressOf(socket);
  fd_.reset(::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
  if (!fd_ || (::connect(fd_.get(), generic(address), sizeof(address)) != 0 && errno != EAGAIN)) {
    ADD_FAILURE() << "cannot connect to " << socket << ": " << std::strerror(errno);
    return;
  }
  thread_ = std::thread([this] { run(); });
}

Pipeliner::~Pipeliner() {
  stop_.store(true);
  if (thread_.joinable()) {
    thread_.join();
  }
}

std::string Pipeliner::firstReply() const {
  const std::lock_guard lock(mutex_);
  return first_reply_;
}

void Pipeliner::run() {
  std::string requests;
  for (int i = 0; i < 256; ++i) {
    requests += "arm\n";
  }
  std::string first;
  std::array<char, 4096> buffer{};
  while (!stop_.load()) {
    pollfd pfd{fd_.get(), POLLIN | POLLOUT, 0};
    if (::poll(&pfd, 1, 10) <= 0) {
      continue;
    }
    if ((pfd.revents & POLLOUT) != 0) {
      ::send(fd_.get(), requests.data(), requests.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    }
    if ((pfd.revents & (POLLIN | POLLHUP)) != 0) {
      const ssize_t got = ::read(fd_.get(), buffer.data(), buffer.size());
      if (got <= 0) {
        return;  // closed by the server
      }
      const std::string_view text(buffer.data(), static_cast<std::size_t>(got));
      replies_.fetch_add(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')));
      const std::lock_guard lock(mutex_);
      if (first_reply_.empty()) {
        first += text;
        if (const std::size_t newline = first.find('\n'); newline != std::string::npos) {
          first_reply_ = first.substr(0, newline);
        }
      }
    }
  }
}

bool waitUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) {
      return done();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

std::string requestLine(const std::filesystem::path& socket, const std::string& line) {
  RawClient client(socket);
  if (!client.connected()) {
    return "<not connected>";
  }
  client.send(line + "\n");
  return client.readLine().value_or("<no reply>");
}

ProcessResult runProcess(const std::vector<std::string>& argv, const std::string& input) {
  std::vector<char*> args;
  for (const std::string& arg : argv) {
    args.push_back(const_cast<char*>(arg.c_str()));
  }
  args.push_back(nullptr);
  std::array<int, 2> in{};
  std::array<int, 2> out{};
  std::array<int, 2> err{};
  if (::pipe2(in.data(), O_CLOEXEC) != 0 || ::pipe2(out.data(), O_CLOEXEC) != 0 ||
      ::pipe2(err.data(), O_CLOEXEC) != 0) {
    return {};
  }
  // The input is small: it fits the pipe, so it can be written before the child runs.
  writeAll(in[1], input.data(), input.size());
  ::close(in[1]);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(in[0], 0);
    ::dup2(out[1], 1);
    ::dup2(err[1], 2);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  ::close(in[0]);
  ::close(out[1]);
  ::close(err[1]);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  ProcessResult result;
  // stdout first, then stderr: qrecoverctl's output is far smaller than a pipe buffer.
  result.out = drain(out[0], deadline);
  result.err = drain(err[0], deadline);
  ::close(out[0]);
  ::close(err[0]);
  int status = 0;
  if (std::chrono::steady_clock::now() >= deadline) {
    ::kill(pid, SIGKILL);
  }
  ::waitpid(pid, &status, 0);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

ProcessResult runCtl(const std::vector<std::string>& args, const std::string& input) {
  std::vector<std::string> argv{QRECOVERCTL_PATH};
  argv.insert(argv.end(), args.begin(), args.end());
  return runProcess(argv, input);
}

std::string requestAs(const std::filesystem::path& socket, uid_t uid, gid_t gid,
                      const std::string& request, const std::vector<gid_t>& groups) {
  const sockaddr_un address = addressOf(socket);
  std::array<int, 2> result{};
  if (::pipe2(result.data(), O_CLOEXEC) != 0) {
    return "pipe failed";
  }
  const pid_t pid = ::fork();
  if (pid == 0) {
    // Only async-signal-safe calls from here: the parent has other threads.
    const int out = result[1];
    if (::setgroups(groups.size(), groups.data()) != 0 || ::setgid(gid) != 0 ||
        ::setuid(uid) != 0) {
      writeErrno(out, "setuid failed: errno ", errno);
      ::_exit(1);
    }
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    if (::connect(fd, generic(address), sizeof(address)) != 0) {
      writeErrno(out, "connect failed: errno ", errno);
      ::_exit(0);
    }
    ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
    ::shutdown(fd, SHUT_WR);
    std::array<char, 512> buffer{};
    for (;;) {
      pollfd pfd{fd, POLLIN, 0};
      if (::poll(&pfd, 1, 5000) <= 0) {
        break;
      }
      const ssize_t got = ::read(fd, buffer.data(), buffer.size());
      if (got <= 0) {
        break;
      }
      writeAll(out, buffer.data(), static_cast<std::size_t>(got));
    }
    ::_exit(0);
  }
  ::close(result[1]);
  std::string text = drain(result[0], std::chrono::steady_clock::now() + std::chrono::seconds(20));
  ::close(result[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return text;
}

uid_t nobodyUid() {
  const passwd* user = ::getpwnam("nobody");
  return user != nullptr ? user->pw_uid : 65534;
}

gid_t nobodyGid() {
  const passwd* user = ::getpwnam("nobody");
  return user != nullptr ? user->pw_gid : 65534;
}

}  // namespace qrecover::daemon::testing
