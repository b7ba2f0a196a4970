// Same inputs -> byte-identical outputs, end to end through the `ident` binary: every file each
// subcommand writes (friction.yaml, metrics.yaml, report.html, events.csv, detector.yaml, the
// detection report, payload.yaml, poses.csv, a simulated log and its truth). Each command runs
// twice with the same command line (the command line is part of the provenance in the reports and
// the simulated log's header, so the paths must be the same too); the first run's files are moved
// aside in between. The library-level tests (tests/fit/test_friction_yaml.cpp,
// tests/report/test_report.cpp, tests/payload/test_payload_yaml.cpp, tests/sim/test_sim.cpp)
// check the formatters; this one checks that nothing in the binary (time, pid, thread timing,
// unordered iteration) reaches a file.

#include <catch2/catch.hpp>

#include <filesystem>
#include <map>

#include "run.hpp"

using namespace ident::test;
namespace fs = std::filesystem;

namespace {

std::map<std::string, std::string> files_in(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file()) m[e.path().filename().string()] = read_all(e.path().string());
  }
  return m;
}

// Runs `args` twice with outputs in `dir` (empty before each run), checks exit 0 both times and
// that the same files with the same bytes appear; returns the file names.
std::vector<std::string> twice(const fs::path& dir, const std::string& args) {
  std::map<std::string, std::string> first;
  for (int run = 0; run < 2; ++run) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    const RunResult r = run_ident(args);
    INFO("ident " << args << "\nstderr: " << r.err);
    REQUIRE(r.code == 0);
    if (run == 0) {
      first = files_in(dir);
    } else {
      const auto second = files_in(dir);
      REQUIRE(second.size() == first.size());
      for (const auto& [name, bytes] : first) {
        INFO(name);
        REQUIRE(second.count(name) == 1);
        CHECK(second.at(name).size() == bytes.size());
        CHECK(second.at(name) == bytes);
      }
    }
  }
  std::vector<std::string> names;
  for (const auto& [name, bytes] : first) {
    CHECK(!bytes.empty());
    names.push_back(name);
  }
  return names;
}

std::string q(const std::string& p) { return "'" + p + "'"; }
std::string q(const fs::path& p) { return q(p.string()); }

}  // namespace

TEST_CASE("every ident subcommand writes byte-identical files from the same inputs",
          "[cli][determinism]") {
  const fs::path root = scratch_dir("cli_determinism");
  const std::string robot = q(source_path("models/ur10e/robot.yaml"));
  const std::string friction_log = q(source_path("datasets/ur10e_friction.csv"));

  // A fitted friction.yaml outside the output folders, as the input of the later commands.
  const fs::path inputs = root / "inputs";
  fs::create_directories(inputs);
  REQUIRE(run_ident("friction --robot " + robot + " --log " + friction_log + " --out " +
                    q(inputs / "friction.yaml"))
              .code == 0);
  const std::string fr = q(inputs / "friction.yaml");

  SECTION("friction: friction.yaml, metrics.yaml, report.html") {
    const fs::path d = root / "friction";
    const auto names = twice(d, "friction --robot " + robot + " --log " + friction_log +
                                    " --validate " + q(source_path("datasets/ur10e_payload.csv")) +
                                    " --out " + q(d / "friction.yaml") + " --metrics " +
                                    q(d / "metrics.yaml") + " --report " + q(d / "report.html"));
    CHECK(names == std::vector<std::string>{"friction.yaml", "metrics.yaml", "report.html"});
  }
  SECTION("validate: metrics.yaml, report.html") {
    const fs::path d = root / "validate";
    const auto names =
        twice(d, "validate --robot " + robot + " --friction " + fr + " --log " + friction_log +
                     " --metrics " + q(d / "metrics.yaml") + " --report " + q(d / "report.html"));
    CHECK(names == std::vector<std::string>{"metrics.yaml", "report.html"});
  }
  SECTION("detect: events.csv, detector.yaml, report.html") {
    const fs::path d = root / "detect";
    const auto names = twice(d, "detect --robot " + robot + " --friction " + fr + " --log " +
                                    q(source_path("datasets/ur10e_collision.csv")) +
                                    " --threshold auto --calibration-log " + friction_log +
                                    " --write-detector " + q(d / "detector.yaml") + " --report " +
                                    q(d / "report.html") + " --out " + q(d / "events.csv"));
    CHECK(names == std::vector<std::string>{"detector.yaml", "events.csv", "report.html"});
  }
  SECTION("payload: payload.yaml; --poses: poses.csv") {
    const fs::path d = root / "payload";
    auto names = twice(d, "payload --robot " + robot + " --friction " + fr + " --log " +
                              q(source_path("datasets/ur10e_payload.csv")) +
                              " --method both --out " + q(d / "payload.yaml"));
    CHECK(names == std::vector<std::string>{"payload.yaml"});
    names = twice(d, "payload --robot " + robot + " --friction " + fr + " --poses 12 --poses-out " +
                         q(d / "poses.csv"));
    CHECK(names == std::vector<std::string>{"poses.csv"});
  }
  SECTION("simulate: the log and its truth") {
    const fs::path d = root / "simulate";
    const auto names =
        twice(d, "simulate --robot " + q(source_path("models/planar2/robot.yaml")) +
                     " --duration 2 --seed 7 --excitation collision --out " + q(d / "log.csv"));
    CHECK(names == std::vector<std::string>{"log.csv", "log.truth.yaml"});
  }
}
