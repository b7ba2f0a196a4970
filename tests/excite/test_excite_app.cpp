// `ident excite` end to end (run_excite): traj.csv + traj.yaml written, impossible limits leave
// nothing behind, --check on a shipped dataset.

#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "commands.hpp"
#include "ident/core/error.hpp"
#include "ident/excite/information.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/model/robot_model.hpp"

using namespace ident;

namespace {
bool exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}
std::string first_line(const std::string& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  return line;
}
app::ExciteOptions base() {
  app::ExciteOptions o;
  o.robot = std::string(IDENT_SOURCE_DIR) + "/models/ur10e/robot.yaml";
  o.for_set = "payload";
  o.duration = 20.0;
  o.starts = 1;
  o.max_evaluations = 5;
  o.rate = 100.0;
  return o;
}
}  // namespace

TEST_CASE("ident excite writes traj.csv and traj.yaml beside it", "[excite][app]") {
  app::ExciteOptions o = base();
  o.out = std::string(IDENT_BINARY_DIR) + "/excite_app_traj.csv";
  const std::string yaml = std::string(IDENT_BINARY_DIR) + "/excite_app_traj.yaml";
  std::remove(o.out.c_str());
  std::remove(yaml.c_str());
  REQUIRE(app::run_excite(o) == 0);
  CHECK(first_line(o.out) ==
        "t,q1,q2,q3,q4,q5,q6,dq1,dq2,dq3,dq4,dq5,dq6,ddq1,ddq2,ddq3,ddq4,ddq5,ddq6");
  CHECK(first_line(yaml) == "format: ident-excite/1");
  std::ifstream in(o.out);
  std::size_t rows = 0;
  for (std::string line; std::getline(in, line);) ++rows;
  CHECK(rows == 1 + 2001);  // header + 20 s at 100 Hz, both ends included
  std::remove(o.out.c_str());
  std::remove(yaml.c_str());
}

TEST_CASE("ident excite: impossible limits are one error and write nothing", "[excite][app]") {
  app::ExciteOptions o = base();
  o.out = std::string(IDENT_BINARY_DIR) + "/excite_app_bad.csv";
  std::remove(o.out.c_str());
  o.margin = 3.2;
  CHECK_THROWS_WITH(app::run_excite(o),
                    Catch::Contains("elbow_joint") && Catch::Contains("margin"));
  CHECK_FALSE(exists(o.out));
  CHECK_FALSE(exists(std::string(IDENT_BINARY_DIR) + "/excite_app_bad.yaml"));
  o.margin = 0.05;
  o.for_set = "friction,inertia";
  CHECK_THROWS_AS(app::run_excite(o), app::UsageError);
}

TEST_CASE("ident excite --check scores a shipped log", "[excite][app]") {
  app::ExciteOptions o = base();
  o.check = std::string(IDENT_SOURCE_DIR) + "/datasets/ur10e_friction.csv";
  o.for_set = "friction,payload";
  CHECK(app::run_excite(o) == 0);
}

TEST_CASE("ident excite --report and --write-random", "[excite][app][report]") {
  app::ExciteOptions o = base();
  const std::string dir = std::string(IDENT_BINARY_DIR) + "/excite_app_report";
  ::mkdir(dir.c_str(), 0755);
  o.out = dir + "/traj.csv";
  o.report = dir + "/r.html";
  o.write_random = dir + "/random.csv";
  REQUIRE(app::run_excite(o) == 0);
  std::ifstream in(o.report);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string html = ss.str();
  // Four panels (q, q', q'', torque) per joint and the starts' plot; every parameter's row.
  std::size_t svgs = 0;
  for (std::size_t p = html.find("<svg"); p != std::string::npos; p = html.find("<svg", p + 1))
    ++svgs;
  CHECK(svgs == 4 * 6 + 1);
  CHECK(html.find("Expected standard deviation per parameter") != std::string::npos);
  CHECK(html.find("best random start") != std::string::npos);
  CHECK(html.find("</html>") != std::string::npos);
  // The random start is a trajectory of the same length, at rest at the same pose.
  CHECK(first_line(dir + "/random.yaml") == "format: ident-excite/1");
  std::ifstream a(o.out), b(o.write_random);
  std::size_t ra = 0, rb = 0;
  for (std::string line; std::getline(a, line);) ++ra;
  for (std::string line; std::getline(b, line);) ++rb;
  CHECK(ra == rb);
}

TEST_CASE("ident excite --urscript writes a servoj program of the design", "[excite][app]") {
  app::ExciteOptions o = base();
  const std::string dir = std::string(IDENT_BINARY_DIR) + "/excite_app_urscript";
  ::mkdir(dir.c_str(), 0755);
  o.out = dir + "/traj.csv";
  o.urscript = dir + "/traj.script";
  REQUIRE(app::run_excite(o) == 0);
  std::ifstream in(o.urscript);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  CHECK(s.rfind("def ident_excite():\n", 0) == 0);
  CHECK(s.size() > 20);
  CHECK(s.substr(s.size() - 15) == "ident_excite()\n");
  // One servoj loop for the Fourier part, two per rest-to-motion move (hold, move), one final
  // hold; every loop closed. (--for payload: no moves.)
  std::size_t servoj = 0, whiles = 0, ends = 0;
  std::istringstream lines(s);
  for (std::string line; std::getline(lines, line);) {
    servoj += line.find("servoj(q, t=0.002") != std::string::npos;
    whiles += line.find("  while t < ") == 0;
    ends += line == "  end";
  }
  CHECK(servoj == 2);
  CHECK(whiles == 2);
  CHECK(ends == 2);
  // 6 joint lines, each with one sin and one cos term per harmonic.
  CHECK(s.find("    q[5] = ") != std::string::npos);
  CHECK(s.find("c5") != std::string::npos);
  // A 7-joint arm is refused before anything is designed or written.
  app::ExciteOptions p = base();
  p.robot = std::string(IDENT_SOURCE_DIR) + "/models/panda/robot.yaml";
  p.out = dir + "/panda.csv";
  p.urscript = dir + "/panda.script";
  CHECK_THROWS_WITH(app::run_excite(p), Catch::Contains("--urscript: a UR arm has 6 joints"));
  CHECK(!exists(p.out));
}

TEST_CASE("check_summaries: the --check score of a log in one line (ident dynamics)",
          "[excite][app]") {
  const RobotModel model =
      RobotModel::load(std::string(IDENT_SOURCE_DIR) + "/models/ur10e/robot.yaml");
  LogOptions lo;
  lo.n_joints = model.dof();
  lo.current_gain = model.current_gains();
  const Log log = read_log(std::string(IDENT_SOURCE_DIR) + "/datasets/ur10e_friction.csv", lo);
  excite::ParameterSet rigid;
  rigid.dynamics = true;
  const std::vector<std::string> lines = excite::check_summaries(model, {log, log}, rigid);
  REQUIRE(lines.size() == 2);
  CHECK(lines[0] == lines[1]);
  // The same numbers as `ident excite --check --for dynamics` (docs/excite.md): every one of the
  // 40 base parameters identified by this friction log.
  CHECK(lines[0].rfind("log det F ", 0) == 0);
  CHECK(lines[0].find("rank 40/40") != std::string::npos);
  CHECK(lines[0].find("unidentified") == std::string::npos);
}
