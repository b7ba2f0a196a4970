// An interrupted `ident` leaves no partial output and no temporary file: SIGINT/SIGTERM sent at
// several moments of a long run (early, mid-computation, while the output files are being written,
// just before the end). After each, the output folder holds either every output of the run,
// byte-identical to an uninterrupted run's, or none of them, and nothing else.
//
// The moments are fractions of the uninterrupted run's wall time T (measured here, so the test
// adapts to a slow machine or a sanitizer build), plus "as soon as the first temporary file
// appears" (+0, +1 ms, +5 ms), found by polling the folder: that is when the writers are at work,
// the moment a plain open-write-close writer would leave half a file.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <map>
#include <thread>

#include "run.hpp"

using namespace ident::test;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::map<std::string, std::string> files_in(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::directory_iterator(dir))
    m[e.path().filename().string()] = read_all(e.path().string());
  return m;
}

bool has_temporary(const fs::path& dir) {
  std::error_code ec;
  for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    if (it->path().filename().string().find(".tmp-") != std::string::npos) return true;
  }
  return false;
}

pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    std::string exe = IDENT_EXE;
    argv.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    // A test run in the background may have SIGINT ignored, which exec would pass on.
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, SIG_DFL);
    if (std::freopen("/dev/null", "w", stdout) == nullptr ||
        std::freopen("/dev/null", "w", stderr) == nullptr)
      ::_exit(126);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

struct Moment {
  std::string what;
  double fraction = 0.0;  // of T, when !on_temporary
  bool on_temporary = false;
  int extra_ms = 0;  // after the first temporary file
  int sig = SIGINT;
};

struct Outcome {
  int status = 0;
  bool saw_temporary = false;
};

Outcome interrupt(const std::vector<std::string>& args, const fs::path& out_dir, const Moment& m,
                  double T) {
  Outcome o;
  const auto t0 = Clock::now();
  const pid_t pid = spawn(args);
  REQUIRE(pid > 0);
  const auto deadline =
      t0 + std::chrono::duration_cast<Clock::duration>(
               std::chrono::duration<double>(m.on_temporary ? 10.0 * T + 30.0 : m.fraction * T));
  int status = 0;
  bool done = false;
  while (Clock::now() < deadline) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      done = true;
      break;
    }
    if (has_temporary(out_dir)) {
      o.saw_temporary = true;
      if (m.on_temporary) break;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  if (!done) {
    std::this_thread::sleep_for(std::chrono::milliseconds(m.extra_ms));
    ::kill(pid, m.sig);
    ::waitpid(pid, &status, 0);
  }
  o.status = status;
  return o;
}

// Runs `args` once uninterrupted (the reference files and T), then interrupted at every moment.
void check_interrupts(const std::string& name, const fs::path& out_dir,
                      const std::vector<std::string>& args) {
  fs::create_directories(out_dir);
  const auto t0 = Clock::now();
  const pid_t pid = spawn(args);
  REQUIRE(pid > 0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const double T = std::chrono::duration<double>(Clock::now() - t0).count();
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  const auto reference = files_in(out_dir);
  REQUIRE(!reference.empty());
  for (const auto& [f, bytes] : reference) REQUIRE(!bytes.empty());

  const std::vector<Moment> moments = {{"10 % of T", 0.10},
                                       {"50 % of T", 0.50},
                                       {"90 % of T", 0.90},
                                       {"98 % of T", 0.98},
                                       {"first temporary file", 0, true, 0},
                                       {"first temporary file + 1 ms", 0, true, 1},
                                       {"first temporary file + 5 ms", 0, true, 5},
                                       {"first temporary file, SIGTERM", 0, true, 0, SIGTERM},
                                       {"50 % of T, SIGTERM", 0.50, false, 0, SIGTERM}};
  int complete = 0, nothing = 0, temporaries_seen = 0;
  for (const Moment& m : moments) {
    fs::remove_all(out_dir);
    fs::create_directories(out_dir);
    INFO(name << ": signal " << m.sig << " at " << m.what << " (T = " << T << " s)");
    const Outcome o = interrupt(args, out_dir, m, T);
    temporaries_seen += o.saw_temporary ? 1 : 0;
    // Killed by the signal (the handler re-raises it), or finished before it came.
    const bool killed = WIFSIGNALED(o.status) && WTERMSIG(o.status) == m.sig;
    const bool finished = WIFEXITED(o.status) && WEXITSTATUS(o.status) == 0;
    CHECK((killed || finished));
    const auto after = files_in(out_dir);
    for (const auto& [f, bytes] : after) {
      INFO(f);
      CHECK(f.find(".tmp-") == std::string::npos);
    }
    if (after.empty()) {
      ++nothing;
    } else {
      CHECK(after == reference);  // every output, complete: never a subset, never half a file
      ++complete;
    }
    if (finished) CHECK(after == reference);
  }
  // The moments did cover the writing phase, and both outcomes occurred.
  CHECK(temporaries_seen >= 1);
  CHECK(nothing >= 1);
  WARN(name << ": T = " << T << " s, " << complete << " complete, " << nothing
            << " with no output, " << temporaries_seen << " saw a temporary file");
}

}  // namespace

TEST_CASE("an interrupted ident simulate leaves its log and truth complete, or nothing",
          "[cli][signal]") {
  const fs::path dir = scratch_dir("cli_interrupt_simulate");
  const fs::path out = dir / "out";
  // 2-DoF, 40 s at 1 kHz: a run of about a second (Release), writing ~5 MB of CSV at the end.
  check_interrupts("simulate", out,
                   {"simulate", "--robot", source_path("models/planar2/robot.yaml"), "--duration",
                    "40", "--seed", "3", "--out", (out / "log.csv").string()});
}

TEST_CASE(
    "an interrupted ident friction leaves friction.yaml, metrics and report complete, or nothing",
    "[cli][signal]") {
  const fs::path dir = scratch_dir("cli_interrupt_friction");
  const fs::path out = dir / "out";
  const std::string robot = source_path("models/ur10e/robot.yaml");
  const std::string log = source_path("datasets/ur10e_friction.csv");
  check_interrupts(
      "friction", out,
      {"friction", "--robot", robot, "--log", log, "--validate",
       source_path("datasets/ur10e_payload.csv"), "--out", (out / "friction.yaml").string(),
       "--metrics", (out / "metrics.yaml").string(), "--report", (out / "report.html").string()});
}
