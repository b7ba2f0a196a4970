#pragma once
// Runs the `ident` binary with arguments and captures exit code, stdout and stderr.

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "../support/paths.hpp"

namespace ident::test {

struct RunResult {
  int code = -1;
  std::string out, err;
};

inline std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// `args` is passed to /bin/sh after the binary's path: quote as you would in a shell.
inline RunResult run_ident(const std::string& args) {
  static int counter = 0;
  static const auto dir = scratch_dir("cli-runs");
  const std::string base = (dir / std::to_string(counter++)).string();
  const std::string cmd =
      std::string("'") + IDENT_EXE + "' " + args + " >'" + base + ".out' 2>'" + base + ".err'";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_all(base + ".out");
  r.err = read_all(base + ".err");
  return r;
}

}  // namespace ident::test
