#include "ident/runtime/detector_config.hpp"

#include <cmath>
#include <fmt/format.h>

#include "ident/core/atomic_file.hpp"
#include "ident/core/error.hpp"
#include "yaml/strict_yaml.hpp"

namespace ident::runtime {
namespace {

/// A list of n numbers, positive (> 0) or non-negative.
Eigen::VectorXd per_joint(const yaml::Node& n, int size, bool positive) {
  const Eigen::VectorXd v = n.as_vector(static_cast<std::size_t>(size), " (one per joint)");
  for (int i = 0; i < size; ++i) {
    if (positive ? !(v[i] > 0.0) : v[i] < 0.0) {
      n.at(static_cast<std::size_t>(i))
          .fail(positive ? "must be positive" : "must be non-negative");
    }
  }
  return v;
}

}  // namespace

std::string format_detector_yaml(const DetectorFile& file) {
  using yaml::list;
  using yaml::number;
  const DetectorConfig& c = file.config;
  const Thresholds& th = c.thresholds;
  std::string y = "format: ident-detector/1\n";
  y += fmt::format("mode: {}\n",
                   c.mode == DetectorMode::kJointTorque ? "joint_torque" : "motor_torque");
  y += "observer_gain: " + list(c.observer_gain) + "\n";
  y += "thresholds:\n";
  y += "  rest: " + list(th.rest) + "\n";
  y += "  moving: " + list(th.moving) + "\n";
  y += "  slope: " + list(th.slope.size() ? th.slope : Eigen::VectorXd::Zero(th.moving.size())) +
       "\n";
  y += "max_step: " + number(c.max_step) + "\nquiet_time: " + number(file.quiet_time) + "\n";
  const DetectorConfig defaults;
  const bool plausibility = c.velocity_limit.size() != 0 || c.drive_limit.size() != 0 ||
                            c.velocity_margin != defaults.velocity_margin ||
                            c.position_slack != defaults.position_slack;
  if (plausibility) {
    y += "plausibility:\n";
    if (c.velocity_limit.size() != 0) y += "  velocity_limit: " + list(c.velocity_limit) + "\n";
    y += "  velocity_margin: " + number(c.velocity_margin) + "\n";
    y += "  position_slack: " + number(c.position_slack) + "\n";
    if (c.drive_limit.size() != 0) y += "  drive_limit: " + list(c.drive_limit) + "\n";
  }
  if (!file.calibration_logs.empty()) {
    y += "calibration:\n  logs: " + list(file.calibration_logs) + "\n";
    y += "  margin: " + number(file.margin) + "\n";
    y += "  max_rest: " + list(file.max_rest) + "\n  max_moving: " + list(file.max_moving) + "\n";
  }
  return y;
}

void write_detector_yaml(const std::string& path, const DetectorFile& file,
                         const std::vector<std::string>& inputs) {
  write_file_atomically(path, format_detector_yaml(file), inputs);
}

DetectorFile read_detector_yaml(const std::string& path, int n) {
  const yaml::Node root = yaml::load_file(path, "ident-detector/1");
  if (!root.is_map()) root.fail("expected a mapping (format: ident-detector/1)");
  root.check_keys({"format", "mode", "observer_gain", "thresholds", "max_step", "quiet_time",
                   "plausibility", "calibration"});
  const yaml::Node format = root.get("format");
  if (format.as_string() != "ident-detector/1") {
    format.fail("expected 'ident-detector/1', got '" + format.scalar() + "'");
  }
  DetectorFile f;
  if (const auto m = root.find("mode")) {
    const std::string mode = m->as_one_of({"motor_torque", "joint_torque"});
    f.config.mode =
        mode == "joint_torque" ? DetectorMode::kJointTorque : DetectorMode::kMotorTorque;
  }
  if (const auto g = root.find("observer_gain")) {
    // One gain for every joint (DetectorConfig's default, size 1) or one per joint.
    f.config.observer_gain = per_joint(*g, g->is_sequence() && g->size() == 1 ? 1 : n, true);
  }
  const yaml::Node th = root.get("thresholds");
  if (!th.is_map()) th.fail("expected a mapping {rest, moving, slope}, N·m per joint");
  th.check_keys({"rest", "moving", "slope"});
  f.config.thresholds.rest = per_joint(th.get("rest"), n, true);
  f.config.thresholds.moving = per_joint(th.get("moving"), n, true);
  const auto slope = th.find("slope");
  f.config.thresholds.slope = slope ? per_joint(*slope, n, false) : Eigen::VectorXd::Zero(n);
  if (const auto s = root.find("max_step")) {
    f.config.max_step = s->as_finite();
    if (!(f.config.max_step > 0.0)) s->fail("must be positive (s)");
  }
  if (const auto p = root.find("plausibility")) {
    if (!p->is_map()) {
      p->fail("expected a mapping {velocity_limit, velocity_margin, position_slack, drive_limit}");
    }
    p->check_keys({"velocity_limit", "velocity_margin", "position_slack", "drive_limit"});
    if (const auto v = p->find("velocity_limit")) f.config.velocity_limit = per_joint(*v, n, true);
    if (const auto m = p->find("velocity_margin")) {
      f.config.velocity_margin = m->as_finite();
      const double x = f.config.velocity_margin;
      if (x != 0.0 && !(x >= 1.0)) m->fail("must be >= 1 (or 0: no velocity or position check)");
    }
    if (const auto s = p->find("position_slack")) {
      f.config.position_slack = s->as_finite();
      if (f.config.position_slack < 0.0) s->fail("must be non-negative (rad)");
    }
    if (const auto d = p->find("drive_limit")) f.config.drive_limit = per_joint(*d, n, true);
  }
  if (const auto q = root.find("quiet_time")) f.quiet_time = q->as_finite();
  if (const auto c = root.find("calibration")) {
    if (!c->is_map()) c->fail("expected a mapping {logs, margin, max_rest, max_moving}");
    c->check_keys({"logs", "margin", "max_rest", "max_moving"});
    if (const auto l = c->find("logs")) f.calibration_logs = l->as_strings();
    if (const auto m = c->find("margin")) f.margin = m->as_finite();
    if (const auto r = c->find("max_rest")) f.max_rest = per_joint(*r, n, false);
    if (const auto m = c->find("max_moving")) f.max_moving = per_joint(*m, n, false);
  }
  return f;
}

ReplayResult replay(Detector& det, const Log& log, double quiet_time) {
  if (log.n_joints != det.dof())
    throw_size_mismatch("replay: log joints", static_cast<std::size_t>(det.dof()),
                        static_cast<std::size_t>(log.n_joints));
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
  const Eigen::MatrixXd& drive =
      det.config().mode == DetectorMode::kJointTorque ? log.tau_j : log.tau;
  for (Eigen::Index k = 0; k < N; ++k) {
    const double t = log.t[static_cast<std::size_t>(k)];
    const DetectorOutput& o =
        det.update(t, log.q.col(k), log.dq.col(k), drive.col(k), dq_des.col(k));
    if (o.faults != kFaultNone) ++r.faults;
    if (!o.valid) continue;
    r.tau_ext.col(k) = o.tau_ext;
    r.threshold.col(k) = o.threshold;
    for (int j = 0; j < n; ++j) {
      const double a = std::abs(o.tau_ext[j]);
      if (o.at_rest[j])
        r.max_rest[j] = std::max(r.max_rest[j], a);
      else
        r.max_moving[j] = std::max(r.max_moving[j], a);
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

Thresholds auto_thresholds(const RobotModel& model, const FrictionSet& friction,
                           DetectorConfig config, const std::vector<Log>& logs, double margin,
                           double floor_fraction, Eigen::VectorXd* max_rest,
                           Eigen::VectorXd* max_moving) {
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
