// `ident dynamics` end to end on a shipped dataset; R2 is accepted by `ident friction`.

#include <catch2/catch.hpp>

#include <filesystem>

#include "../cli/run.hpp"
#include "../support/paths.hpp"

using ident::test::run_ident;
using ident::test::source_path;

TEST_CASE("ident dynamics on datasets/ur10e_friction.csv", "[dynamics][cli]") {
  const auto dir = ident::test::scratch_dir("dynamics-cli");
  const std::string out = (dir / "R2.robot.yaml").string();
  const auto r =
      run_ident("dynamics --robot " + source_path("models/ur10e/robot.yaml") + " --log " +
                source_path("datasets/ur10e_friction.csv") + " --torque-timing held --out " + out +
                " --validate " + source_path("datasets/ur10e_friction.csv") + " --metrics " +
                (dir / "m.yaml").string() + " --report " + (dir / "r.html").string());
  INFO(r.out << r.err);
  REQUIRE(r.code == 0);
  CHECK(std::filesystem::exists(dir / "R2.urdf"));
  CHECK(std::filesystem::exists(dir / "R2.base_parameters.yaml"));
  CHECK(std::filesystem::exists(dir / "m.yaml"));
  const std::string html = ident::test::read_all((dir / "r.html").string());
  CHECK(html.find("Links: URDF and corrected") != std::string::npos);
  CHECK(html.find("Held out") != std::string::npos);
  // One torque-over-time plot per joint of the held-out log.
  std::size_t plots = 0;
  for (std::size_t at = html.find("<svg"); at != std::string::npos; at = html.find("<svg", at + 1))
    ++plots;
  CHECK(plots == 6);
  CHECK(r.out.find("held-out prediction") != std::string::npos);
  const auto f =
      run_ident("friction --robot " + out + " --log " + source_path("datasets/ur10e_friction.csv") +
                " --torque-timing held --out " + (dir / "friction.yaml").string());
  INFO(f.out << f.err);
  CHECK(f.code == 0);
}

TEST_CASE("ident dynamics: bad input is one line, no output", "[dynamics][cli]") {
  const auto dir = ident::test::scratch_dir("dynamics-cli-bad");
  const std::string base = "dynamics --robot " + source_path("models/ur10e/robot.yaml") +
                           " --log " + source_path("datasets/ur10e_friction.csv") + " --out " +
                           (dir / "R2.robot.yaml").string();
  const auto a = run_ident(base + " --prior-weight -1");
  CHECK(a.code == 1);
  CHECK(a.err.find("--prior-weight") != std::string::npos);
  const auto b = run_ident(base + " --payload-log " + source_path("datasets/ur10e_payload.csv"));
  CHECK(b.code == 2);
  CHECK(b.err.find("--payload-mass") != std::string::npos);
  const auto c = run_ident(base + " --slip-speed 0.1,0.2");
  CHECK(c.code == 1);
  CHECK(c.err.find("expected 1 or 6") != std::string::npos);
  CHECK(!std::filesystem::exists(dir / "R2.robot.yaml"));
  CHECK(!std::filesystem::exists(dir / "R2.urdf"));
}
