#include "ident/core/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "ident/core/error.hpp"

namespace ident {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// The temporary files being written, readable from a signal handler: a fixed table of slots whose
// state is a lock-free atomic (async-signal-safe), the path a plain char array written before the
// slot is published. A slot is published (kReady) after mkstemp created the file and released
// after the rename; a handler that runs in between unlinks it.

constexpr int kFree = 0, kClaimed = 1, kReady = 2;
constexpr std::size_t kSlots = 64;
constexpr std::size_t kPathMax = 4096;

struct Slot {
  std::atomic<int> state{kFree};
  char path[kPathMax];
};
std::array<Slot, kSlots> g_slots;

std::atomic<int> g_defer_depth{0};
std::atomic<int> g_pending_signal{0};
constexpr std::array<int, 3> kSignals = {SIGINT, SIGTERM, SIGHUP};

static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs lock-free atomics");

void unlink_temporaries() {  // async-signal-safe
  for (Slot& s : g_slots) {
    if (s.state.load(std::memory_order_acquire) == kReady) ::unlink(s.path);
  }
}

[[noreturn]] void die_of(int sig) {  // async-signal-safe
  unlink_temporaries();
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(sig, &dfl, nullptr);
  ::raise(sig);
  // Inside the handler the signal is blocked: it is delivered (and kills) when the mask is
  // restored. Outside (DeferSignals) raise() has already killed the process. Either way:
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, sig);
  ::sigprocmask(SIG_UNBLOCK, &set, nullptr);
  ::_exit(128 + sig);
}

extern "C" void on_signal(int sig) {
  const int saved = errno;
  if (g_defer_depth.load(std::memory_order_acquire) > 0) {
    g_pending_signal.store(sig, std::memory_order_release);  // acted on by ~DeferSignals
    errno = saved;
    return;
  }
  die_of(sig);
}

// Creates the temporary file for `dest` (in its folder) and publishes it; -1 and errno on failure.
// `slot` is -1 when the table is full (the file is then not removed on a signal: harmless).
int create_temporary(const fs::path& dest, std::string& tmp, int& slot) {
  const fs::path dir = dest.has_parent_path() ? dest.parent_path() : fs::path(".");
  tmp = (dir / ("." + dest.filename().string() + ".tmp-XXXXXX")).string();
  DeferSignals hold;  // a signal between mkstemp and publishing would leave the file behind
  const int fd = ::mkstemp(tmp.data());
  slot = -1;
  if (fd < 0) return fd;
  if (tmp.size() < kPathMax) {
    for (std::size_t i = 0; i < kSlots; ++i) {
      int expected = kFree;
      if (g_slots[i].state.compare_exchange_strong(expected, kClaimed, std::memory_order_acq_rel)) {
        std::memcpy(g_slots[i].path, tmp.c_str(), tmp.size() + 1);
        g_slots[i].state.store(kReady, std::memory_order_release);
        slot = static_cast<int>(i);
        break;
      }
    }
  }
  return fd;
}

void release(int slot) {
  if (slot >= 0)
    g_slots[static_cast<std::size_t>(slot)].state.store(kFree, std::memory_order_release);
}

// Writes, fsyncs and closes; false with errno on failure (the file is then closed too).
bool write_and_close(int fd, std::string_view contents) {
  const char* data = contents.data();
  std::size_t left = contents.size();
  bool ok = true;
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      ok = false;
      break;
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  int err = ok ? 0 : errno;
  if (ok && ::fsync(fd) != 0) {
    ok = false;
    err = errno;
  }
  ::fchmod(fd, 0644);
  if (::close(fd) != 0 && ok) {
    ok = false;
    err = errno;
  }
  errno = err;
  return ok;
}

struct Staged {
  std::string tmp;
  int slot = -1;
};

void discard(Staged& s) {
  ::unlink(s.tmp.c_str());
  release(s.slot);
}

// Writes one temporary file for `path`; throws InputError naming `path`.
Staged stage(const std::string& path, std::string_view contents) {
  const fs::path dest(path);
  Staged s;
  const int fd = create_temporary(dest, s.tmp, s.slot);
  if (fd < 0) {
    const fs::path dir = dest.has_parent_path() ? dest.parent_path() : fs::path(".");
    throw_input_error(
        path, 0, 0,
        std::string("cannot create a file in '") + dir.string() + "': " + std::strerror(errno));
  }
  if (!write_and_close(fd, contents)) {
    const int err = errno;
    discard(s);
    throw_input_error(path, 0, 0, std::string("cannot write: ") + std::strerror(err));
  }
  return s;
}

// The path with `.`, `..` and symbolic links of its existing part resolved.
fs::path resolved(const std::string& p) {
  std::error_code ec;
  fs::path abs = fs::absolute(p, ec);
  if (ec) return fs::path(p).lexically_normal();
  fs::path canon = fs::weakly_canonical(abs, ec);
  return ec ? abs.lexically_normal() : canon;
}

bool same_output(const std::string& a, const std::string& b) {
  return same_file(a, b) || resolved(a) == resolved(b);
}

}  // namespace

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa {};
  struct stat sb {};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

void write_file_atomically(const std::string& path, std::string_view contents,
                           const std::vector<std::string>& inputs) {
  for (const auto& in : inputs) {
    if (same_file(path, in)) {
      throw_input_error(path, 0, 0,
                        "output path is also an input ('" + in + "'); refusing to overwrite it");
    }
  }
  Staged s = stage(path, contents);
  if (::rename(s.tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    discard(s);
    throw_input_error(path, 0, 0, std::string("cannot write: ") + std::strerror(err));
  }
  release(s.slot);
}

void check_outputs(const std::vector<std::string>& outputs,
                   const std::vector<std::string>& inputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const std::string& out = outputs[i];
    if (out.empty()) throw InputError("an output path is empty");
    for (const auto& in : inputs) {
      if (same_output(out, in)) {
        throw_input_error(out, 0, 0,
                          "output path is also an input ('" + in + "'); refusing to overwrite it");
      }
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (same_output(out, outputs[j]))
        throw_input_error(out, 0, 0, "the same file as the output '" + outputs[j] + "'");
    }
    std::error_code ec;
    if (fs::is_directory(out, ec)) throw_input_error(out, 0, 0, "is a folder, not a file");
    const fs::path dest(out);
    const fs::path dir = dest.has_parent_path() ? dest.parent_path() : fs::path(".");
    const char* why = nullptr;
    if (!fs::exists(dir, ec))
      why = std::strerror(ENOENT);
    else if (!fs::is_directory(dir, ec))
      why = std::strerror(ENOTDIR);
    else if (::access(dir.c_str(), W_OK | X_OK) != 0)
      why = std::strerror(errno);
    if (why != nullptr)
      throw_input_error(out, 0, 0,
                        std::string("cannot create a file in '") + dir.string() + "': " + why);
  }
}

OutputSet::OutputSet(std::vector<std::string> inputs) : inputs_(std::move(inputs)) {}

void OutputSet::add(std::string path, std::string contents) {
  paths_.push_back(std::move(path));
  contents_.push_back(std::move(contents));
}

void OutputSet::commit() {
  check_outputs(paths_, inputs_);
  std::vector<Staged> staged;
  staged.reserve(paths_.size());
  try {
    for (std::size_t i = 0; i < paths_.size(); ++i)
      staged.push_back(stage(paths_[i], contents_[i]));
  } catch (...) {
    for (Staged& s : staged) discard(s);
    throw;
  }
  // Every file is on disk: the renames, held together against SIGINT/SIGTERM/SIGHUP. A rename in
  // the same folder fails only in odd cases (the destination turned into a folder meanwhile);
  // then the remaining temporaries go and the error names that output.
  std::size_t failed = paths_.size();
  int err = 0;
  {
    DeferSignals hold;
    for (std::size_t i = 0; i < paths_.size(); ++i) {
      if (::rename(staged[i].tmp.c_str(), paths_[i].c_str()) != 0) {
        err = errno;
        failed = i;
        break;
      }
      release(staged[i].slot);
    }
    for (std::size_t i = failed; i < staged.size(); ++i) discard(staged[i]);
  }
  if (failed < paths_.size())
    throw_input_error(paths_[failed], 0, 0, std::string("cannot write: ") + std::strerror(err));
  contents_.clear();
}

void remove_temporaries_on_signal() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int sig : kSignals) {
      struct sigaction old {};
      if (::sigaction(sig, nullptr, &old) != 0 || (old.sa_flags & SA_SIGINFO) != 0 ||
          old.sa_handler != SIG_DFL)
        continue;
      struct sigaction sa {};
      sa.sa_handler = on_signal;
      sigemptyset(&sa.sa_mask);
      for (int other : kSignals) sigaddset(&sa.sa_mask, other);
      sa.sa_flags = SA_RESTART;
      ::sigaction(sig, &sa, nullptr);
    }
  });
}

DeferSignals::DeferSignals() { g_defer_depth.fetch_add(1, std::memory_order_acq_rel); }

DeferSignals::~DeferSignals() {
  if (g_defer_depth.fetch_sub(1, std::memory_order_acq_rel) == 1) {
    const int sig = g_pending_signal.exchange(0, std::memory_order_acq_rel);
    if (sig != 0) die_of(sig);
  }
}

}  // namespace ident
