#include "daemon/command/CommandServer.hpp"

#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace qrecover::daemon {
namespace {

void bump(std::atomic<std::uint64_t>& counter) {
  counter.fetch_add(1, std::memory_order_relaxed);
}

WarnFn orStderr(WarnFn warn) {
  if (warn) {
    return warn;
  }
  return [](const std::string& text) {
    std::fprintf(stderr, "qrecoverd: warning: %s\n", text.c_str());
  };
}

// Never blocks the server: a reply that does not fit the socket buffer at once means the
// client has stopped reading, and that client is dropped rather than waited for.
bool sendAll(int fd, const std::string& text) {
  const ssize_t sent = ::send(fd, text.data(), text.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
  return sent == static_cast<ssize_t>(text.size());
}

}  // namespace

CommandServer::CommandServer(const config::Command& config, rt::SpscRing<Command>& to_loop,
                             StatusBoard& board, CommandServerOptions options)
    : config_(config),
      options_(std::move(options)),
      dispatcher_(to_loop, board, DispatcherSettings{options_.reply_timeout}) {
  options_.warn = orStderr(std::move(options_.warn));
}

CommandServer::~CommandServer() {
  stop();
}

void CommandServer::start() {
  if (thread_.joinable()) {
    throw std::logic_error("CommandServer::start called twice");
  }
  socket_ = openControlSocket(config_.socket_path, config_.group, options_.warn);
  access_.emplace(socket_.group, ::geteuid());
  wake_.reset(::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK));
  if (!wake_) {
    const int error = errno;
    removeControlSocket(socket_);
    socket_.fd.reset();
    throw std::runtime_error(std::string("command socket: eventfd: ") + std::strerror(error));
  }
  thread_ = std::thread([this] { run(); });
}

void CommandServer::stop() {
  if (!thread_.joinable()) {
    return;
  }
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t ignored = ::write(wake_.get(), &one, sizeof(one));
  thread_.join();
  clients_.clear();
  removeControlSocket(socket_);
  socket_.fd.reset();
  wake_.reset();
}

CommandServerStats CommandServer::stats() const {
  const auto get = [](const std::atomic<std::uint64_t>& c) {
    return c.load(std::memory_order_relaxed);
  };
  return CommandServerStats{get(connections_), get(denied_), get(rejected_too_many_),
                            get(dropped_slow_readers_), dispatcher_.stats()};
}

void CommandServer::run() {
  ::pthread_setname_np(::pthread_self(), "qr-command");
  // A thread inherits its creator's policy: if that was the SCHED_FIFO loop (or a thread
  // started under chrt), the socket's parsing and waiting would compete with the loop.
  const sched_param normal{};
  ::pthread_setschedparam(::pthread_self(), SCHED_OTHER, &normal);
  std::vector<pollfd> fds;
  for (;;) {
    fds.clear();
    fds.push_back({wake_.get(), POLLIN, 0});
    fds.push_back({socket_.fd.get(), POLLIN, 0});
    for (const auto& client : clients_) {
      fds.push_back({client->fd.get(), POLLIN, 0});
    }
    if (::poll(fds.data(), fds.size(), -1) < 0) {
      if (errno == EINTR) {
        continue;
      }
      options_.warn(std::string("command socket: poll failed, no more commands: ") +
                    std::strerror(errno));
      return;
    }
    if (fds[0].revents != 0) {
      return;  // stop()
    }
    // Clients first: fds[2..] describe exactly the clients present before acceptClients().
    for (std::size_t i = 0; i < clients_.size(); ++i) {
      if (fds[i + 2].revents != 0) {
        serviceClient(*clients_[i]);
      }
    }
    std::erase_if(clients_, [](const auto& client) { return client->closing; });
    if (fds[1].revents != 0) {
      acceptClients();
    }
  }
}

void CommandServer::acceptClients() {
  // Bounded, so that a flood of connections cannot keep the other clients waiting.
  for (int i = 0; i < 16; ++i) {
    Fd fd(::accept4(socket_.fd.get(), nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC));
    if (!fd) {
      if (errno != EAGAIN && errno != EINTR && errno != ECONNABORTED) {
        options_.warn(std::string("command socket: accept failed: ") + std::strerror(errno));
      }
      return;
    }
    const std::optional<PeerCredentials> peer = peerCredentials(fd.get());
    if (!peer || !access_->allowed(*peer)) {
      bump(denied_);
      options_.warn(peer ? "command socket: denied pid " + std::to_string(peer->pid) + " (uid " +
                               std::to_string(peer->uid) + ", gid " + std::to_string(peer->gid) +
                               "): not root, not qrecoverd's user, not in group '" + config_.group +
                               "'"
                         : std::string("command socket: denied a peer without credentials"));
      refuse(std::move(fd), "error permission denied\n");
      continue;
    }
    if (clients_.size() >= options_.max_clients) {
      bump(rejected_too_many_);
      refuse(std::move(fd), "error too many clients\n");
      continue;
    }
    bump(connections_);
    auto client = std::make_unique<Client>();
    client->fd = std::move(fd);
    clients_.push_back(std::move(client));
  }
}

void CommandServer::refuse(Fd fd, const char* line) {
  sendAll(fd.get(), line);
  // Half-close first: the client reads the line, then end of file.
  ::shutdown(fd.get(), SHUT_WR);
}

void CommandServer::serviceClient(Client& client) {
  // One read per wake-up: a client that writes without pause cannot starve the others, since
  // poll() reports it again at once.
  std::array<char, 4096> buffer{};
  const ssize_t got = ::read(client.fd.get(), buffer.data(), buffer.size());
  if (got < 0) {
    if (errno != EAGAIN && errno != EINTR) {
      client.closing = true;
    }
    return;
  }
  if (got == 0) {
    // End of file: a last request without its '\n' (`printf status | socat ...`) still counts.
    if (const std::optional<Line> last = client.lines.finish()) {
      reply(client, dispatcher_.handle(last->text));
    }
    client.closing = true;
    return;
  }
  client.lines.append(std::string_view(buffer.data(), static_cast<std::size_t>(got)));
  handleLines(client);
}

void CommandServer::handleLines(Client& client) {
  // An over-long line comes as its first bytes, and the parser's own length check words the
  // error.
  while (!client.closing) {
    const std::optional<Line> line = client.lines.next();
    if (!line) {
      return;
    }
    reply(client, dispatcher_.handle(line->text));
  }
}

void CommandServer::reply(Client& client, const std::string& line) {
  if (!sendAll(client.fd.get(), line + '\n')) {
    bump(dropped_slow_readers_);
    client.closing = true;
  }
}

}  // namespace qrecover::daemon
