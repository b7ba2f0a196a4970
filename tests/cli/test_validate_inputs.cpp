// `ident validate` tells fitted from held-out logs by the file, not by how its path is typed
// (same file under another spelling, a copy, the friction file read from another folder), and
// warns when friction.yaml was fitted with another robot.yaml.

#include <catch2/catch.hpp>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>

#include "run.hpp"

using namespace ident::test;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

// Runs `ident args` with `cwd` as the working directory (in a subshell).
RunResult run_in(const fs::path& cwd, const std::string& args) {
  const fs::path out = cwd / "run.out", err = cwd / "run.err";
  const std::string cmd = "cd '" + cwd.string() + "' && '" + IDENT_EXE + "' " + args + " >'" +
                          out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_all(out.string());
  r.err = read_all(err.string());
  return r;
}

// The `fitted:` flag of every log in a metrics.yaml.
std::vector<bool> fitted_flags(const fs::path& metrics) {
  std::vector<bool> out;
  for (const auto& l : YAML::LoadFile(metrics.string())["logs"])
    out.push_back(l["fitted"].as<bool>());
  return out;
}

}  // namespace

TEST_CASE("validate: a fitted log is fitted under any path, as a copy, from another folder",
          "[cli][validate]") {
  const fs::path dir = scratch_dir("validate-identity"), run = dir / "run";
  fs::create_directories(run);
  for (const char* f : {"robot.yaml", "planar2.urdf"})
    fs::copy_file(source_path(std::string("models/planar2/") + f), run / f);
  fs::copy_file(source_path("datasets/planar2_friction.csv"), run / "log.csv");
  fs::copy_file(run / "log.csv", run / "copy.csv");
  {  // a held-out log: the same run without its last 2000 rows
    std::ifstream in(run / "log.csv");
    std::ofstream out(run / "part.csv");
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    for (std::size_t k = 0; k + 2000 < lines.size(); ++k) out << lines[k] << '\n';
  }
  REQUIRE(run_in(run, "friction --robot robot.yaml --log log.csv --out f.yaml").code == 0);

  const auto here = run_in(run,
                           "validate --robot robot.yaml --friction f.yaml --log ./log.csv "
                           "--log copy.csv --log part.csv --metrics m.yaml");
  REQUIRE(here.code == 0);
  CHECK_THAT(here.out, Contains("./log.csv (fit)"));
  CHECK_THAT(here.out, Contains("copy.csv (fit)"));
  CHECK_THAT(here.out, Contains("part.csv (held out)"));
  CHECK(fitted_flags(run / "m.yaml") == std::vector<bool>{true, true, false});
  CHECK(here.err.find("warning") == std::string::npos);
  CHECK(here.err.find("not found") == std::string::npos);

  // From the parent folder: friction.yaml's relative paths are found beside it.
  const auto parent = run_in(dir,
                             "validate --robot run/robot.yaml --friction run/f.yaml "
                             "--log run/log.csv --log run/part.csv --metrics m.yaml");
  REQUIRE(parent.code == 0);
  CHECK(fitted_flags(dir / "m.yaml") == std::vector<bool>{true, false});
  CHECK(parent.err.find("warning") == std::string::npos);

  // A friction.yaml whose fitted log cannot be found: a note, and a path compared as text.
  fs::create_directories(dir / "elsewhere");
  fs::copy_file(run / "f.yaml", dir / "elsewhere" / "f.yaml");
  const auto lost = run_in(dir,
                           "validate --robot run/robot.yaml --friction elsewhere/f.yaml "
                           "--log run/log.csv");
  REQUIRE(lost.code == 0);
  CHECK_THAT(lost.out, Contains("run/log.csv (held out)"));
  CHECK_THAT(lost.err, Contains("fitted log 'log.csv' not found"));
  CHECK_THAT(lost.err, Contains("its robot 'robot.yaml' not found"));
}

TEST_CASE("validate warns when friction.yaml was fitted with another robot.yaml",
          "[cli][validate]") {
  const fs::path dir = scratch_dir("validate-robot");
  for (const char* f : {"robot.yaml", "planar2.urdf"})
    fs::copy_file(source_path(std::string("models/planar2/") + f), dir / f);
  fs::copy_file(source_path("datasets/planar2_friction.csv"), dir / "log.csv");
  fs::copy_file(dir / "robot.yaml", dir / "same.yaml");
  fs::copy_file(dir / "robot.yaml", dir / "other.yaml");
  std::ofstream(dir / "other.yaml", std::ios::app) << "# edited\n";
  REQUIRE(run_in(dir, "friction --robot robot.yaml --log log.csv --out f.yaml").code == 0);

  const auto same = run_in(dir, "validate --robot same.yaml --friction f.yaml --log log.csv");
  REQUIRE(same.code == 0);
  CHECK(same.err.find("warning") == std::string::npos);
  const auto other = run_in(dir, "validate --robot other.yaml --friction f.yaml --log log.csv");
  REQUIRE(other.code == 0);
  CHECK_THAT(other.err, Contains("warning: f.yaml: fitted with robot 'robot.yaml', which differs "
                                 "from --robot 'other.yaml'"));
}

TEST_CASE("validate on a log without motion: R² not meaningful, said so", "[cli][validate]") {
  const fs::path dir = scratch_dir("validate-rest");
  for (const char* f : {"robot.yaml", "planar2.urdf"})
    fs::copy_file(source_path(std::string("models/planar2/") + f), dir / f);
  fs::copy_file(source_path("datasets/planar2_friction.csv"), dir / "log.csv");
  {  // the first 0.5 s of the dataset: the arm at rest (its positions are 0 until 0.95 s)
    std::ifstream in(dir / "log.csv");
    std::ofstream out(dir / "rest.csv");
    std::string l;
    for (int k = 0; k < 5 + 100 && std::getline(in, l); ++k) out << l << '\n';
  }
  REQUIRE(run_in(dir, "friction --robot robot.yaml --log log.csv --out f.yaml").code == 0);
  const auto r = run_in(dir,
                        "validate --robot robot.yaml --friction f.yaml --log rest.csv "
                        "--log log.csv --metrics m.yaml");
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Contains("trust: no flags"));  // the fit itself is fine
  CHECK_THAT(r.out, Contains("j1 joint1: R² not meaningful: 0 moving samples"));
  CHECK_THAT(r.out, Contains("j2 joint2: R² not meaningful: 0 moving samples"));
  const YAML::Node m = YAML::LoadFile((dir / "m.yaml").string());
  CHECK(m["trust"][0]["trusted"].as<bool>());
  // Fitting logs come first: log.csv, moving, nothing to flag; then rest.csv.
  CHECK(m["logs"][0]["joints"][0]["flags"].size() == 0);
  CHECK(m["logs"][1]["joints"][0]["flags"][0]["check"].as<std::string>() == "no_motion");
}

TEST_CASE("validate warns when it reads logs otherwise than the fit did", "[cli][validate]") {
  const fs::path dir = scratch_dir("validate-read-options");
  const std::string robot = source_path("models/ur10e/robot.yaml");
  const std::string log = source_path("datasets/ur10e_friction.csv");
  const std::string fy = (dir / "f.yaml").string();
  REQUIRE(run_ident("friction --robot '" + robot + "' --log '" + log + "' --out '" + fy +
                    "' --drop-invalid-rows")
              .code == 0);
  const auto other =
      run_ident("validate --robot '" + robot + "' --friction '" + fy + "' --log '" + log + "'");
  CHECK(other.code == 0);
  CHECK_THAT(other.err, Contains("fitted on logs read with --drop-invalid-rows; this call reads "
                                 "them with the defaults"));
  const auto same = run_ident("validate --robot '" + robot + "' --friction '" + fy + "' --log '" +
                              log + "' --drop-invalid-rows");
  CHECK(same.code == 0);
  CHECK(same.err.find("warning") == std::string::npos);
}
