#include "ident/runtime/detector_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fmt/format.h>

#include "ident/core/atomic_file.hpp"
#include "ident/core/error.hpp"

namespace ident::runtime {
namespace {

std::string list(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += fmt::format("{}{}", i ? ", " : "", v[i]);
  return s + "]";
}

[[noreturn]] void fail(const std::string& path, const YAML::Node& node, const std::string& key, const std::string& what) {
  const YAML::Mark m = node.Mark();
  const std::string msg = key.empty() ? what : fmt::format("key '{}': {}", key, what);
  if (m.line < 0) throw_input_error(path, 0, 0, msg);
  throw_input_error(path, static_cast<std::size_t>(m.line) + 1, static_cast<std::size_t>(m.column) + 1, msg);
}

void check_keys(const std::string& path, const YAML::Node& map, const std::string& prefix, std::initializer_list<const char*> allowed) {
  for (const auto& kv : map) {
    const std::string key = kv.first.Scalar();
    bool ok = false;
    for (const char* a : allowed) ok = ok || key == a;
    if (!ok) fail(path, kv.first, prefix + key, "unknown key");
  }
}

double number(const std::string& path, const YAML::Node& n, const std::string& key) {
  if (!n || !n.IsScalar()) fail(path, n, key, "expected a number");
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) fail(path, n, key, "must be finite");
    return v;
  } catch (const YAML::Exception&) {
    fail(path, n, key, fmt::format("expected a number, got '{}'", n.Scalar()));
  }
}

Eigen::VectorXd vector(const std::string& path, const YAML::Node& n, const std::string& key, int size, bool positive) {
  if (!n || !n.IsSequence()) fail(path, n, key, fmt::format("expected a list of {} numbers", size));
  if (static_cast<int>(n.size()) != size) fail(path, n, key, fmt::format("expected {} values (one per joint), got {}", size, n.size()));
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i) {
    v[i] = number(path, n[static_cast<std::size_t>(i)], fmt::format("{}[{}]", key, i));
    if (positive ? !(v[i] > 0.0) : v[i] < 0.0) fail(path, n[static_cast<std::size_t>(i)], fmt::format("{}[{}]", key, i), positive ? "must be positive" : "must be non-negative");
  }
  return v;
}

}  // namespace

std::string format_detector_yaml(const DetectorFile& file) {
  const DetectorConfig& c = file.config;
  std::string y = "format: ident-detector/1\n";
  y += fmt::format("mode: {}\n", c.mode == DetectorMode::kJointTorque ? "joint_torque" : "motor_torque");
  y += "observer_gain: " + list(c.observer_gain) + "\n";
  y += "thresholds:\n";
  y += "  rest: " + list(c.thresholds.rest) + "\n";
  y += "  moving: " + list(c.thresholds.moving) + "\n";
  y += "  slope: " + list(c.thresholds.slope.size() ? c.thresholds.slope : Eigen::VectorXd::Zero(c.thresholds.moving.size())) + "\n";
  y += fmt::format("max_step: {}\nquiet_time: {}\n", c.max_step, file.quiet_time);
  if (!file.calibration_logs.empty()) {
    y += "calibration:\n  logs: [";
    for (std::size_t i = 0; i < file.calibration_logs.size(); ++i) y += (i ? ", " : "") + YAML::Node(file.calibration_logs[i]).as<std::string>();
    y += "]\n";
    y += fmt::format("  margin: {}\n", file.margin);
    y += "  max_rest: " + list(file.max_rest) + "\n  max_moving: " + list(file.max_moving) + "\n";
  }
  return y;
}

void write_detector_yaml(const std::string& path, const DetectorFile& file, const std::vector<std::string>& inputs) {
  write_file_atomically(path, format_detector_yaml(file), inputs);
}

DetectorFile read_detector_yaml(const std::string& path, int n) {
  if (!std::filesystem::exists(path)) throw_input_error(path, 0, 0, "no such file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::ParserException& e) {
    throw_input_error(path, static_cast<std::size_t>(e.mark.line) + 1, static_cast<std::size_t>(e.mark.column) + 1, "YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) fail(path, root, "", "expected a mapping (format: ident-detector/1)");
  check_keys(path, root, "", {"format", "mode", "observer_gain", "thresholds", "max_step", "quiet_time", "calibration"});
  if (!root["format"] || root["format"].Scalar() != "ident-detector/1") fail(path, root["format"] ? root["format"] : root, "format", "expected 'ident-detector/1'");
  DetectorFile f;
  if (const YAML::Node m = root["mode"]) {
    if (m.Scalar() == "joint_torque") f.config.mode = DetectorMode::kJointTorque;
    else if (m.Scalar() != "motor_torque") fail(path, m, "mode", "expected motor_torque or joint_torque");
  }
  if (const YAML::Node g = root["observer_gain"]) f.config.observer_gain = vector(path, g, "observer_gain", n, true);
  const YAML::Node th = root["thresholds"];
  if (!th || !th.IsMap()) fail(path, th ? th : root, "thresholds", "missing (rest, moving, slope per joint)");
  check_keys(path, th, "thresholds.", {"rest", "moving", "slope"});
  f.config.thresholds.rest = vector(path, th["rest"], "thresholds.rest", n, true);
  f.config.thresholds.moving = vector(path, th["moving"], "thresholds.moving", n, true);
  f.config.thresholds.slope = th["slope"] ? vector(path, th["slope"], "thresholds.slope", n, false) : Eigen::VectorXd::Zero(n);
  if (const YAML::Node s = root["max_step"]) f.config.max_step = number(path, s, "max_step");
  if (const YAML::Node q = root["quiet_time"]) f.quiet_time = number(path, q, "quiet_time");
  if (const YAML::Node c = root["calibration"]) {
    check_keys(path, c, "calibration.", {"logs", "margin", "max_rest", "max_moving"});
    if (c["logs"]) for (const auto& l : c["logs"]) f.calibration_logs.push_back(l.Scalar());
    if (c["margin"]) f.margin = number(path, c["margin"], "calibration.margin");
    if (c["max_rest"]) f.max_rest = vector(path, c["max_rest"], "calibration.max_rest", n, false);
    if (c["max_moving"]) f.max_moving = vector(path, c["max_moving"], "calibration.max_moving", n, false);
  }
  return f;
}

ReplayResult replay(Detector& det, const Log& log, double quiet_time) {
  if (log.n_joints != det.dof()) throw_size_mismatch("replay: log joints", static_cast<std::size_t>(det.dof()), static_cast<std::size_t>(log.n_joints));
  const int n = det.dof();
  const auto N = static_cast<Eigen::Index>(log.n_samples());
  ReplayResult r;
  r.tau_ext = Eigen::MatrixXd::Zero(n, N);
  r.threshold = Eigen::MatrixXd::Zero(n, N);
  r.collision.assign(log.n_samples(), 0);
  r.max_rest = Eigen::VectorXd::Zero(n);
  r.max_moving = Eigen::VectorXd::Zero(n);
  det.reset();
  double last_over = -1e300;
  const Eigen::MatrixXd& dq_des = log.has_dq_des ? log.dq_des : log.dq;
  const Eigen::MatrixXd& drive = det.config().mode == DetectorMode::kJointTorque ? log.tau_j : log.tau;
  for (Eigen::Index k = 0; k < N; ++k) {
    const double t = log.t[static_cast<std::size_t>(k)];
    const DetectorOutput& o = det.update(t, log.q.col(k), log.dq.col(k), drive.col(k), dq_des.col(k));
    if (o.faults != kFaultNone && o.faults != kFaultTimeJump) ++r.faults;
    if (!o.valid) continue;
    r.tau_ext.col(k) = o.tau_ext;
    r.threshold.col(k) = o.threshold;
    for (int j = 0; j < n; ++j) {
      const double a = std::abs(o.tau_ext[j]);
      if (o.at_rest[j]) r.max_rest[j] = std::max(r.max_rest[j], a);
      else r.max_moving[j] = std::max(r.max_moving[j], a);
    }
    if (o.collision) {
      r.collision[static_cast<std::size_t>(k)] = 1;
      const int j = std::max(o.isolated, 1) - 1;
      if (t - last_over > quiet_time) {
        r.events.push_back({t, o.isolated, o.tau_ext[j], o.threshold[j]});
      } else if (!r.events.empty() && o.isolated > r.events.back().joint) {
        // Isolation over the whole event: the highest joint that crosses its threshold before
        // the event goes quiet (the contact torque reaches the distal joints later or weaker).
        r.events.back().joint = o.isolated;
        r.events.back().residual = o.tau_ext[j];
        r.events.back().threshold = o.threshold[j];
      }
      last_over = t;
    }
  }
  return r;
}

Thresholds auto_thresholds(const RobotModel& model, const FrictionSet& friction, DetectorConfig config, const std::vector<Log>& logs,
                           double margin, double floor_fraction, Eigen::VectorXd* max_rest, Eigen::VectorXd* max_moving) {
  const int n = model.dof();
  config.thresholds.rest = Eigen::VectorXd::Constant(n, 1e300);
  config.thresholds.moving = config.thresholds.rest;
  config.thresholds.slope = Eigen::VectorXd::Zero(n);
  Detector det(model, friction, config);
  Eigen::VectorXd mr = Eigen::VectorXd::Zero(n), mm = Eigen::VectorXd::Zero(n);
  for (const Log& log : logs) {
    const ReplayResult r = replay(det, log, 0.0);
    mr = mr.cwiseMax(r.max_rest);
    mm = mm.cwiseMax(r.max_moving);
  }
  if (max_rest) *max_rest = mr;
  if (max_moving) *max_moving = mm;
  Eigen::VectorXd floor(n);
  for (int j = 0; j < n; ++j) {
    const auto& lim = model.drives()[static_cast<std::size_t>(j)].torque_limit;
    floor[j] = lim ? floor_fraction * *lim : 0.5;
  }
  Thresholds th;
  th.rest = (margin * mr).cwiseMax(floor);
  th.moving = (margin * mm).cwiseMax(floor);
  th.slope = Eigen::VectorXd::Zero(n);
  return th;
}

}  // namespace ident::runtime
