#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "../support/paths.hpp"
#include "ident/core/atomic_file.hpp"
#include "ident/core/error.hpp"

using namespace ident;
using Catch::Matchers::Contains;
using Catch::Matchers::Equals;
using Catch::Matchers::StartsWith;
namespace fs = std::filesystem;

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
std::size_t entries(const fs::path& dir) {
  return static_cast<std::size_t>(
      std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}
}  // namespace

TEST_CASE("atomic write replaces the file and leaves no temporary behind", "[core][atomic]") {
  const auto dir = test::scratch_dir("atomic_ok");
  const auto out = (dir / "out.yaml").string();
  write_file_atomically(out, "first\n");
  write_file_atomically(out, "second\n");
  CHECK(slurp(out) == "second\n");
  CHECK(entries(dir) == 1);
}

TEST_CASE("atomic write refuses to overwrite an input", "[core][atomic]") {
  const auto dir = test::scratch_dir("atomic_input");
  const auto in = (dir / "log.csv").string();
  std::ofstream(in) << "t,q1\n";
  const auto alias = (dir / "." / "log.csv").string();
  CHECK_THROWS_WITH(write_file_atomically(alias, "x", {in}),
                    Catch::Matchers::Contains("output path is also an input"));
  CHECK(slurp(in) == "t,q1\n");
}

TEST_CASE("atomic write into a missing folder fails with the path and leaves nothing",
          "[core][atomic]") {
  const auto dir = test::scratch_dir("atomic_missing");
  const auto out = (dir / "no" / "such" / "out.yaml").string();
  CHECK_THROWS_WITH(write_file_atomically(out, "x"),
                    Catch::Matchers::StartsWith(out + ": cannot create a file in"));
  CHECK(entries(dir) == 0);
}

TEST_CASE("located() formats the place of an error", "[core][error]") {
  CHECK(located("a.csv", 3, 7, "bad") == "a.csv:3:7: bad");
  CHECK(located("a.csv", 3, 0, "bad") == "a.csv:3: bad");
  CHECK(located("a.csv", 0, 0, "bad") == "a.csv: bad");
}

// ---------------------------------------------------------------------------------------------
// Several outputs: all checked before any is written.

TEST_CASE(
    "check_outputs refuses an input, a duplicate, a folder and a missing folder, naming the output",
    "[core][atomic]") {
  const auto dir = test::scratch_dir("atomic_check");
  const auto in = (dir / "log.csv").string();
  std::ofstream(in) << "t,q1\n";
  const auto a = (dir / "a.yaml").string();
  CHECK_NOTHROW(check_outputs({a, (dir / "b.html").string()}, {in}));
  CHECK_THROWS_WITH(check_outputs({a, (dir / "." / "log.csv").string()}, {in}),
                    StartsWith((dir / "." / "log.csv").string() +
                               ": output path is also an input ('" + in + "')"));
  // Two outputs that are one file, spelled differently, before either exists.
  const auto a2 = (dir / "sub" / ".." / "a.yaml").string();
  fs::create_directories(dir / "sub");
  CHECK_THROWS_WITH(check_outputs({a, a2}, {}),
                    Equals(a2 + ": the same file as the output '" + a + "'"));
  CHECK_THROWS_WITH(check_outputs({(dir / "sub").string()}, {}),
                    Equals((dir / "sub").string() + ": is a folder, not a file"));
  const auto missing = (dir / "no" / "x.yaml").string();
  CHECK_THROWS_WITH(check_outputs({a, missing}, {}),
                    Equals(missing + ": cannot create a file in '" + (dir / "no").string() +
                           "': No such file or directory"));
  CHECK_THROWS_WITH(check_outputs({(dir / "log.csv" / "x").string()}, {}),
                    Contains("Not a directory"));
  CHECK(entries(dir) == 2);  // log.csv, sub: nothing written
}

TEST_CASE("OutputSet writes every output or none", "[core][atomic]") {
  const auto dir = test::scratch_dir("atomic_set");
  const auto in = (dir / "log.csv").string();
  std::ofstream(in) << "t,q1\n";
  const auto a = (dir / "a.yaml").string();
  const auto b = (dir / "b.html").string();
  {
    OutputSet set({in});
    set.add(a, "A\n");
    set.add(b, "B\n");
    set.commit();
  }
  CHECK(slurp(a) == "A\n");
  CHECK(slurp(b) == "B\n");
  CHECK(entries(dir) == 3);
  // The third output is refused: the first two are not touched (old contents stay), nothing new.
  for (const std::string& bad : {in, (dir / "no" / "c.csv").string(), a}) {
    INFO(bad);
    OutputSet set({in});
    set.add(a, "A2\n");
    set.add(b, "B2\n");
    set.add(bad, "C\n");
    CHECK_THROWS_WITH(set.commit(), StartsWith(bad + ": "));
    CHECK(slurp(a) == "A\n");
    CHECK(slurp(b) == "B\n");
    CHECK(slurp(in) == "t,q1\n");
    CHECK(entries(dir) == 3);
  }
}

// ---------------------------------------------------------------------------------------------
// Signals. Each case forks a child that writes, and interrupts it from the parent.

namespace {

// A test run in the background may have SIGINT ignored (inherited); the cases need the default.
void default_signals() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) ::signal(sig, SIG_DFL);
}

struct Child {
  pid_t pid = -1;
  int status = 0;
};

// Polls `dir` (and its sub-folders) until a temporary file appears; false after `timeout`.
bool wait_for_temporary(const fs::path& dir, std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(dir, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (it->path().filename().string().find(".tmp-") != std::string::npos) return true;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return false;
}

std::vector<fs::path> temporaries(const fs::path& dir) {
  std::vector<fs::path> t;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp-") != std::string::npos) t.push_back(e.path());
  }
  return t;
}

// A child that writes `files` outputs of `bytes` each, over and over, into dir/set-<k>/ (one
// OutputSet per set when `together`, else one write_file_atomically per file). Interrupted by
// `sig` as soon as a temporary file exists, plus `extra` later.
Child interrupt_writer(const fs::path& dir, bool handler, bool together, int sig,
                       std::chrono::microseconds extra) {
  constexpr std::size_t kBytes = 4u << 20;
  Child c;
  c.pid = ::fork();
  if (c.pid == 0) {
    default_signals();
    if (handler) remove_temporaries_on_signal();
    const std::string body(kBytes, 'x');
    for (int k = 0; k < 50; ++k) {  // at most 600 MB if the parent never interrupts
      const fs::path set = dir / ("set-" + std::to_string(k));
      fs::create_directories(set);
      if (together) {
        OutputSet outs;
        for (int f = 0; f < 3; ++f) outs.add((set / ("out-" + std::to_string(f))).string(), body);
        outs.commit();
      } else {
        for (int f = 0; f < 3; ++f)
          write_file_atomically((set / ("out-" + std::to_string(f))).string(), body);
      }
    }
    ::_exit(0);
  }
  REQUIRE(c.pid > 0);
  const bool seen = wait_for_temporary(dir, std::chrono::seconds(30));
  std::this_thread::sleep_for(extra);
  ::kill(c.pid, sig);
  ::waitpid(c.pid, &c.status, 0);
  REQUIRE(seen);
  return c;
}

// Every file in dir/set-*/ (temporaries aside) is complete; with `together`, every set holds all
// three or none.
void check_complete(const fs::path& dir, bool together) {
  for (const auto& set : fs::directory_iterator(dir)) {
    std::size_t files = 0;
    for (const auto& f : fs::directory_iterator(set.path())) {
      if (f.path().filename().string().find(".tmp-") != std::string::npos)
        continue;  // counted by temporaries()
      INFO(f.path());
      CHECK(f.path().filename().string().rfind("out-", 0) == 0);
      CHECK(fs::file_size(f.path()) == (4u << 20));
      ++files;
    }
    if (together) {
      INFO(set.path());
      CHECK((files == 0 || files == 3));
    }
  }
}

}  // namespace

TEST_CASE("SIGINT/SIGTERM during atomic writes: complete files or none, no temporary left",
          "[core][atomic][signal]") {
  int trial = 0;
  for (const bool together : {false, true}) {
    for (const int sig : {SIGINT, SIGTERM}) {
      for (const int extra_us : {0, 700, 3000}) {
        const auto dir = test::scratch_dir("atomic_signal_" + std::to_string(trial++));
        INFO("together " << together << ", signal " << sig << ", " << extra_us
                         << " us after the first temporary");
        const Child c =
            interrupt_writer(dir, true, together, sig, std::chrono::microseconds(extra_us));
        CHECK(WIFSIGNALED(c.status));
        CHECK(WTERMSIG(c.status) == sig);  // the handler re-raises: the parent sees the signal
        CHECK(temporaries(dir).empty());
        check_complete(dir, together);
        fs::remove_all(dir);
      }
    }
  }
}

TEST_CASE(
    "without remove_temporaries_on_signal a SIGINT leaves the temporary (the test above can fail)",
    "[core][atomic][signal]") {
  std::size_t left = 0;
  for (int trial = 0; trial < 3; ++trial) {
    const auto dir = test::scratch_dir("atomic_nosignal_" + std::to_string(trial));
    const Child c = interrupt_writer(dir, false, false, SIGINT, std::chrono::microseconds(0));
    CHECK(WIFSIGNALED(c.status));
    left += temporaries(dir).size();
    check_complete(dir, false);  // the destination is never half-written, handler or not
    fs::remove_all(dir);
  }
  CHECK(left > 0);
}

TEST_CASE("DeferSignals holds a SIGINT until the last one ends", "[core][atomic][signal]") {
  const auto dir = test::scratch_dir("atomic_defer");
  const pid_t pid = ::fork();
  if (pid == 0) {
    default_signals();
    remove_temporaries_on_signal();
    {
      DeferSignals outer;
      {
        DeferSignals inner;
        ::raise(SIGINT);
        std::ofstream(dir / "inside") << "1";
      }
      std::ofstream(dir / "outer") << "1";
    }
    std::ofstream(dir / "after") << "1";
    ::_exit(0);
  }
  REQUIRE(pid > 0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  CHECK(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGINT);
  CHECK(fs::exists(dir / "inside"));
  CHECK(fs::exists(dir / "outer"));
  CHECK_FALSE(fs::exists(dir / "after"));
}
