// detector.yaml: the writer's exact text, write -> read -> write identity (paths that need quotes
// included), and the strict reader's messages (file:line:column, key, allowed keys, duplicates,
// sizes).

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include "../support/paths.hpp"
#include "ident/core/error.hpp"
#include "ident/runtime/detector_config.hpp"

using namespace ident;
using namespace ident::runtime;
using Eigen::VectorXd;

namespace {

VectorXd v2(double a, double b) {
  VectorXd v(2);
  v << a, b;
  return v;
}

DetectorFile sample() {
  DetectorFile f;
  f.config.observer_gain = v2(25, 12.5);
  f.config.thresholds.rest = v2(6.6000000000000005, 3);
  f.config.thresholds.moving = v2(1.08, 0.1);
  f.config.thresholds.slope = v2(0, 0.25);
  f.config.max_step = 0.05;
  f.quiet_time = 0.2;
  f.calibration_logs = {"datasets/ur10e_friction.csv", "my logs/run 1.csv", "a: b.csv", "#c.csv",
                        "true"};
  f.margin = 1.5;
  f.max_rest = v2(2.509319983871757, 1e-7);
  f.max_moving = v2(3.0175476490063993, 1e22);
  return f;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const auto dir = test::scratch_dir("detector_config");
  const std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

/// The reader's message for `text` as a 2-joint detector.yaml named d.yaml (path shown relative).
std::string error_of(const std::string& text) {
  const std::string path = write_temp("d.yaml", text);
  try {
    (void)read_detector_yaml(path, 2);
  } catch (const InputError& e) {
    const std::string msg = e.what();
    return msg.compare(0, path.size(), path) == 0 ? "d.yaml" + msg.substr(path.size()) : msg;
  }
  return "no error";
}

std::string replace(std::string s, const std::string& a, const std::string& b) {
  const auto p = s.find(a);
  REQUIRE(p != std::string::npos);
  return s.replace(p, a.size(), b);
}

}  // namespace

TEST_CASE("detector.yaml: exact text, and write -> read -> write is the identity",
          "[runtime][yaml]") {
  const std::string text = format_detector_yaml(sample());
  CHECK(text ==
        "format: ident-detector/1\n"
        "mode: motor_torque\n"
        "observer_gain: [25, 12.5]\n"
        "thresholds:\n"
        "  rest: [6.6000000000000005, 3]\n"
        "  moving: [1.08, 0.1]\n"
        "  slope: [0, 0.25]\n"
        "max_step: 0.05\n"
        "quiet_time: 0.2\n"
        "calibration:\n"
        "  logs: [datasets/ur10e_friction.csv, \"my logs/run 1.csv\", \"a: b.csv\", \"#c.csv\", "
        "\"true\"]\n"
        "  margin: 1.5\n"
        "  max_rest: [2.509319983871757, 1e-07]\n"
        "  max_moving: [3.0175476490063993, 1e+22]\n");
  const std::string path = write_temp("detector.yaml", "");
  write_detector_yaml(path, sample());
  const DetectorFile back = read_detector_yaml(path, 2);
  CHECK(back.calibration_logs ==
        sample().calibration_logs);  // the quoted paths read back as written
  CHECK(back.config.thresholds.rest ==
        sample().config.thresholds.rest);  // exactly: shortest round trip
  CHECK(back.max_moving == sample().max_moving);
  CHECK(back.margin == 1.5);
  CHECK(back.config.mode == DetectorMode::kMotorTorque);
  CHECK(format_detector_yaml(back) == text);

  // Without calibration, joint-torque mode, one gain for all joints (DetectorConfig's default).
  DetectorFile plain = sample();
  plain.calibration_logs.clear();
  plain.config.mode = DetectorMode::kJointTorque;
  plain.config.observer_gain = VectorXd::Constant(1, 25.0);
  const std::string p2 = write_temp("plain.yaml", format_detector_yaml(plain));
  const DetectorFile b2 = read_detector_yaml(p2, 2);
  CHECK(b2.config.mode == DetectorMode::kJointTorque);
  CHECK(b2.config.observer_gain.size() == 1);
  CHECK(b2.calibration_logs.empty());
  CHECK(format_detector_yaml(b2) == format_detector_yaml(plain));
  CHECK(format_detector_yaml(plain).find("calibration") == std::string::npos);

  // rest_settle: written only when set, read back exactly; absent: DetectorConfig's default.
  CHECK(text.find("rest_settle") == std::string::npos);
  CHECK(back.config.rest_settle == DetectorConfig{}.rest_settle);
  DetectorFile settle = sample();
  settle.config.rest_settle = 0.08;
  const std::string t3 = format_detector_yaml(settle);
  CHECK(t3.find("  slope: [0, 0.25]\n  rest_settle: 0.08\n") != std::string::npos);
  CHECK(read_detector_yaml(write_temp("settle.yaml", t3), 2).config.rest_settle == 0.08);
  CHECK(error_of(replace(t3, "rest_settle: 0.08", "rest_settle: -1")) ==
        "d.yaml:8:16: key 'thresholds.rest_settle': must be non-negative (s; omit it for 3/K)");
}

TEST_CASE("detector.yaml: the plausibility keys round-trip, without them the defaults hold",
          "[runtime][yaml]") {
  // An old file (no plausibility block) reads with DetectorConfig's defaults and writes none.
  const DetectorFile old =
      read_detector_yaml(write_temp("old.yaml", format_detector_yaml(sample())), 2);
  const DetectorConfig defaults;
  CHECK(old.config.velocity_limit.size() == 0);
  CHECK(old.config.velocity_margin == defaults.velocity_margin);
  CHECK(old.config.position_slack == defaults.position_slack);
  CHECK(old.config.drive_limit.size() == 0);
  CHECK(format_detector_yaml(old).find("plausibility") == std::string::npos);
  DetectorFile f = sample();
  f.config.velocity_limit = v2(2.0943951023931953, 3.141592653589793);
  f.config.velocity_margin = 0.0;
  f.config.position_slack = 0.01;
  f.config.drive_limit = v2(330, 54);
  const std::string text = format_detector_yaml(f);
  CHECK(text.find("plausibility:\n  velocity_limit: [2.0943951023931953, 3.141592653589793]\n"
                  "  velocity_margin: 0\n  position_slack: 0.01\n  drive_limit: [330, 54]\n") !=
        std::string::npos);
  const DetectorFile back = read_detector_yaml(write_temp("plaus.yaml", text), 2);
  CHECK(back.config.velocity_limit == f.config.velocity_limit);
  CHECK(back.config.velocity_margin == 0.0);
  CHECK(back.config.position_slack == 0.01);
  CHECK(back.config.drive_limit == f.config.drive_limit);
  CHECK(format_detector_yaml(back) == text);
}

TEST_CASE("detector.yaml reader is strict and says where", "[runtime][yaml]") {
  const std::string good = format_detector_yaml(sample());
  CHECK(error_of(good) == "no error");
  CHECK(error_of(replace(good, "max_step:", "max_stepp:")) ==
        "d.yaml:8:1: key 'max_stepp': unknown key (allowed: format, mode, observer_gain, "
        "discretization, thresholds, max_step, "
        "quiet_time, plausibility, calibration)");
  CHECK(
      error_of(replace(good, "  slope:", "  slop:")) ==
      "d.yaml:7:3: key 'thresholds.slop': unknown key (allowed: rest, moving, slope, rest_settle)");
  CHECK(error_of(replace(good, "  margin:", "  margins:")) ==
        "d.yaml:12:3: key 'calibration.margins': unknown key (allowed: logs, margin, max_rest, "
        "max_moving)");
  // Duplicate keys: yaml-cpp keeps both; the reader refuses the second.
  CHECK(error_of(good + "quiet_time: 0.5\n") == "d.yaml:15:1: key 'quiet_time': duplicate key");
  CHECK(error_of(replace(good, "  slope: [0, 0.25]\n", "  slope: [0, 0.25]\n  rest: [1, 1]\n")) ==
        "d.yaml:8:3: key 'thresholds.rest': duplicate key");
  CHECK(error_of(replace(good, "rest: [6.6000000000000005, 3]", "rest: [6.6, 3, 3]")) ==
        "d.yaml:5:9: key 'thresholds.rest': expected a list of 2 numbers (one per joint), got 3");
  CHECK(error_of(replace(good, "observer_gain: [25, 12.5]", "observer_gain: 25")) ==
        "d.yaml:3:16: key 'observer_gain': expected a list of 2 numbers (one per joint)");
  CHECK(error_of(replace(good, "moving: [1.08, 0.1]", "moving: [1.08, 0]")) ==
        "d.yaml:6:18: key 'thresholds.moving[1]': must be positive");
  CHECK(error_of(replace(good, "slope: [0, 0.25]", "slope: [0, -0.25]")) ==
        "d.yaml:7:14: key 'thresholds.slope[1]': must be non-negative");
  CHECK(error_of(replace(good, "rest: [6.6000000000000005, 3]", "rest: [.nan, 3]")) ==
        "d.yaml:5:10: key 'thresholds.rest[0]': must be finite");
  CHECK(error_of(replace(good, "max_step: 0.05", "max_step: 50ms")) ==
        "d.yaml:8:11: key 'max_step': expected a number, got '50ms'");
  CHECK(error_of(replace(good, "mode: motor_torque", "mode: motor-torque")) ==
        "d.yaml:2:7: key 'mode': expected one of motor_torque, joint_torque, got 'motor-torque'");
  CHECK(error_of(replace(good, "ident-detector/1", "ident-detector/2")) ==
        "d.yaml:1:9: key 'format': expected 'ident-detector/1', got 'ident-detector/2'");
  CHECK(error_of("format: ident-detector/1\n") == "d.yaml:1:1: key 'thresholds': missing");
  CHECK(error_of("") == "d.yaml:1:1: expected a mapping (format: ident-detector/1)");
  CHECK(error_of("format: [\n").rfind("d.yaml:2:1: YAML syntax error", 0) == 0);
  CHECK(error_of(replace(good, "  logs: [", "  logs: {a: [")).rfind("d.yaml:", 0) == 0);
  CHECK(error_of(replace(good, "max_step: 0.05", "max_step: 0")) ==
        "d.yaml:8:11: key 'max_step': must be positive (s)");
  const std::string pl = replace(good, "quiet_time: 0.2\n", "quiet_time: 0.2\nplausibility:\n");
  CHECK(error_of(replace(pl, "plausibility:\n", "plausibility:\n  position_slack: -1\n")) ==
        "d.yaml:11:19: key 'plausibility.position_slack': must be non-negative (rad)");
  CHECK(error_of(replace(pl, "plausibility:\n", "plausibility:\n  drive_limit: [1]\n")) ==
        "d.yaml:11:16: key 'plausibility.drive_limit': expected a list of 2 numbers (one per "
        "joint), got 1");
  const std::string missing = (test::scratch_dir("detector_config") / "none.yaml").string();
  CHECK_THROWS_WITH(read_detector_yaml(missing, 2), missing + ": no such file");
}
