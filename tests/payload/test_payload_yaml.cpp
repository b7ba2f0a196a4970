// payload.yaml: deterministic writer, byte-identical round trip, strict reader with located
// errors, atomic write that never overwrites an input.

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <limits>

#include "../support/paths.hpp"
#include "ident/core/error.hpp"
#include "ident/payload/payload_yaml.hpp"

using namespace ident;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

PayloadFile full_file() {
  PayloadFile f;
  f.frame = "flange";
  f.value.mass = 2.0130000000000001;
  f.value.com = Eigen::Vector3d(0.001, -0.002, kNaN);
  f.has_inertia = true;
  f.value.inertia << 0.006, 0.0061, 0.004, -0.0, 1e-22, kNaN;
  f.standard_error.mass = 0.004;
  f.standard_error.com = Eigen::Vector3d(1e-4, 2e-4, kNaN);
  f.standard_error.inertia << 1e-4, 1e-4, 1e-4, 2e-5, 2e-5, kNaN;
  f.fit.method = PayloadMethod::kDynamic;
  f.fit.samples = 41250;
  f.fit.rms = 0.0612;
  f.fit.solver = FitMethod::kHuber;
  f.fit.condition = 7.93;
  f.fit.rank = 8;
  f.fit.r2 = 0.93;
  f.fit.identifiable = false;
  f.robot = "models/ur10e/robot.yaml";
  f.friction = "my friction: v2.yaml";
  f.logs = {"a.csv", "dir with space/b.csv"};
  f.not_identifiable["com.z"] =
      "not identifiable from these poses: gravity pointed along (0, 0, -1)";
  f.not_identifiable["inertia.yz"] = "the flange did not rotate \"fast\" enough";
  f.has_physical = true;
  f.physical_consistent = false;
  f.physical_checked = {"mass", "com"};
  f.physical_violations = {
      "centre of mass 0.6 m from the tip frame's origin, beyond the plausible radius 0.5 m"};
  PayloadCrossCheck c;
  c.value.mass = 2.02;
  c.value.com = Eigen::Vector3d(0.0011, -0.0019, kNaN);
  c.standard_error.mass = 0.005;
  c.standard_error.com = Eigen::Vector3d(1e-4, 1e-4, kNaN);
  c.fit.method = PayloadMethod::kStatic;
  c.fit.samples = 30000;
  c.fit.rms = 0.07;
  c.fit.solver = FitMethod::kLeastSquares;
  c.fit.condition = 8.1;
  c.fit.rank = 3;
  c.fit.r2 = 0.9;
  c.fit.identifiable = false;
  f.cross_check = c;
  return f;
}

std::string expect_error(const std::string& text) {
  try {
    (void)parse_payload_yaml(text, "p.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  FAIL("no error for:\n" << text);
  return "";
}

const std::string kMinimal =
    "format: ident-payload/1\nframe: flange\nmass: 2.5\ncom: [0.01, -0.02, 0.08]\n";

}  // namespace

TEST_CASE("payload.yaml round trip is byte-identical", "[payload][yaml]") {
  const PayloadFile f = full_file();
  const std::string a = format_payload_yaml(f);
  CHECK(a == format_payload_yaml(f));  // deterministic
  const PayloadFile g = parse_payload_yaml(a, "a.yaml");
  const std::string b = format_payload_yaml(g);
  CHECK(a == b);
  CHECK(g.value.mass == f.value.mass);
  CHECK(std::isnan(g.value.com.z()));
  CHECK(g.value.inertia[4] == 1e-22);
  CHECK(g.fit.solver == FitMethod::kHuber);
  CHECK(g.friction == "my friction: v2.yaml");
  CHECK(g.logs[1] == "dir with space/b.csv");
  CHECK(g.not_identifiable.at("inertia.yz") == "the flange did not rotate \"fast\" enough");
  CHECK_FALSE(g.physical_consistent);
  REQUIRE(g.cross_check);
  CHECK(g.cross_check->fit.method == PayloadMethod::kStatic);
  CHECK(std::isnan(g.cross_check->value.com.z()));
  // The docs/formats.md keys come first, in its order.
  CHECK(a.rfind("format: ident-payload/1\nframe: flange\nmass: 2.013\ncom: [0.001, -0.002, "
                "null]\ninertia: ",
                0) == 0);
}

TEST_CASE("payload.yaml: a minimal hand-written file reads and writes back", "[payload][yaml]") {
  const PayloadFile f = parse_payload_yaml(kMinimal, "m.yaml");
  CHECK(f.frame == "flange");
  CHECK(f.value.mass == 2.5);
  CHECK(f.value.com.isApprox(Eigen::Vector3d(0.01, -0.02, 0.08)));
  CHECK_FALSE(f.has_inertia);
  CHECK_FALSE(f.has_stderr);
  CHECK_FALSE(f.has_fit);
  CHECK(format_payload_yaml(f) == kMinimal);
  // fit with only the keys docs/formats.md lists first.
  const std::string with_fit = kMinimal + "fit: {method: static, samples: 12, rms: 0.5}\n";
  const PayloadFile g = parse_payload_yaml(with_fit, "m.yaml");
  CHECK_FALSE(g.fit.has_extensions);
  CHECK(format_payload_yaml(g) == with_fit);
}

TEST_CASE("payload.yaml reader is strict and says where", "[payload][yaml]") {
  CHECK(expect_error(kMinimal + "masss: 3\n") ==
        "p.yaml:5:1: key 'masss': unknown key (allowed: format, frame, mass, com, inertia, stderr, "
        "fit, "
        "robot, friction, logs, not_identifiable, physical, cross_check)");
  CHECK(expect_error(kMinimal + "stderr: {mass: 0.1, comm: [0, 0, 0]}\n")
            .find("p.yaml:5:21: key 'stderr.comm': unknown key") == 0);
  CHECK(expect_error("format: ident-payload/1\nframe: flange\nmass: 2.5\ncom: [0.01, -0.02]\n") ==
        "p.yaml:4:6: key 'com': expected a list of 3 numbers [x, y, z] (m, tip frame), got 2");
  CHECK(expect_error("format: ident-payload/1\nframe: flange\nmass: heavy\ncom: [0, 0, 0]\n") ==
        "p.yaml:3:7: key 'mass': expected a number, got 'heavy'");
  CHECK(expect_error("format: ident-payload/1\nframe: flange\ncom: [0, 0, 0]\n")
            .find("key 'mass': missing") != std::string::npos);
  CHECK(expect_error("format: ident-payload/2\nframe: flange\nmass: 1\ncom: [0, 0, 0]\n") ==
        "p.yaml:1:9: key 'format': expected 'ident-payload/1', got 'ident-payload/2'");
  CHECK(expect_error("format: ident-payload/1\nframe: flange\nmass: 1\ncom: [0, 0, null]\n") ==
        "p.yaml:4:13: key 'com.z': null (not identifiable) needs a reason in not_identifiable");
  CHECK(expect_error("format: ident-payload/1\nframe: flange\nmass: .inf\ncom: [0, 0, 0]\n")
            .find("p.yaml:3:7: key 'mass': must be finite") == 0);
  CHECK(expect_error(kMinimal + "not_identifiable: {com.w: x}\n")
            .find("p.yaml:5:20: key 'not_identifiable.com.w': unknown key") == 0);
  CHECK(expect_error(kMinimal + "not_identifiable: {inertia.xx: x}\n") ==
        "p.yaml:5:20: key 'not_identifiable.inertia.xx': the file has no inertia");
  CHECK(expect_error(kMinimal + "fit: {method: dynamic, samples: 1, rms: 0, rank: 4}\n") ==
        "p.yaml:5:6: key 'fit': give all of solver, condition, rank, r2, identifiable, or none of "
        "them");
  CHECK(expect_error(kMinimal + "fit: {method: fast, samples: 1, rms: 0}\n") ==
        "p.yaml:5:15: key 'fit.method': expected static or dynamic, got 'fast'");
  CHECK(expect_error(kMinimal + "fit: {method: static, samples: -3, rms: 0}\n") ==
        "p.yaml:5:32: key 'fit.samples': expected a non-negative integer, got -3");
  CHECK(expect_error(kMinimal +
                     "physical: {consistent: true, checked: [mass], violations: [\"m < 0\"]}\n") ==
        "p.yaml:5:11: key 'physical': consistent: true, but violations are listed");
  CHECK(expect_error(kMinimal + "mass: 3\n").find("p.yaml:5:1: key 'mass': duplicate key") !=
        std::string::npos);
  CHECK(
      expect_error(
          kMinimal +
          "cross_check: {mass: 1, com: [0, 0, 0], fit: {method: static, samples: 1, rms: 0}}\n") ==
      "p.yaml:5:14: key 'cross_check.stderr': missing");
  CHECK(expect_error("format: ident-payload/1\nframe: [a\n").find("p.yaml:") == 0);
}

TEST_CASE("payload.yaml is written atomically and never over an input", "[payload][yaml]") {
  const auto dir = test::scratch_dir("payload_yaml");
  const std::string out = (dir / "payload.yaml").string();
  const std::string input = (dir / "log.csv").string();
  std::ofstream(input) << "t,q1\n0,0\n";
  write_payload_yaml(out, full_file(), {input});
  const PayloadFile back = read_payload_yaml(out);
  CHECK(format_payload_yaml(back) == format_payload_yaml(full_file()));
  CHECK_THROWS_AS(write_payload_yaml(input, full_file(), {input}), InputError);
  std::ifstream in(input);
  std::string first;
  std::getline(in, first);
  CHECK(first == "t,q1");  // untouched
  CHECK_THROWS_WITH(read_payload_yaml((dir / "missing.yaml").string()),
                    Catch::Contains("missing.yaml: no such file"));
}
