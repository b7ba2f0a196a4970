// `ident payload` end to end through run_payload (apps/ident/payload.cpp, without CLI11): the
// shipped UR10e payload dataset, the --poses helper, determinism, and errors.
//
// The shipped datasets/ur10e_friction.csv and ur10e_payload.csv were simulated with different
// seeds, and the simulator draws each run's friction from its seed: their friction truths differ
// (viscous b3 by up to 60 %). So friction fitted on the friction log is NOT the payload log's
// friction. The test runs both: with the payload log's own friction (from its truth.yaml, what a
// user with the same robot would have), and with the friction log's fit (documents the mismatch).

#include <catch2/catch.hpp>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "../support/paths.hpp"
#include "commands.hpp"
#include "ident/core/error.hpp"
#include "ident/fit/friction_fit.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/observe/friction_yaml.hpp"
#include "ident/payload/payload_yaml.hpp"
#include "payload_options.hpp"

using namespace ident;

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// friction.yaml fitted on the shipped friction log; with `truth_of`, its parameters replaced by
/// the `friction:` block of that truth.yaml (same keys).
std::string friction_yaml(const std::filesystem::path& dir, const std::string& truth_of) {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  LogOptions lo;
  lo.n_joints = 6;
  lo.current_gain = model.current_gains();
  const Log log = read_log(test::source_path("datasets/ur10e_friction.csv"), lo);
  FrictionFitOptions fo;
  fo.model = FrictionModelType::kOdd;
  FrictionFile f = fit_friction(model, {log}, fo).file;
  f.robot = "models/ur10e/robot.yaml";
  std::string name = "friction_fitted.yaml";
  if (!truth_of.empty()) {
    const YAML::Node truth = YAML::LoadFile(test::source_path(truth_of));
    for (std::size_t j = 0; j < f.joints.size(); ++j) {
      const YAML::Node t = truth["friction"]["joints"][j];
      FrictionSide& s = f.joints[j].params.positive;
      s.coulomb = t["coulomb"].as<double>();
      s.static_friction = t["static"].as<double>();
      for (std::size_t i = 0; i < 3; ++i) s.viscous[i] = t["viscous"][i].as<double>();
      f.joints[j].params.negative = s;
    }
    name = "friction_truth.yaml";
  }
  const std::string path = (dir / name).string();
  write_friction_yaml(path, f);
  return path;
}

app::PayloadOptions options(const std::string& friction, const std::string& out) {
  app::PayloadOptions o;
  o.robot = test::source_path("models/ur10e/robot.yaml");
  o.friction = friction;
  o.logs = {test::source_path("datasets/ur10e_payload.csv")};
  o.out = out;
  return o;
}

}  // namespace

TEST_CASE(
    "ident payload on the shipped UR10e payload dataset (2.5 kg at (0.01, -0.02, 0.08) m, 100 Hz)",
    "[payload][app]") {
  const auto dir = test::scratch_dir("payload_app");
  const std::string out = (dir / "payload.yaml").string();
  const Eigen::Vector3d com(0.01, -0.02, 0.08);

  const std::string f_truth = friction_yaml(dir, "datasets/ur10e_payload.truth.yaml");
  REQUIRE(app::run_payload(options(f_truth, out)) == 0);
  const PayloadFile p = read_payload_yaml(out);
  std::printf(
      "[payload-app] shipped dataset, its own friction: dynamic mass %.4f, com (%.4f, %.4f, %.4f); "
      "static mass %.4f, com (%.4f, %.4f, %.4f)\n",
      p.value.mass, p.value.com.x(), p.value.com.y(), p.value.com.z(), p.cross_check->value.mass,
      p.cross_check->value.com.x(), p.cross_check->value.com.y(), p.cross_check->value.com.z());
  CHECK(p.frame == "flange");
  CHECK(p.fit.method == PayloadMethod::kDynamic);
  CHECK(p.fit.identifiable);
  CHECK(std::abs(p.value.mass / 2.5 - 1.0) < 0.01);
  CHECK(1000.0 * (p.value.com - com).norm() < 2.0);
  REQUIRE(p.cross_check);
  CHECK(p.cross_check->fit.method == PayloadMethod::kStatic);
  CHECK(std::abs(p.cross_check->value.mass / 2.5 - 1.0) < 0.01);
  CHECK(1000.0 * (p.cross_check->value.com - com).norm() < 2.0);
  CHECK(p.has_physical);
  CHECK(p.physical_consistent);
  CHECK(p.logs.size() == 1);
  // Deterministic: the same run writes the same bytes.
  const std::string first = read_text(out);
  REQUIRE(app::run_payload(options(f_truth, out)) == 0);
  CHECK(read_text(out) == first);

  // With the shipped friction log's fit (a different friction truth, see the file comment).
  const std::string f_fit = friction_yaml(dir, "");
  const std::string out2 = (dir / "payload2.yaml").string();
  app::PayloadOptions o2 = options(f_fit, out2);
  o2.method = "dynamic";
  REQUIRE(app::run_payload(o2) == 0);
  const PayloadFile q = read_payload_yaml(out2);
  std::printf(
      "[payload-app] shipped dataset, friction fitted on ur10e_friction.csv (other friction "
      "truth): mass %.4f (%+.1f %%), com error %.1f mm\n",
      q.value.mass, 100.0 * (q.value.mass / 2.5 - 1.0), 1000.0 * (q.value.com - com).norm());
  CHECK_FALSE(q.cross_check);
  CHECK(std::abs(q.value.mass / 2.5 - 1.0) < 0.1);
}

TEST_CASE("ident payload --poses prints and writes D-optimal poses", "[payload][app]") {
  const auto dir = test::scratch_dir("payload_poses");
  app::PayloadOptions o;
  o.robot = test::source_path("models/panda/robot.yaml");
  o.poses = 8;
  o.candidates = 500;
  o.poses_out = (dir / "poses.csv").string();
  REQUIRE(app::run_payload(o) == 0);
  std::istringstream csv(read_text(o.poses_out));
  std::string line;
  int comments = 0, rows = 0;
  std::string header;
  while (std::getline(csv, line)) {
    if (line.rfind("#", 0) == 0)
      ++comments;
    else if (header.empty())
      header = line;
    else
      ++rows;
  }
  CHECK(comments == 2);
  CHECK(header == "pose,q1,q2,q3,q4,q5,q6,q7");
  CHECK(rows == 8);
}

TEST_CASE("ident payload: usage and input errors", "[payload][app]") {
  const auto dir = test::scratch_dir("payload_errors");
  const std::string f = friction_yaml(dir, "datasets/ur10e_payload.truth.yaml");
  app::PayloadOptions o = options(f, (dir / "p.yaml").string());
  o.friction.clear();
  CHECK_THROWS_AS(app::run_payload(o), app::UsageError);
  o = options(f, "");
  CHECK_THROWS_AS(app::run_payload(o), app::UsageError);
  o = options(f, (dir / "p.yaml").string());
  o.method = "fast";
  CHECK_THROWS_WITH(app::run_payload(o), "--method 'fast': expected static, dynamic or both");
  o = options(f, (dir / "p.yaml").string());
  o.gain = {25.0, 25.0};
  CHECK_THROWS_WITH(app::run_payload(o), "--gain: expected 1 or 6 values (one per joint), got 2");
  // Never over an input.
  const std::string before = read_text(f);
  o = options(f, f);
  CHECK_THROWS_AS(app::run_payload(o), InputError);
  CHECK(read_text(f) == before);
  // A bad friction file is named with line and column.
  const std::string bad = (dir / "bad.yaml").string();
  std::ofstream(bad) << before.substr(0, before.find("joints:")) << "colour: red\n"
                     << before.substr(before.find("joints:"));
  o = options(bad, (dir / "p.yaml").string());
  CHECK_THROWS_WITH(app::run_payload(o),
                    Catch::Contains("bad.yaml:") && Catch::Contains("key 'colour': unknown key"));
}
