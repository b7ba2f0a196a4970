// The bad-input corpus (tests/corpus/cases.txt): every row is a test case, run through the
// library (read_log, load_column_map, RobotModel::load) and through the real `ident` binary.
//
// Contract checked for every bad input (docs/cli.mdcore/error.hpp):
// - the library throws ident::InputError (nothing else) whose message is one line that starts with
//   the offending file and the place in it ("path:line:column: " or "path: key '...'"; URDF
//   messages name the link or joint, urdfdom reports no lines) and contains the row's fragment;
// - the binary exits 1 (bad input) or 2 (usage), prints exactly one line on stderr, "error: " and
//   the same message, and leaves its scratch folder exactly as it was (no output, no temporary
//   file, no input overwritten).
//
// Cases are registered at start-up from cases.txt, so adding a case is adding a file and a line.
// Rows that run `ident friction` (detect, payload, validate) are registered only when
// `ident --help` lists that subcommand.

#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <typeinfo>
#include <vector>

#include "../support/paths.hpp"
#include "ident/core/error.hpp"
#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/friction_yaml.hpp"
#include "ident/payload/payload_yaml.hpp"
#include "ident/runtime/detector_config.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

const std::string kCorpus = std::string(IDENT_SOURCE_DIR) + "/tests/corpus";
const std::string kCasesFile = kCorpus + "/cases.txt";
const std::string kExe = IDENT_EXE;

// CLI11 follows a usage error with this hint line; the one-line rule is checked on the line
// before it. Set to false once main.cpp prints usage errors on one line.
constexpr bool kUsageHintTolerated = true;

// ---------------------------------------------------------------------------------------------
// Text helpers

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

std::vector<std::string> split(const std::string& s, const std::string& sep) {
  std::vector<std::string> out;
  std::size_t p = 0;
  for (;;) {
    const auto q = s.find(sep, p);
    out.push_back(trim(s.substr(p, q == std::string::npos ? std::string::npos : q - p)));
    if (q == std::string::npos) return out;
    p = q + sep.size();
  }
}

using Vars = std::map<std::string, std::string>;

std::string expand(std::string s, const Vars& vars) {
  for (const auto& [name, value] : vars) {
    const std::string key = "{" + name + "}";
    for (auto p = s.find(key); p != std::string::npos; p = s.find(key, p + value.size()))
      s.replace(p, key.size(), value);
  }
  return s;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool is_digits(const std::string& s, std::size_t b, std::size_t e) {
  if (b >= e) return false;
  for (std::size_t i = b; i < e; ++i) {
    if (s[i] < '0' || s[i] > '9') return false;
  }
  return true;
}

// True when `msg` starts with `path` and a place: ":line:col: ", ":line: " or ": key '"; for a
// URDF any ": " (urdfdom reports no line numbers, the message names the link or joint).
bool names_file_and_place(const std::string& msg, const std::string& path) {
  if (msg.compare(0, path.size(), path) != 0) return false;
  const std::string rest = msg.substr(path.size());
  if (rest.compare(0, 7, ": key '") == 0) return true;
  if (path.size() > 5 && path.compare(path.size() - 5, 5, ".urdf") == 0 &&
      rest.compare(0, 2, ": ") == 0)
    return true;
  if (rest.empty() || rest[0] != ':') return false;
  const auto c1 = rest.find(':', 1);
  if (c1 == std::string::npos || !is_digits(rest, 1, c1)) return false;
  if (rest.compare(c1, 2, ": ") == 0) return true;
  const auto c2 = rest.find(':', c1 + 1);
  return c2 != std::string::npos && is_digits(rest, c1 + 1, c2) && rest.compare(c2, 2, ": ") == 0;
}

// The library's message: one line, the fragment, and (unless waived) file and place first.
void check_message(const std::string& msg, const std::string& expected,
                   const std::vector<std::string>& files, const std::string& waiver) {
  INFO("message: " << msg);
  CHECK(msg.find('\n') == std::string::npos);
  CHECK_THAT(msg, Contains(expected));
  bool placed = false;
  bool named = false;
  for (const auto& f : files) {
    if (f.empty()) continue;
    placed = placed || names_file_and_place(msg, f);
    named = named || msg.compare(0, f.size() + 1, f + ":") == 0;
  }
  CHECK(named);
  if (waiver.empty()) {
    CHECK(placed);
  } else {
    WARN("place check waived: " << waiver);
  }
}

// ---------------------------------------------------------------------------------------------
// Running the binary

struct RunResult {
  int code = -1;
  std::string out, err;
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// `args` is split on blanks (corpus paths have none); each word is quoted.
RunResult run_ident(const std::string& args, const fs::path& io_dir) {
  std::string cmd = "timeout -k 5 120 " + quote(kExe);
  std::istringstream words(args);
  for (std::string w; words >> w;) cmd += " " + quote(w);
  const std::string base = (io_dir / "run").string();
  cmd += " >" + quote(base + ".out") + " 2>" + quote(base + ".err") + " </dev/null";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(base + ".out");
  r.err = read_file(base + ".err");
  return r;
}

// The subcommands `ident --help` lists.
std::vector<std::string> ident_subcommands() {
  const std::string cmd = quote(kExe) + " --help 2>/dev/null";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return {};
  std::string text;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) text.append(buf, n);
  ::pclose(p);
  std::vector<std::string> names;
  std::istringstream lines(text.substr(std::min(text.size(), text.find("Subcommands:"))));
  std::string l;
  std::getline(lines, l);  // the "Subcommands:" line
  while (std::getline(lines, l)) {
    std::istringstream words(l);
    std::string w;
    if (words >> w) names.push_back(w);
  }
  return names;
}

// Every file under `dir` with its contents.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = read_file(e.path());
  }
  return files;
}

std::vector<std::string> keys(const std::map<std::string, std::string>& m) {
  std::vector<std::string> k;
  for (const auto& kv : m) k.push_back(kv.first);
  return k;
}

// A private scratch folder holding a copy of planar2 (robot.yaml, planar2.urdf) and of the
// planar2 dataset (log.csv), for cases whose output would overwrite an input.
struct Scratch {
  fs::path dir, io;
  explicit Scratch(const std::string& name) {
    const fs::path root = ident::test::scratch_dir("corpus-" + name);
    dir = root / "case";
    io = root / "io";
    fs::create_directories(dir);
    fs::create_directories(io);
    fs::copy_file(ident::test::source_path("models/planar2/robot.yaml"), dir / "robot.yaml");
    fs::copy_file(ident::test::source_path("models/planar2/planar2.urdf"), dir / "planar2.urdf");
    fs::copy_file(ident::test::source_path("datasets/planar2_friction.csv"), dir / "log.csv");
  }
};

Vars base_vars() {
  return {{"dir", kCorpus},
          {"models", ident::test::source_path("models")},
          {"datasets", ident::test::source_path("datasets")},
          {"planar2", ident::test::source_path("models/planar2/robot.yaml")}};
}

// The binary failed as it should: exit code, one "error: " line with the fragment, no new file.
void check_cli_failure(const std::string& args, int code, const std::string& expected,
                       const Scratch& s) {
  const auto before = snapshot(s.dir);
  const RunResult r = run_ident(args, s.io);
  INFO("ident " << args);
  INFO("stderr: " << r.err);
  CHECK(r.code == code);
  std::vector<std::string> lines;
  std::istringstream in(r.err);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  REQUIRE(!lines.empty());
  CHECK_THAT(lines[0], StartsWith("error: "));
  CHECK_THAT(lines[0], Contains(expected));
  const bool hint = kUsageHintTolerated && r.code == 2 && lines.size() == 2 &&
                    lines[1].rfind("Run 'ident ", 0) == 0 && lines[1].size() > 19 &&
                    lines[1].substr(lines[1].size() - 19) == " --help' for usage.";
  CHECK((lines.size() == 1 || hint));
  CHECK(r.err.back() == '\n');
  const auto after = snapshot(s.dir);
  CHECK(keys(after) == keys(before));
  CHECK(after == before);
}

// ---------------------------------------------------------------------------------------------
// The rows

struct LogRow {
  std::string log, robot, map, expected, waiver;
  bool isolate = false;  // known bug: run the library in a child process (it may crash)
};
struct RobotRow {
  std::string robot, expected, waiver;
  bool isolate = false;
};
// friction.yaml, payload.yaml or detector.yaml (for planar2: 2 joints).
struct FileRow {
  std::string kind, file, expected, waiver;
  bool isolate = false;
};
struct CliRow {
  std::string name, args, expected;
  int code = 0;
};
struct GapRow {
  std::string log, robot;
  std::vector<ident::Gap> gaps;  // index, line, dt (t unused)
};

std::string corpus_path(const std::string& rel) {
  return rel == "-" ? std::string() : kCorpus + "/" + rel;
}
std::string robot_path(const std::string& rel) {
  return rel == "-" ? ident::test::source_path("models/planar2/robot.yaml") : corpus_path(rel);
}

ident::LogOptions log_options(const ident::RobotModel& model) {
  ident::LogOptions o;
  o.n_joints = model.dof();
  o.current_gain = model.current_gains();
  return o;
}

// What a library call did: threw InputError (text = its message), returned, threw something else,
// or (run in a child process) died.
struct Outcome {
  enum Kind : char { kInputError = 'E', kReturned = 'R', kOther = 'X', kCrashed = 'C' };
  Kind kind = kReturned;
  std::string text;
};

Outcome call_library(const std::function<void()>& call) {
  try {
    call();
    return {Outcome::kReturned, "returned normally"};
  } catch (const ident::InputError& e) {
    return {Outcome::kInputError, e.what()};
  } catch (const std::exception& e) {
    return {Outcome::kOther, std::string("threw ") + typeid(e).name() + ": " + e.what()};
  }
}

// As call_library, in a child process: a known crash then fails its case instead of ending it.
Outcome call_library_isolated(const std::function<void()>& call) {
  int fds[2];
  REQUIRE(::pipe(fds) == 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::close(fds[0]);
    const Outcome o = call_library(call);
    const std::string msg = std::string(1, o.kind) + o.text;
    for (std::size_t done = 0; done < msg.size();) {
      const ssize_t w = ::write(fds[1], msg.data() + done, msg.size() - done);
      if (w <= 0) break;
      done += static_cast<std::size_t>(w);
    }
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string msg;
  char buf[4096];
  for (ssize_t r; (r = ::read(fds[0], buf, sizeof buf)) > 0;)
    msg.append(buf, static_cast<std::size_t>(r));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFSIGNALED(status))
    return {Outcome::kCrashed, "died of signal " + std::to_string(WTERMSIG(status))};
  if (msg.empty()) return {Outcome::kCrashed, "exited without a result"};
  return {static_cast<Outcome::Kind>(msg[0]), msg.substr(1)};
}

Outcome outcome_of(bool isolate, const std::function<void()>& call) {
  return isolate ? call_library_isolated(call) : call_library(call);
}

void run_log_library(const LogRow& row) {
  Vars v = base_vars();
  v["log"] = corpus_path(row.log);
  v["map"] = corpus_path(row.map);
  v["robot"] = robot_path(row.robot);
  const std::string expected = expand(row.expected, v);
  const ident::RobotModel model = ident::RobotModel::load(v["robot"]);  // the robot is valid
  const Outcome o = outcome_of(row.isolate, [&] {
    ident::LogOptions opts = log_options(model);
    ident::ColumnMap map;
    if (row.map != "-") {
      map = ident::load_column_map(v["map"]);
      opts.columns = &map;
    }
    (void)ident::read_log(v["log"], opts);
  });
  INFO(o.text);
  REQUIRE(o.kind == Outcome::kInputError);
  check_message(o.text, expected, {v["log"], v["map"]}, row.waiver);
}

void run_log_cli(const LogRow& row, const std::string& id) {
  const Scratch s(id);
  Vars v = base_vars();
  v["log"] = corpus_path(row.log);
  v["map"] = corpus_path(row.map);
  v["robot"] = robot_path(row.robot);
  std::string args = "friction --robot " + v["robot"] + " --log " + v["log"];
  if (row.map != "-") args += " --columns " + v["map"];
  args += " --out " + (s.dir / "friction.yaml").string();
  check_cli_failure(args, 1, expand(row.expected, v), s);
}

void run_robot_library(const RobotRow& row) {
  Vars v = base_vars();
  v["robot"] = robot_path(row.robot);
  const std::string expected = expand(row.expected, v);
  const Outcome o = outcome_of(row.isolate, [&] { (void)ident::RobotModel::load(v["robot"]); });
  INFO(o.text);
  REQUIRE(o.kind == Outcome::kInputError);
  const std::string& msg = o.text;
  // The place is in robot.yaml or in the URDF it names.
  std::vector<std::string> files = {v["robot"]};
  const fs::path folder = fs::path(v["robot"]).parent_path();
  for (const auto& e : fs::directory_iterator(folder)) {
    if (e.path().extension() == ".urdf") files.push_back(e.path().lexically_normal().string());
  }
  files.push_back(ident::test::source_path("models/planar2/planar2.urdf"));
  check_message(msg, expected, files, row.waiver);
}

void run_robot_cli(const RobotRow& row, const std::string& id) {
  const Scratch s(id);
  Vars v = base_vars();
  v["robot"] = robot_path(row.robot);
  check_cli_failure("inspect --robot " + v["robot"], 1, expand(row.expected, v), s);
}

// A valid friction.yaml for planar2 (and the corpus's detector.yaml and payload.yaml rows).
const std::string kPlanar2Friction = kCorpus + "/friction/good.yaml";

// Reads `path` as a file of `kind` ("friction", "payload", "detector").
void read_file_of_kind(const std::string& kind, const std::string& path) {
  if (kind == "friction") {
    (void)ident::read_friction_yaml(path);
  } else if (kind == "payload") {
    (void)ident::read_payload_yaml(path);
  } else {
    (void)ident::runtime::read_detector_yaml(path, 2);
  }
}

void run_file_library(const FileRow& row) {
  Vars v = base_vars();
  v["file"] = corpus_path(row.file);
  const Outcome o = outcome_of(row.isolate, [&] { read_file_of_kind(row.kind, v["file"]); });
  INFO(o.text);
  REQUIRE(o.kind == Outcome::kInputError);
  check_message(o.text, expand(row.expected, v), {v["file"]}, row.waiver);
}

// `ident detect` on planar2's dataset, reading the row's file as --friction, --payload or
// --detector.
void run_file_cli(const FileRow& row, const std::string& id) {
  const Scratch s(id);
  Vars v = base_vars();
  v["file"] = corpus_path(row.file);
  const std::string common = "detect --robot " + (s.dir / "robot.yaml").string() + " --log " +
                             (s.dir / "log.csv").string() + " --out " +
                             (s.dir / "out.csv").string();
  std::string args;
  if (row.kind == "friction") {
    args = common + " --friction " + v["file"];
  } else if (row.kind == "payload") {
    args = common + " --friction " + kPlanar2Friction + " --payload " + v["file"];
  } else {
    args = common + " --friction " + kPlanar2Friction + " --detector " + v["file"];
  }
  check_cli_failure(args, 1, expand(row.expected, v), s);
  CHECK(!fs::exists(s.dir / "out.csv"));
}

void run_cli(const CliRow& row) {
  const Scratch s(row.name);
  Vars v = base_vars();
  v["scratch"] = s.dir.string();
  v["out"] = (s.dir / "out.csv").string();
  if (row.args.find("{scratch}/friction.yaml") !=
      std::string::npos) {  // a valid input for detect, payload, validate
    const RunResult fit =
        run_ident("friction --robot " + v["scratch"] + "/robot.yaml --log " + v["scratch"] +
                      "/log.csv --out " + v["scratch"] + "/friction.yaml",
                  s.io);
    INFO(fit.err);
    REQUIRE(fit.code == 0);
  }
  check_cli_failure(expand(row.args, v), row.code, expand(row.expected, v), s);
  CHECK(!fs::exists(s.dir / "out.csv"));
}

void run_gap(const GapRow& row) {
  const std::string log_path = corpus_path(row.log);
  const ident::RobotModel model = ident::RobotModel::load(robot_path(row.robot));
  const ident::Log log = ident::read_log(log_path, log_options(model));
  REQUIRE(log.gaps.size() == row.gaps.size());
  for (std::size_t k = 0; k < row.gaps.size(); ++k) {
    CHECK(log.gaps[k].index == row.gaps[k].index);
    CHECK(log.gaps[k].line == row.gaps[k].line);
    CHECK(log.gaps[k].dt == Approx(row.gaps[k].dt).epsilon(1e-9));
  }
}

// ---------------------------------------------------------------------------------------------
// Registration

class Invoker : public Catch::ITestInvoker {
 public:
  explicit Invoker(std::function<void()> fn) : fn_(std::move(fn)) {}
  void invoke() const override { fn_(); }

 private:
  std::function<void()> fn_;
};

struct Registrar {
  std::deque<std::string> names;  // Catch keeps a pointer to the file name only; keep all alive
  std::map<std::string, int> used;

  void add(std::string name, const std::string& tags, std::size_t line, std::function<void()> fn) {
    if (used[name]++ > 0) name += " (line " + std::to_string(line) + ")";
    names.push_back(name);
    Catch::getMutableRegistryHub().registerTest(
        Catch::makeTestCase(new Invoker(std::move(fn)), "", Catch::NameAndTags(names.back(), tags),
                            Catch::SourceLineInfo(kCasesFile.c_str(), line)));
  }

  void fail(std::size_t line, const std::string& what) {
    add("corpus cases.txt line " + std::to_string(line), "[corpus]", line,
        [what] { FAIL("cases.txt: " + what); });
  }

  Registrar() {
    std::ifstream in(kCasesFile);
    if (!in) {
      fail(0, "cannot open " + kCasesFile);
      return;
    }
    const std::vector<std::string> subcommands = ident_subcommands();
    auto listed = [&](const std::string& name) {
      return std::find(subcommands.begin(), subcommands.end(), name) != subcommands.end();
    };
    const bool friction = listed("friction");
    std::size_t no = 0;
    for (std::string line; std::getline(in, line);) {
      ++no;
      if (trim(line).empty() || trim(line)[0] == '#') continue;
      const auto f = split(line, " | ");
      const std::string& kind = f[0];
      // Optional trailing fields: "waive-place: <why>", "known-bug: <what>".
      std::string waiver;
      std::string known_bug;
      auto options_from = [&](std::size_t k) {
        for (; k < f.size(); ++k) {
          if (f[k].compare(0, 12, "waive-place:") == 0) {
            waiver = trim(f[k].substr(12));
          } else if (f[k].compare(0, 10, "known-bug:") == 0) {
            known_bug = trim(f[k].substr(10));
          } else {
            return false;
          }
        }
        return true;
      };
      // A known bug keeps its row (the input stays in the corpus) but may fail: [!mayfail].
      auto tags = [&](const std::string& t) {
        return known_bug.empty() ? t : t + "[!mayfail][known-bug]";
      };
      auto named = [&](const std::string& n) { return known_bug.empty() ? n : n + " known-bug"; };
      auto wrap = [&](std::function<void()> fn) -> std::function<void()> {
        if (known_bug.empty()) return fn;
        return [fn, bug = known_bug] {
          WARN("known bug (row may fail until fixed): " << bug);
          fn();
        };
      };
      if (kind == "log" && f.size() >= 5 && options_from(5)) {
        const LogRow row{f[1], f[2], f[3], f[4], waiver, !known_bug.empty()};
        const std::string id = row.log + (row.map != "-" ? "+" + row.map : "");
        add(named("corpus " + id + " read_log"), tags("[corpus][log]"), no,
            wrap([row] { run_log_library(row); }));
        if (friction) {
          add(named("corpus " + id + " ident friction"), tags("[corpus][log][cli]"), no,
              wrap([row, no] { run_log_cli(row, "log-" + std::to_string(no)); }));
        }
      } else if (kind == "robot" && f.size() >= 3 && options_from(3)) {
        const RobotRow row{f[1], f[2], waiver, !known_bug.empty()};
        add(named("corpus " + row.robot + " RobotModel::load"), tags("[corpus][robot]"), no,
            wrap([row] { run_robot_library(row); }));
        add(named("corpus " + row.robot + " ident inspect"), tags("[corpus][robot][cli]"), no,
            wrap([row, no] { run_robot_cli(row, "robot-" + std::to_string(no)); }));
      } else if ((kind == "friction" || kind == "payload" || kind == "detector") && f.size() >= 3 &&
                 options_from(3)) {
        const FileRow row{kind, f[1], f[2], waiver, !known_bug.empty()};
        add(named("corpus " + row.file + " read"), tags("[corpus][" + kind + "]"), no,
            wrap([row] { run_file_library(row); }));
        if (listed("detect")) {
          add(named("corpus " + row.file + " ident detect"), tags("[corpus][" + kind + "][cli]"),
              no, wrap([row, no] { run_file_cli(row, row.kind + "-" + std::to_string(no)); }));
        }
      } else if (kind == "cli" && f.size() >= 5 && options_from(5)) {
        CliRow row{f[1], f[2], f[4], 0};
        row.code = std::atoi(f[3].c_str());
        if (row.code != 1 && row.code != 2) {
          fail(no, "exit code must be 1 or 2");
          continue;
        }
        // Subcommands still being written are tested once `ident --help` lists them.
        const std::string first = row.args.substr(0, row.args.find(' '));
        const bool gated =
            first == "friction" || first == "detect" || first == "payload" || first == "validate";
        if (gated && !listed(first)) continue;
        if (row.args.find("{scratch}/friction.yaml") != std::string::npos && !friction) continue;
        add(named("corpus cli " + row.name), tags("[corpus][cli]"), no,
            wrap([row] { run_cli(row); }));
      } else if (kind == "gap" && f.size() == 4) {
        GapRow row{f[1], f[2], {}};
        for (const auto& g : split(f[3], " ")) {  // index@line~dt
          ident::Gap gap;
          if (std::sscanf(g.c_str(), "%zu@%zu~%lf", &gap.index, &gap.line, &gap.dt) != 3) {
            fail(no, "gap '" + g + "': expected index@line~dt");
            continue;
          }
          row.gaps.push_back(gap);
        }
        add("corpus " + row.log + " gaps", "[corpus][log]", no, [row] { run_gap(row); });
      } else {
        fail(no, "unknown kind or wrong field count: " + line);
      }
    }
  }
};

const Registrar registrar;

}  // namespace

// The valid files the bad ones of the friction, payload and detector rows are edited from: each
// reads, so a row fails for its one edit.
TEST_CASE("corpus: the good friction.yaml, payload.yaml and detector.yaml read", "[corpus]") {
  for (const char* kind : {"friction", "payload", "detector"}) {
    const std::string path = kCorpus + "/" + kind + "/good.yaml";
    INFO(path);
    CHECK_NOTHROW(read_file_of_kind(kind, path));
  }
}
