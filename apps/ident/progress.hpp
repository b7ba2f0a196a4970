#pragma once
// A one-line status of what a long command is doing ("[  4.2 s] fitting friction on 1 log (10M
// rows)"), on stderr and only when stderr is a terminal: rewritten in place with '\r' at each new
// stage and erased before the command prints its results, so pipes, files and the tests see
// nothing of it.

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include <fmt/format.h>

namespace ident::app {

class Progress {
 public:
  Progress() : tty_(::isatty(::fileno(stderr)) != 0), start_(std::chrono::steady_clock::now()) {}
  ~Progress() { clear(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// The stage now under way (replaces the previous one).
  void stage(const std::string& what) {
    if (!tty_) return;
    const std::chrono::duration<double> t = std::chrono::steady_clock::now() - start_;
    std::string line = fmt::format("[{:6.1f} s] {}", t.count(), what);
    if (line.size() > kWidth) line = line.substr(0, kWidth - 3) + "...";
    fmt::print(stderr, "\r{:<{}}", line, kWidth);
    std::fflush(stderr);
    shown_ = true;
  }
  /// Erases the line (call before printing results; the destructor does it too).
  void clear() {
    if (!shown_) return;
    fmt::print(stderr, "\r{:<{}}\r", "", kWidth);
    std::fflush(stderr);
    shown_ = false;
  }

 private:
  static constexpr std::size_t kWidth = 79;
  bool tty_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_;
};

/// "reading NAME (2 of 5)", or "reading NAME" for a single log (the file name without its
/// folder, so that the count stays on the line).
inline std::string reading(const std::string& path, std::size_t i, std::size_t n) {
  const std::string name = std::filesystem::path(path).filename().string();
  return n > 1 ? fmt::format("reading {} ({} of {})", name, i + 1, n)
               : fmt::format("reading {}", name);
}

}  // namespace ident::app
