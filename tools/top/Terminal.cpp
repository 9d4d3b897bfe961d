#include "tools/top/Terminal.hpp"

#include <poll.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>

namespace qrecover::top {
namespace {

std::atomic<bool> g_quit{false};

void onSignal(int /*signal*/) {
  g_quit.store(true);
}

void writeAll(const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(STDOUT_FILENO, text.data() + done, text.size() - done);
    if (n <= 0) {
      return;  // the terminal went away: nothing left to draw on
    }
    done += static_cast<std::size_t>(n);
  }
}

// The escapes: alternate screen on/off (xterm's 1049, which also saves and restores the cursor),
// cursor hidden/shown, cursor home, erase to the end of the line / of the screen.
constexpr const char* kEnter = "\x1b[?1049h\x1b[?25l\x1b[H\x1b[2J";
constexpr const char* kLeave = "\x1b[?25h\x1b[?1049l";

}  // namespace

Terminal::Terminal() {
  if (isatty(STDIN_FILENO) == 0 || isatty(STDOUT_FILENO) == 0 ||
      tcgetattr(STDIN_FILENO, &saved_) != 0) {
    return;
  }
  termios raw = saved_;
  // Keys one at a time and not echoed; ISIG stays on so Ctrl-C is SIGINT (handled as quit).
  raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
  raw.c_cc[VMIN] = 0;
  raw.c_cc[VTIME] = 0;
  if (tcsetattr(STDIN_FILENO, TCSAFLUSH, &raw) != 0) {
    return;
  }
  interactive_ = true;
  writeAll(kEnter);
}

Terminal::~Terminal() {
  if (interactive_) {
    writeAll(kLeave);
    tcsetattr(STDIN_FILENO, TCSAFLUSH, &saved_);
  }
}

int Terminal::width() {
  winsize size{};
  return ioctl(STDOUT_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 0 ? size.ws_col : 80;
}

int Terminal::height() {
  winsize size{};
  return ioctl(STDOUT_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_row > 0 ? size.ws_row : 24;
}

void Terminal::draw(const std::vector<std::string>& lines) const {
  const auto rows = static_cast<std::size_t>(height());
  std::string frame = "\x1b[H";
  for (std::size_t i = 0; i < lines.size() && i < rows; ++i) {
    frame += lines[i];
    frame += "\x1b[K";
    if (i + 1 < rows) {
      frame += "\r\n";
    }
  }
  frame += "\x1b[J";
  writeAll(frame);
}

int Terminal::readKey(int timeout_ms) const {
  pollfd fd{.fd = STDIN_FILENO, .events = POLLIN, .revents = 0};
  if (::poll(&fd, 1, timeout_ms) <= 0) {
    return -1;
  }
  unsigned char key = 0;
  const ssize_t n = ::read(STDIN_FILENO, &key, 1);
  if (n == 0) {
    return 'q';  // end of input: the terminal is gone
  }
  return n == 1 ? key : -1;
}

void Terminal::installSignalHandlers() {
  struct sigaction action {};
  action.sa_handler = onSignal;
  sigemptyset(&action.sa_mask);
  for (const int signal : {SIGINT, SIGTERM, SIGHUP}) {
    sigaction(signal, &action, nullptr);
  }
}

bool Terminal::quitRequested() noexcept {
  return g_quit.load();
}

}  // namespace qrecover::top
