// The progress line: on a terminal, `ident friction` shows what it is doing on stderr, one line
// rewritten in place, and erases it before printing its results; on a pipe or a file nothing of
// it appears. What follows the erased line is exactly what a run on plain files prints.

#include <fcntl.h>
#include <pty.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "run.hpp"

using namespace ident::test;

namespace {

struct TtyRun {
  int code = -1;
  std::string tty;  // what the terminal received: stdout and stderr, in order
};

constexpr int kColumns = 100;  // the terminal's width: the line is kColumns - 1 wide

// Runs ident with stdout and stderr on one pseudo-terminal of kColumns columns.
TtyRun run_on_terminal(const std::vector<std::string>& args) {
  int master = -1, slave = -1;
  termios raw{};
  ::cfmakeraw(&raw);  // no "\n" -> "\r\n": the bytes as ident wrote them
  winsize ws{};
  ws.ws_col = kColumns;
  ws.ws_row = 40;
  REQUIRE(::openpty(&master, &slave, nullptr, &raw, &ws) == 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::close(master);
    if (::dup2(slave, 1) < 0 || ::dup2(slave, 2) < 0) ::_exit(126);
    std::vector<std::string> copy = args;
    std::string exe = IDENT_EXE;
    std::vector<char*> argv{exe.data()};
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  ::close(slave);
  TtyRun r;
  char buf[4096];
  for (;;) {
    const ssize_t got = ::read(master, buf, sizeof buf);
    if (got <= 0) break;  // EIO once the child has closed the terminal
    r.tty.append(buf, static_cast<std::size_t>(got));
  }
  ::close(master);
  int status = 0;
  ::waitpid(pid, &status, 0);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string without(std::string s, const std::string& p) {
  for (std::size_t at = s.find(p); at != std::string::npos; at = s.find(p)) s.erase(at, p.size());
  return s;
}

}  // namespace

TEST_CASE("ident friction: a progress line on a terminal, erased before the results",
          "[cli][progress]") {
  const auto dir = scratch_dir("cli-progress");
  const std::string robot = std::string(IDENT_SOURCE_DIR) + "/models/ur10e/robot.yaml";
  const std::string log = std::string(IDENT_SOURCE_DIR) + "/datasets/ur10e_friction.csv";
  const std::string tty_yaml = (dir / "tty.yaml").string();
  const TtyRun tty =
      run_on_terminal({"friction", "--robot", robot, "--log", log, "--out", tty_yaml});
  REQUIRE(tty.code == 0);
  // The stages, each written over the previous one ('\r', no newline), one line of the
  // terminal's width less one ...
  const std::string erase = "\r" + std::string(kColumns - 1, ' ') + "\r";
  const std::size_t erased = tty.tty.find(erase);
  REQUIRE(erased != std::string::npos);
  const std::string progress = tty.tty.substr(0, erased);
  CAPTURE(progress);
  CHECK(progress.find("reading ur10e_friction.csv") != std::string::npos);
  CHECK(progress.find("fitting friction on 1 log (") != std::string::npos);
  CHECK(progress.find("residual envelope") != std::string::npos);
  CHECK(progress.find('\n') == std::string::npos);
  std::size_t stages = 0;
  for (std::size_t at = progress.find("\r["); at != std::string::npos;
       at = progress.find("\r[", at + 1)) {
    ++stages;
    const std::size_t next = progress.find('\r', at + 1);
    CHECK((next == std::string::npos ? progress.size() : next) - at - 1 == kColumns - 1);
  }
  CHECK(stages >= 4);
  // ... then erased, and then the results and the notes exactly as on plain files: nothing of
  // the progress line after the erasure, and none of it at all without a terminal.
  const std::string after = tty.tty.substr(erased + erase.size());
  const std::string plain_yaml = (dir / "plain.yaml").string();
  const RunResult plain =
      run_ident("friction --robot '" + robot + "' --log '" + log + "' --out '" + plain_yaml + "'");
  REQUIRE(plain.code == 0);
  CHECK(plain.err.find('\r') == std::string::npos);
  CHECK(plain.out.find('\r') == std::string::npos);
  CHECK(without(after, tty_yaml) == without(plain.out + plain.err, plain_yaml));
}
