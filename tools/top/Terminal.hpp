#pragma once
// The terminal qrecover-top draws on, with plain ANSI escapes only (works over ssh, in tmux, on
// any VT100-like terminal; no curses): the alternate screen, the cursor hidden, the keyboard in
// raw mode (keys arrive one at a time, not echoed). The destructor puts everything back, also
// after SIGINT, SIGTERM or SIGHUP, which only set the flag quitRequested() reads (the main loop
// then returns and the destructor runs).
#include <termios.h>

#include <string>
#include <vector>

namespace qrecover::top {

class Terminal {
 public:
  /// Takes over stdin/stdout if both are terminals (interactive() says whether).
  Terminal();
  ~Terminal();
  Terminal(const Terminal&) = delete;
  Terminal& operator=(const Terminal&) = delete;

  [[nodiscard]] bool interactive() const noexcept { return interactive_; }
  /// Columns and rows of stdout's terminal now (80 x 24 if unknown).
  [[nodiscard]] static int width();
  [[nodiscard]] static int height();

  /// Redraws in place: cursor home, each line over the old one and the rest of it erased, then
  /// the rest of the screen erased; one write, so the frame never flickers.
  void draw(const std::vector<std::string>& lines) const;

  /// Waits up to timeout_ms for a key; the key, -1 if none (or on a signal), 'q' at the end of
  /// the input.
  int readKey(int timeout_ms) const;

  /// Installs the handlers for SIGINT, SIGTERM and SIGHUP (once per process).
  static void installSignalHandlers();
  [[nodiscard]] static bool quitRequested() noexcept;

 private:
  bool interactive_ = false;
  termios saved_{};
};

}  // namespace qrecover::top
