#pragma once
// A one-line status of what a long command is doing ("[  4.2 s] fitting friction on 1 log (10M
// rows)"), on stderr and only when stderr is a terminal: rewritten in place with '\r' at each new
// stage and erased before the command prints its results, so pipes, files and the tests see
// nothing of it. Writing it never fails the command: a terminal that is gone (a hung-up session)
// just ends the line's updates.

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "ident/io/log.hpp"

namespace ident::app {

class Progress {
 public:
  Progress() : tty_(::isatty(::fileno(stderr)) != 0), start_(std::chrono::steady_clock::now()) {
    winsize ws{};
    if (tty_ && ::ioctl(::fileno(stderr), TIOCGWINSZ, &ws) == 0 && ws.ws_col > 1)
      width_ = std::min<std::size_t>(ws.ws_col - 1, 200);  // the last column would wrap
  }
  ~Progress() { clear(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// The stage now under way (replaces the previous one).
  void stage(const std::string& what) {
    if (!tty_) return;
    const std::chrono::duration<double> t = std::chrono::steady_clock::now() - start_;
    std::string line = fmt::format("[{:6.1f} s] {}", t.count(), what);
    if (line.size() > width_) {
      std::size_t cut = width_ - 3;
      while (cut > 0 && (static_cast<unsigned char>(line[cut]) & 0xC0) == 0x80) --cut;  // UTF-8
      line = line.substr(0, cut) + "...";
    }
    line.resize(std::max(line.size(), width_), ' ');  // covers the previous, longer line
    write("\r" + line);
    shown_ = tty_;
  }
  /// Erases the line (call before printing results; the destructor does it too).
  void clear() noexcept {
    if (!shown_) return;
    shown_ = false;
    try {
      write("\r" + std::string(width_, ' ') + "\r");
    } catch (...) {  // out of memory for the blank line: leave it
    }
  }

 private:
  void write(const std::string& s) noexcept {
    if (std::fwrite(s.data(), 1, s.size(), stderr) != s.size() || std::fflush(stderr) != 0)
      tty_ = false;  // the terminal is gone: no more updates
  }

  bool tty_;
  bool shown_ = false;
  std::size_t width_ = 79;
  std::chrono::steady_clock::time_point start_;
};

/// "reading NAME (2 of 5)", or "reading NAME" for a single log (the file name without its
/// folder, so that the count stays on the line).
inline std::string reading(const std::string& path, std::size_t i, std::size_t n) {
  const std::string name = std::filesystem::path(path).filename().string();
  return n > 1 ? fmt::format("reading {} ({} of {})", name, i + 1, n)
               : fmt::format("reading {}", name);
}

/// "1 log (6287 rows)", "10 logs (39357 rows)": what a fitting stage works on.
inline std::string logs_text(const std::vector<Log>& logs) {
  std::size_t rows = 0;
  for (const Log& l : logs) rows += l.n_samples();
  return fmt::format("{} log{} ({} rows)", logs.size(), logs.size() == 1 ? "" : "s", rows);
}

}  // namespace ident::app
