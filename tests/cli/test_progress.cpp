// The progress line: on a terminal, `ident friction` shows what it is doing on stderr, one line
// rewritten in place, and erases it before printing its results; on a pipe or a file nothing of
// it appears. Stdout is the same either way.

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
  std::string tty;  // what the terminal (stderr) received
  std::string out;  // stdout, to a file
};

// Runs ident with stderr on a pseudo-terminal and stdout to `out_path`.
TtyRun run_on_terminal(const std::vector<std::string>& args, const std::string& out_path) {
  int master = -1, slave = -1;
  termios raw{};
  ::cfmakeraw(&raw);  // no "\n" -> "\r\n": the bytes as ident wrote them
  REQUIRE(::openpty(&master, &slave, nullptr, &raw, nullptr) == 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::close(master);
    const int out = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (out < 0 || ::dup2(out, 1) < 0 || ::dup2(slave, 2) < 0) ::_exit(126);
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
  r.out = read_all(out_path);
  return r;
}

}  // namespace

TEST_CASE("ident friction: a progress line on a terminal, erased before the results",
          "[cli][progress]") {
  const auto dir = scratch_dir("cli-progress");
  const std::string robot = std::string(IDENT_SOURCE_DIR) + "/models/ur10e/robot.yaml";
  const std::string log = std::string(IDENT_SOURCE_DIR) + "/datasets/ur10e_friction.csv";
  const TtyRun tty = run_on_terminal(
      {"friction", "--robot", robot, "--log", log, "--out", (dir / "tty.yaml").string()},
      (dir / "tty.out").string());
  REQUIRE(tty.code == 0);
  CHECK(tty.tty.find("reading ") != std::string::npos);
  CHECK(tty.tty.find("fitting friction on 1 log (") != std::string::npos);
  CHECK(tty.tty.find("residual envelope") != std::string::npos);
  // Every stage is written over the previous one ('\r', no newline), and the last thing on the
  // line is the erasure: spaces, then '\r', before the notes (which end the terminal output).
  const std::size_t erased = tty.tty.rfind("\r");
  REQUIRE(erased != std::string::npos);
  const std::size_t first_note = tty.tty.find("note:");
  if (first_note != std::string::npos) CHECK(erased < first_note);
  CHECK(tty.tty.substr(0, first_note).find('\n') == std::string::npos);

  // The same command on plain files: no progress at all, and the same stdout.
  const RunResult plain = run_ident("friction --robot '" + robot + "' --log '" + log + "' --out '" +
                                    (dir / "plain.yaml").string() + "'");
  REQUIRE(plain.code == 0);
  CHECK(plain.err.find("reading ") == std::string::npos);
  CHECK(plain.err.find('\r') == std::string::npos);
  std::string tty_out = tty.out, plain_out = plain.out;
  const auto strip_path = [](std::string s, const std::string& p) {
    for (std::size_t at = s.find(p); at != std::string::npos; at = s.find(p)) s.erase(at, p.size());
    return s;
  };
  CHECK(strip_path(tty_out, (dir / "tty.yaml").string()) ==
        strip_path(plain_out, (dir / "plain.yaml").string()));
}
