#include "daemon/command/CommandServer.hpp"

#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <tuple>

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

// Wakes the poll() that watches the eventfd `fd`.
void wakeUp(int fd) {
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t ignored = ::write(fd, &one, sizeof(one));
}

void drainWakeUps(int fd) {
  std::uint64_t count = 0;
  [[maybe_unused]] const ssize_t ignored = ::read(fd, &count, sizeof(count));
}

}  // namespace

CommandServer::CommandServer(const config::Command& config, rt::SpscRing<Command>& to_loop,
                             StatusBoard& board, CommandServerOptions options)
    : config_(config),
      options_(std::move(options)),
      dispatcher_(to_loop, board, DispatcherSettings{}),
      board_(board) {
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
  replies_.reset(::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK));
  if (!wake_ || !replies_) {
    const int error = errno;
    removeControlSocket(socket_);
    socket_.fd.reset();
    throw std::runtime_error(std::string("command socket: eventfd: ") + std::strerror(error));
  }
  board_.setReplyListener([fd = replies_.get()] { wakeUp(fd); });
  thread_ = std::thread([this] { run(); });
}

void CommandServer::stop() {
  if (!thread_.joinable()) {
    return;
  }
  wakeUp(wake_.get());
  thread_.join();
  board_.setReplyListener({});
  clients_.clear();
  removeControlSocket(socket_);
  socket_.fd.reset();
  wake_.reset();
  replies_.reset();
}

CommandServerStats CommandServer::stats() const {
  const auto get = [](const std::atomic<std::uint64_t>& c) {
    return c.load(std::memory_order_relaxed);
  };
  return CommandServerStats{get(connections_),  get(denied_),      get(rejected_too_many_),
                            get(evicted_idle_), get(closed_idle_), get(dropped_slow_readers_),
                            dispatcher_.stats()};
}

void CommandServer::run() {
  ::pthread_setname_np(::pthread_self(), "qr-command");
  // A thread inherits its creator's policy: if that was the SCHED_FIFO loop (or a thread
  // started under chrt), the socket's parsing and waiting would compete with the loop.
  const sched_param normal{};
  ::pthread_setschedparam(::pthread_self(), SCHED_OTHER, &normal);
  constexpr std::size_t kFirstClient = 3;
  std::vector<pollfd> fds;
  for (;;) {
    fds.clear();
    fds.push_back({wake_.get(), POLLIN, 0});
    fds.push_back({replies_.get(), POLLIN, 0});
    fds.push_back({socket_.fd.get(), POLLIN, 0});
    for (const auto& client : clients_) {
      // A client with a request in flight is not read (a negative fd is skipped by poll).
      fds.push_back({client->in_flight ? -1 : client->fd.get(), POLLIN, 0});
    }
    if (::poll(fds.data(), fds.size(), pollTimeoutMs(Clock::now())) < 0) {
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
    if (fds[1].revents != 0) {
      drainWakeUps(replies_.get());
    }
    const Clock::time_point now = Clock::now();
    // Clients first: fds[kFirstClient..] describe exactly the clients present before
    // acceptClients().
    for (std::size_t i = 0; i < clients_.size(); ++i) {
      if (fds[i + kFirstClient].revents != 0) {
        serviceClient(*clients_[i], now);
      }
    }
    for (const auto& client : clients_) {
      collectReply(*client, now);
    }
    closeIdleClients(now);
    std::erase_if(clients_, [](const auto& client) { return client->closing; });
    if (fds[2].revents != 0) {
      acceptClients(now);
    }
  }
}

int CommandServer::pollTimeoutMs(Clock::time_point now) const {
  std::optional<Clock::time_point> next;
  for (const auto& client : clients_) {
    const Clock::time_point due = client->in_flight ? client->in_flight->deadline
                                                    : client->last_active + options_.idle_timeout;
    next = next ? std::min(*next, due) : due;
  }
  if (!next) {
    return -1;
  }
  // Rounded up, so that the deadline has passed when poll returns.
  const auto wait = std::chrono::ceil<std::chrono::milliseconds>(*next - now).count();
  return static_cast<int>(std::clamp<std::int64_t>(wait, 0, std::numeric_limits<int>::max()));
}

void CommandServer::acceptClients(Clock::time_point now) {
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
    if (clients_.size() >= options_.max_clients && !makeRoom()) {
      bump(rejected_too_many_);
      refuse(std::move(fd), "error too many clients\n");
      continue;
    }
    bump(connections_);
    auto client = std::make_unique<Client>();
    client->fd = std::move(fd);
    client->last_active = now;
    clients_.push_back(std::move(client));
  }
}

// Closes the client idle longest, so that connections which send nothing cannot keep a new
// one (an operator's kill) out. False when every client has a request in flight.
bool CommandServer::makeRoom() {
  const auto idle =
      std::min_element(clients_.begin(), clients_.end(), [](const auto& a, const auto& b) {
        // Clients with a request in flight sort last.
        return std::tuple(a->in_flight.has_value(), a->last_active) <
               std::tuple(b->in_flight.has_value(), b->last_active);
      });
  if (idle == clients_.end() || (*idle)->in_flight) {
    return false;
  }
  bump(evicted_idle_);
  refuse(std::move((*idle)->fd), "error closed: idle, and a new connection needed the slot\n");
  clients_.erase(idle);
  return true;
}

void CommandServer::refuse(Fd fd, const char* line) {
  sendAll(fd.get(), line);
  // Half-close first: the client reads the line, then end of file.
  ::shutdown(fd.get(), SHUT_WR);
}

void CommandServer::serviceClient(Client& client, Clock::time_point now) {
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
    client.input_ended = true;
  } else {
    client.lines.append(std::string_view(buffer.data(), static_cast<std::size_t>(got)));
    client.last_active = now;
  }
  advance(client);
}

// Handles the client's buffered lines in order, up to the first that must wait for the loop.
void CommandServer::advance(Client& client) {
  while (!client.in_flight && !client.closing) {
    std::optional<Line> line = client.lines.next();
    if (!line && client.input_ended) {
      // End of file: a last request without its '\n' (`printf status | socat ...`) still
      // counts; after it, the connection is done.
      line = client.lines.finish();
      if (!line) {
        client.closing = true;
        return;
      }
    }
    if (!line) {
      return;
    }
    // An over-long line comes as its first bytes, and the parser's own length check words
    // the error.
    Dispatched dispatched = dispatcher_.dispatch(line->text);
    if (dispatched.pending) {
      client.in_flight = InFlight{*dispatched.pending, Clock::now() + options_.reply_timeout};
    } else {
      reply(client, dispatched.reply);
    }
  }
}

void CommandServer::collectReply(Client& client, Clock::time_point now) {
  if (!client.in_flight || client.closing) {
    return;
  }
  if (std::optional<std::string> text = dispatcher_.collect(client.in_flight->command)) {
    reply(client, *text);
  } else if (now >= client.in_flight->deadline) {
    reply(client, dispatcher_.timedOut());
  } else {
    return;
  }
  client.in_flight.reset();
  client.last_active = now;
  advance(client);
}

void CommandServer::closeIdleClients(Clock::time_point now) {
  for (const auto& client : clients_) {
    if (!client->in_flight && !client->closing &&
        now - client->last_active >= options_.idle_timeout) {
      bump(closed_idle_);
      refuse(std::move(client->fd), "error closed: idle too long\n");
      client->closing = true;
    }
  }
}

void CommandServer::reply(Client& client, const std::string& line) {
  if (!sendAll(client.fd.get(), line + '\n')) {
    bump(dropped_slow_readers_);
    client.closing = true;
  }
}

}  // namespace qrecover::daemon
