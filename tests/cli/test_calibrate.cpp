// `ident calibrate` end to end: one folder with every stage's files, calibration.yaml naming each
// input by its content, a later `ident detect --calibration DIR` that needs nothing else, and a
// folder that appears complete or not at all.

#include <catch2/catch.hpp>
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <fmt/format.h>

#include "run.hpp"

using namespace ident::test;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

/// FNV-1a 64 of a file's bytes, written here from its definition (offset basis and prime), not
/// taken from the library that wrote calibration.yaml.
std::string fnv1a64_hex(const std::string& path) {
  const std::string bytes = read_all(path);
  std::uint64_t h = 14695981039346656037ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return fmt::format("{:016x}", h);
}

/// Hidden `.<name>.partial-*` folders left beside `out`.
int leftovers(const fs::path& out) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    if (e.path().filename().string().rfind("." + out.filename().string() + ".partial", 0) == 0) ++n;
  return n;
}

std::string q(const std::string& s) { return "'" + s + "'"; }

}  // namespace

TEST_CASE("ident calibrate writes one folder that later commands use without retyping",
          "[cli][calibrate]") {
  const fs::path dir = scratch_dir("calibrate-ok");
  const fs::path out = dir / "cal";
  fs::remove_all(out);
  const std::string robot = source_path("models/ur10e/robot.yaml");
  const std::string log = source_path("datasets/ur10e_friction.csv");
  const std::string payload = source_path("datasets/ur10e_payload.csv");
  const std::string held = source_path("datasets/ur10e_collision.csv");
  const auto r =
      run_ident("calibrate --robot " + q(robot) + " --log " + q(log) + " --payload-log " +
                q(payload) + " --validate " + q(held) + " --out " + q(out.string()));
  INFO(r.err);
  REQUIRE(r.code == 0);
  for (const char* f : {"robot.yaml", "robot.urdf", "friction.yaml", "payload.yaml",
                        "detector.yaml", "calibration.yaml", "report.html", "friction.html"})
    CHECK(fs::is_regular_file(out / f));
  CHECK(leftovers(out) == 0);

  const YAML::Node cal = YAML::LoadFile((out / "calibration.yaml").string());
  CHECK(cal["format"].as<std::string>() == "ident-calibration/1");
  CHECK(cal["robot"].as<std::string>() == "robot.yaml");
  REQUIRE(cal["inputs"].size() == 4);
  for (const auto& in : cal["inputs"]) {
    const std::string path = in["path"].as<std::string>();
    CHECK(fs::path(path).is_absolute());
    CHECK(in["fnv1a64"].as<std::string>() == fnv1a64_hex(path));
    CHECK(in["bytes"].as<std::uintmax_t>() == fs::file_size(path));
  }
  // The friction file names the corrected robot beside it, not the folder it was built in.
  CHECK(YAML::LoadFile((out / "friction.yaml").string())["robot"].as<std::string>() ==
        "robot.yaml");
  const std::string page = read_all((out / "report.html").string());
  CHECK_THAT(page, Contains("href=\"friction.html\""));
  CHECK_THAT(page, Contains("<pre>friction model"));
  // Read top to bottom: the stages in the order they ran, each after the one it builds on.
  const std::size_t at_dyn = page.find("<h2>dynamics</h2>"), at_fr = page.find("<h2>friction</h2>"),
                    at_pl = page.find("<h2>payload</h2>"), at_det = page.find("<h2>detector</h2>");
  CHECK(at_dyn < at_fr);
  CHECK(at_fr < at_pl);
  CHECK(at_pl < at_det);
  CHECK(at_det != std::string::npos);
  if (fs::exists("/usr/bin/chromium")) {
    // The page renders in a browser: its DOM holds every stage, no console error, a non-blank
    // screenshot.
    const fs::path shot = dir / "report.png";
    fs::remove(shot);
    const std::string base =
        "/usr/bin/chromium --headless --no-sandbox --disable-gpu "
        "--no-first-run --disable-background-networking --disable-sync "
        "--enable-logging=stderr --v=0 --user-data-dir='" +
        (dir / "profile").string() + "' --window-size=1200,2000 ";
    const std::string url = " 'file://" + (out / "report.html").string() + "'";
    REQUIRE(std::system((base + "--dump-dom" + url + " >'" + (dir / "dom.out").string() + "' 2>'" +
                         (dir / "dom.err").string() + "'")
                            .c_str()) == 0);
    const std::string dom = read_all((dir / "dom.out").string());
    CHECK_THAT(dom, Contains("<h2>detector</h2>"));
    CHECK_THAT(dom, Contains("href=\"friction.html\""));
    CHECK(read_all((dir / "dom.err").string()).find("ERROR:CONSOLE") == std::string::npos);
    REQUIRE(std::system((base + "--screenshot='" + shot.string() + "'" + url + " >/dev/null 2>&1")
                            .c_str()) == 0);
    REQUIRE(fs::exists(shot));
    CHECK(fs::file_size(shot) > 30000);  // a blank page is a few kB
  }

  // Later commands take the folder instead of the options it records.
  const auto det = run_ident("detect --calibration " + q(out.string()) + " --log " + q(held) +
                             " --out " + q((dir / "events.csv").string()));
  INFO(det.err);
  CHECK(det.code == 0);
  CHECK_THAT(det.out, Contains("collision events"));
  CHECK_THAT(det.err, Contains("payload.yaml not applied"));
  const auto val = run_ident("validate --calibration " + q(out.string()) + " --log " + q(log));
  INFO(val.err);
  CHECK(val.code == 0);
  CHECK_THAT(val.out, Contains("(fit)"));  // the fit log, recorded by absolute path, is known
  const auto none = run_ident("detect --log " + q(held) + " --out " + q((dir / "e2.csv").string()));
  CHECK(none.code == 2);
  CHECK_THAT(none.err, Contains("--calibration"));

  // Unchanged options: a second run into the same folder is refused without --force.
  const auto again = run_ident("calibrate --robot " + q(robot) + " --log " + q(log) + " --out " +
                               q(out.string()) + " --no-dynamics");
  CHECK(again.code == 1);
  CHECK_THAT(again.err, Contains("--force"));
  CHECK(fs::is_regular_file(out / "payload.yaml"));  // the old folder is untouched
  const auto forced = run_ident("calibrate --robot " + q(robot) + " --log " + q(log) + " --out " +
                                q(out.string()) + " --no-dynamics --force");
  INFO(forced.err);
  REQUIRE(forced.code == 0);
  CHECK_FALSE(fs::exists(out / "payload.yaml"));  // replaced as a whole: no stale file stays
  CHECK_FALSE(fs::exists(out / "robot.urdf"));
  CHECK(leftovers(out) == 0);
}

TEST_CASE("ident calibrate leaves nothing behind on failure and replaces only its own folders",
          "[cli][calibrate]") {
  const fs::path dir = scratch_dir("calibrate-fail");
  const std::string robot = source_path("models/ur10e/robot.yaml");
  const fs::path bad = dir / "bad.csv";
  {
    std::ofstream f(bad);
    f << "t,q1\n0,0\n";
  }
  const fs::path out = dir / "cal";
  fs::remove_all(out);
  const auto r = run_ident("calibrate --robot " + q(robot) + " --log " + q(bad.string()) +
                           " --out " + q(out.string()));
  CHECK(r.code == 1);
  CHECK_FALSE(fs::exists(out));
  CHECK(leftovers(out) == 0);

  // A folder that is not a calibration is never replaced, even with --force.
  const fs::path mine = dir / "mine";
  fs::create_directories(mine);
  { std::ofstream(mine / "notes.txt") << "keep me\n"; }
  const auto f = run_ident("calibrate --robot " + q(robot) + " --log " +
                           q(source_path("datasets/ur10e_friction.csv")) + " --out " +
                           q(mine.string()) + " --force --no-dynamics");
  CHECK(f.code == 1);
  CHECK_THAT(f.err, Contains("not a calibration folder"));
  CHECK(read_all((mine / "notes.txt").string()) == "keep me\n");
}
