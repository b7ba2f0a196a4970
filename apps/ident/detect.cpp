// ident detect: the runtime detector replayed over a log; events.csv out.

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <iterator>
#include <optional>

#include "commands.hpp"
#include "log_input.hpp"
#include "notes.hpp"
#include "progress.hpp"
#include "detect_options.hpp"
#include "ident/core/atomic_file.hpp"
#include "ident/core/error.hpp"
#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/payload/payload_yaml.hpp"
#include "ident/report/detection_report.hpp"
#include "ident/report/friction_report.hpp"
#include "ident/runtime/detector_config.hpp"

namespace ident::app {

namespace {

/// The robot with the payload of payload.yaml `path` on its tip link: the observer then expects
/// its dynamics. @throws InputError for a payload of another robot or an unidentified mass/CoM.
RobotModel with_payload_file(const RobotModel& model, const std::string& path) {
  // The payload goes into the model: the observer then expects its dynamics.
  const PayloadFile pf = read_payload_yaml(path);
  if (pf.frame != model.tip_link()) {
    throw InputError(
        fmt::format("{}: payload frame '{}' is not this robot's tip link '{}': a payload file "
                    "for another robot?",
                    path, pf.frame, model.tip_link()));
  }
  if (!std::isfinite(pf.value.mass) || !pf.value.com.allFinite())
    throw InputError(path + ": mass or com not identified (null): cannot compensate it");
  const Eigen::Matrix<double, 6, 1>& I = pf.value.inertia;  // ixx, iyy, izz, ixy, ixz, iyz
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  if (pf.has_inertia && I.allFinite())
    inertia << I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2];
  return model.with_payload(pf.value.mass, pf.value.com, inertia);
}

/// friction.yaml `path`, checked to be this robot's (joint count and names).
FrictionFile read_friction_for(const RobotModel& model, const std::string& path) {
  FrictionFile ff = read_friction_yaml(path);
  const int n = model.dof();
  if (static_cast<int>(ff.joints.size()) != n)
    throw InputError(fmt::format("{}: has {} joints, the robot has {}", path, ff.joints.size(), n));
  for (int j = 0; j < n; ++j) {
    const auto& mine = ff.joints[static_cast<std::size_t>(j)].name;
    const auto& robot = model.drives()[static_cast<std::size_t>(j)].name;
    if (mine != robot) {
      throw InputError(fmt::format(
          "{}: joint {} is '{}', the robot's is '{}': friction identified for another robot?", path,
          j + 1, mine, robot));
    }
  }
  return ff;
}

/// What the detector is built from: its file (config, thresholds once chosen), the friction, the
/// friction.yaml when given, and every input file (refused as an output).
struct DetectorSetup {
  runtime::DetectorFile df;
  runtime::FrictionSet friction;
  std::optional<FrictionFile> friction_file;
  std::vector<std::string> inputs;
  std::string calibration_screen;  ///< what auto thresholds left out of the calibration logs
};

Eigen::VectorXd gain_vector(const std::vector<double>& g) {
  return Eigen::Map<const Eigen::VectorXd>(g.data(), static_cast<Eigen::Index>(g.size()));
}

/// Mode, friction and the observer (gain and discretization from friction.yaml, --gain over it).
DetectorSetup setup_detector(const DetectOptions& o, const RobotModel& model, Notes& notes) {
  DetectorSetup s;
  s.inputs = {o.robot, o.log};
  if (!o.payload.empty()) s.inputs.push_back(o.payload);
  const auto mode = o.mode == "joint-torque" ? runtime::DetectorMode::kJointTorque
                                             : runtime::DetectorMode::kMotorTorque;
  if (!o.friction.empty()) {
    s.friction_file = read_friction_for(model, o.friction);
    warn_read_options(*s.friction_file, o.friction,
                      {o.columns, o.skip_rows, o.allow_nan, o.drop_invalid_rows});
    s.friction = runtime::friction_set(*s.friction_file);
    s.df.config = runtime::detector_config(*s.friction_file);
    if (mode == runtime::DetectorMode::kJointTorque) {
      // tau_J excludes the drive's friction (sensorless or torque-sensor file alike): nothing to
      // compensate.
      notes.add(o.friction +
                ": --mode joint-torque uses no friction model; only its observer gain and "
                "discretization are taken");
    }
    s.inputs.push_back(o.friction);
  } else if (mode == runtime::DetectorMode::kMotorTorque) {
    throw UsageError(
        "--friction is required (or --mode joint-torque for a joint-torque-sensor log)");
  }
  s.df.config.mode = mode;
  if (!o.gain.empty()) s.df.config.observer_gain = gain_vector(o.gain);
  return s;
}

/// One note per log without temperatures (temp<j> columns) when the friction model has the
/// temperature term: the detector then evaluates it at the reference temperature.
void note_missing_temperature(const DetectorSetup& s, const std::vector<const Log*>& logs,
                              const std::vector<std::string>& paths, Notes& notes) {
  if (s.df.config.mode != runtime::DetectorMode::kMotorTorque || !s.friction.terms.temperature)
    return;
  for (std::size_t i = 0; i < logs.size(); ++i) {
    if (logs[i]->has_temperature) continue;
    notes.add(paths[i] +
              ": no temperature (temp<j> columns): the friction model's temperature term is "
              "taken at its reference temperature");
  }
}

/// --threshold as N·m: one value for every joint or one per joint ("8,8,4,2,2,2").
Eigen::VectorXd parse_thresholds(const std::string& text, int n) {
  std::vector<double> v;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    const std::string item = text.substr(begin, end - begin);
    double x = 0.0;
    try {
      std::size_t used = 0;
      x = std::stod(item, &used);
      if (used != item.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw UsageError(fmt::format(
          "--threshold: expected a torque in N·m, one per joint (a,b,..) or 'auto', got '{}'",
          text));
    }
    if (!(x > 0.0) || !std::isfinite(x))
      throw UsageError(fmt::format("--threshold: must be positive torques in N·m, got '{}'", item));
    v.push_back(x);
    begin = end + 1;
  }
  if (v.size() == 1) return Eigen::VectorXd::Constant(n, v[0]);
  if (static_cast<int>(v.size()) != n)
    throw UsageError(
        fmt::format("--threshold: expected 1 or {} values (one per joint), got {}", n, v.size()));
  return gain_vector(v);
}

/// Cho et al. 2012: 10 % of the rated torque, on every joint and mode.
Eigen::VectorXd torque_limit_thresholds(const RobotModel& model, const std::string& robot) {
  const int n = model.dof();
  Eigen::VectorXd th(n);
  for (int j = 0; j < n; ++j) {
    const auto& lim = model.drives()[static_cast<std::size_t>(j)].torque_limit;
    if (!lim)
      throw UsageError(
          fmt::format("joint {} has no torque_limit in {}: give --threshold", j + 1, robot));
    th[j] = 0.1 * *lim;
  }
  return th;
}

runtime::MovingBound moving_bound(const DetectOptions& o) {
  return o.moving_bound == "constant" ? runtime::MovingBound::kConstant
                                      : runtime::MovingBound::kLinear;
}

/// detector.yaml from --config in place of the setup's config (--gain still applies).
void read_config(const DetectOptions& o, int n, DetectorSetup& s) {
  if (!o.threshold.empty()) throw UsageError("--config and --threshold exclude each other");
  const runtime::DetectorFile read = runtime::read_detector_yaml(o.config, n);
  if (read.config.mode != s.df.config.mode)
    throw InputError(fmt::format("{}: its mode differs from --mode", o.config));
  if (s.friction_file)
    runtime::check_same_observer(read.config, o.config, *s.friction_file, o.friction);
  s.df = read;
  if (!o.gain.empty()) s.df.config.observer_gain = gain_vector(o.gain);
  s.inputs.push_back(o.config);
}

/// The thresholds into s.df (--config, auto, given, friction.yaml's envelopes, or the
/// torque-limit rule); returns the line that says where they come from.
std::string choose_thresholds(const DetectOptions& o, const RobotModel& model,
                              const std::vector<Log>& calibration, DetectorSetup& s, Notes& notes) {
  const int n = model.dof();
  runtime::DetectorConfig& cfg = s.df.config;
  const char* line = o.moving_bound == "constant" ? "constant" : "th0 + slope |dq|";
  if (!o.config.empty()) {
    read_config(o, n, s);
    if (o.rest_settle >= 0.0) cfg.rest_settle = o.rest_settle;
    return "thresholds: from " + o.config;
  }
  if (o.rest_settle >= 0.0) cfg.rest_settle = o.rest_settle;
  if (o.threshold == "auto") {
    if (calibration.empty())
      throw UsageError(
          "--threshold auto needs --calibration-log (one or more collision-free logs)");
    runtime::Exclusions excluded;
    cfg.thresholds =
        runtime::auto_thresholds(model, s.friction, cfg, calibration, o.margin, o.floor,
                                 &s.df.max_rest, &s.df.max_moving, moving_bound(o), {}, &excluded);
    s.calibration_screen = "calibration: " + runtime::summary(excluded);
    s.df.calibration_logs = o.calibration_logs;
    s.df.margin = o.margin;
    return fmt::format("thresholds: auto from {} calibration log(s), margin {}, moving {}",
                       calibration.size(), o.margin, line);
  }
  if (!o.threshold.empty()) {
    const Eigen::VectorXd th = parse_thresholds(o.threshold, n);
    cfg.thresholds = {th, th, Eigen::VectorXd::Zero(n)};
    return "thresholds: --threshold " + o.threshold + " N·m";
  }
  const bool motor = cfg.mode == runtime::DetectorMode::kMotorTorque;
  if (motor && s.friction_file && runtime::has_envelopes(*s.friction_file)) {
    cfg.thresholds = runtime::envelope_thresholds(model, *s.friction_file, o.friction, o.margin,
                                                  o.floor, moving_bound(o));
    return fmt::format("thresholds: from {}'s residual envelopes, margin {}, moving {}", o.friction,
                       o.margin, line);
  }
  const Eigen::VectorXd th = torque_limit_thresholds(model, o.robot);
  cfg.thresholds = {th, th, Eigen::VectorXd::Zero(n)};
  if (!motor) {
    notes.add(
        "--mode joint-torque: thresholds are 10 % of each joint's torque_limit (give "
        "--threshold, or --threshold auto with --calibration-log, for tighter ones)");
  } else {
    notes.add(o.friction +
              " has no residual envelopes (written by an older ident friction): thresholds are "
              "10 % of each joint's torque_limit; refit it, or give --threshold auto with "
              "--calibration-log, for thresholds that fit this arm");
  }
  return "thresholds: 10 % of each joint's torque_limit";
}

/// Events of the final detector on the collision-free calibration logs; nullopt without any.
std::optional<std::size_t> count_false_alarms(runtime::Detector& det,
                                              const std::vector<Log>& calibration,
                                              double quiet_time) {
  if (calibration.empty()) return std::nullopt;
  std::size_t events = 0;
  for (const Log& log : calibration) events += runtime::replay(det, log, quiet_time).events.size();
  return events;
}

/// What stdout, the report and the metrics say beside the events.
struct DetectionSummary {
  std::string source;
  std::vector<runtime::JointSensitivity> sensitivity;
  std::optional<std::size_t> false_alarms;
};

std::string events_csv(const runtime::ReplayResult& r) {
  std::string csv = "t_detect,joint,residual,threshold\n";
  for (const auto& e : r.events)
    fmt::format_to(std::back_inserter(csv), "{:.6f},{},{:.4f},{:.4f}\n", e.t_detect, e.joint,
                   e.residual, e.threshold);
  return csv;
}

std::string yaml_number(double x) {
  return std::isfinite(x) ? fmt::format("{}", x) : std::string(x > 0 ? ".inf" : ".nan");
}

/// metrics.yaml of `ident detect --metrics` (docs/detector.md "Sensitivity").
std::string detect_metrics(const RobotModel& model, const runtime::ReplayResult& r,
                           const runtime::Thresholds& th, const DetectionSummary& sum) {
  std::string y = "format: ident-detect-metrics/1\n";
  auto out = std::back_inserter(y);
  fmt::format_to(out, "events: {}\nfaults: {}\n", r.events.size(), r.faults);
  if (sum.false_alarms) fmt::format_to(out, "calibration_false_alarms: {}\n", *sum.false_alarms);
  y += "joints:\n";
  for (std::size_t j = 0; j < sum.sensitivity.size(); ++j) {
    const auto& s = sum.sensitivity[j];
    const auto J = static_cast<Eigen::Index>(j);
    fmt::format_to(out, "  - name: {}\n", model.drives()[j].name);
    fmt::format_to(out, "    threshold: {{rest: {}, moving: {}, slope: {}}}\n",
                   yaml_number(th.rest[J]), yaml_number(th.moving[J]), yaml_number(th.slope[J]));
    fmt::format_to(out, "    max_tau_ext: {{rest: {}, moving: {}}}\n", yaml_number(r.max_rest[J]),
                   yaml_number(r.max_moving[J]));
    fmt::format_to(out, "    lever: {{max: {}, median: {}}}\n", yaml_number(s.lever_max),
                   yaml_number(s.lever_median));
    const auto entry = [&](const char* name, double torque, double speed) {
      fmt::format_to(out, "    {}: {{speed: {}, torque: {}, force_min: {}, force_median: {}}}\n",
                     name, yaml_number(speed), yaml_number(torque),
                     yaml_number(s.force(torque, true)), yaml_number(s.force(torque, false)));
    };
    entry("rest", s.rest, 0.0);
    entry("moving_low", s.moving_low, s.low_speed);
    entry("moving_high", s.moving_high, s.high_speed);
  }
  return y;
}

/// All outputs checked (against the inputs and each other), then all written: a refused output
/// means no output at all.
void write_outputs(const DetectOptions& o, const RobotModel& model, const Log& log,
                   const runtime::ReplayResult& r, const DetectorSetup& s,
                   const DetectionSummary& sum) {
  for (const auto* p : {&o.report, &o.write_config, &o.metrics}) {
    if (!p->empty() && *p == o.out)
      throw UsageError("--out must differ from --report, --write-config and --metrics");
  }
  OutputSet outputs(s.inputs);
  outputs.add(o.out, events_csv(r));
  if (!o.write_config.empty()) outputs.add(o.write_config, runtime::format_detector_yaml(s.df));
  if (!o.metrics.empty())
    outputs.add(o.metrics, detect_metrics(model, r, s.df.config.thresholds, sum));
  if (!o.report.empty()) {
    if (o.report == o.write_config || o.report == o.metrics)
      throw UsageError("--report must differ from --out, --write-config and --metrics");
    report::DetectionReportInputs di;
    for (const auto& d : model.drives()) di.joint_names.push_back(d.name);
    di.log = &log;
    di.result = &r;
    di.thresholds_source = sum.source;
    di.thresholds = &s.df.config.thresholds;
    di.sensitivity = &sum.sensitivity;
    di.false_alarms = sum.false_alarms;
    di.calibration_logs = o.calibration_logs.size();
    di.provenance.command = o.command;
    di.provenance.version = o.version;
    for (const auto& p : s.inputs) di.provenance.add_input("input", p);
    outputs.add(o.report, report::format_detection_report(di));
  }
  outputs.commit();
}

std::string force_text(double f) { return std::isfinite(f) ? fmt::format("{:.0f}", f) : "-"; }

/// Per joint: the smallest tau_ext each threshold flags and the tip force that is.
void print_sensitivity(const RobotModel& model, const DetectionSummary& sum) {
  fmt::print(
      "sensitivity: smallest tau_ext caught (N·m) and tip force (N, best pose / median "
      "pose: th / |J_v column|)\n");
  fmt::print("{:>2} {:<20} {:>8} {:>11} {:>10} {:>11} {:>18} {:>11}\n", "j", "joint", "rest",
             "F rest", "mov low", "F mov low", "mov high (rad/s)", "F mov high");
  double best_rest = INFINITY, best_low = INFINITY;
  for (std::size_t j = 0; j < sum.sensitivity.size(); ++j) {
    const auto& s = sum.sensitivity[j];
    const auto pair = [&](double th) {
      return force_text(s.force(th, true)) + " / " + force_text(s.force(th, false));
    };
    best_rest = std::min(best_rest, s.force(s.rest, true));
    best_low = std::min(best_low, s.force(s.moving_low, true));
    fmt::print("{:>2} {:<20} {:>8.2f} {:>11} {:>10.2f} {:>11} {:>10.2f} ({:>5.2f}) {:>11}\n", j + 1,
               model.drives()[j].name, s.rest, pair(s.rest), s.moving_low, pair(s.moving_low),
               s.moving_high, s.high_speed, pair(s.moving_high));
  }
  if (!sum.sensitivity.empty()) {
    fmt::print(
        "smallest tip force caught (any joint, best pose): {} N at rest, {} N moving at "
        "{} rad/s\n",
        force_text(best_rest), force_text(best_low), sum.sensitivity.front().low_speed);
  }
}

void print_summary(const DetectOptions& o, const RobotModel& model, const Log& log,
                   const runtime::ReplayResult& r, const runtime::Thresholds& th,
                   const DetectionSummary& sum, const std::string& calibration_screen) {
  fmt::print("{} samples, {} collision events -> {}\n", log.n_samples(), r.events.size(), o.out);
  fmt::print("{}\n", sum.source);
  if (!calibration_screen.empty()) fmt::print("{}\n", calibration_screen);
  if (sum.false_alarms) {
    fmt::print("false alarms on the {} calibration log(s): {}\n", o.calibration_logs.size(),
               *sum.false_alarms);
  }
  fmt::print("{:>2} {:<20} {:>10} {:>10} {:>10} {:>12} {:>12}\n", "j", "joint", "th rest",
             "th moving", "slope", "max|ext| rest", "max|ext| mov");
  for (int j = 0; j < model.dof(); ++j) {
    fmt::print("{:>2} {:<20} {:>10.3f} {:>10.3f} {:>10.3f} {:>12.3f} {:>12.3f}\n", j + 1,
               model.drives()[static_cast<std::size_t>(j)].name, th.rest[j], th.moving[j],
               th.slope[j], r.max_rest[j], r.max_moving[j]);
  }
  print_sensitivity(model, sum);
  for (const auto& e : r.events)
    fmt::print("  t = {:.4f} s  joint {}  tau_ext {:.2f} N·m (threshold {:.2f})\n", e.t_detect,
               e.joint, e.residual, e.threshold);
}

}  // namespace

int run_detect(const DetectOptions& o) {
  RobotModel model = RobotModel::load(o.robot);
  if (!o.payload.empty()) model = with_payload_file(model, o.payload);
  Notes notes;
  DetectorSetup s = setup_detector(o, model, notes);
  const LogInput input(model, o.columns, o.allow_nan, o.skip_rows, o.drop_invalid_rows);
  if (!o.columns.empty()) s.inputs.push_back(o.columns);
  Progress progress;
  progress.stage(reading(o.log, 0, 1));
  const Log log = input.read(o.log);
  notes.add_dropped_rows(log);
  if (s.df.config.mode == runtime::DetectorMode::kJointTorque && !log.has_tau_j)
    throw InputError(o.log + ": --mode joint-torque needs tau_j<j> columns");
  std::vector<Log> calibration;
  for (const auto& p : o.calibration_logs) {
    progress.stage(reading(p, calibration.size(), o.calibration_logs.size()));
    calibration.push_back(input.read(p));
    notes.add_dropped_rows(calibration.back());
    s.inputs.push_back(p);
  }
  note_missing_temperature(s, {&log}, {o.log}, notes);
  std::vector<const Log*> calibration_ptrs;
  for (const Log& l : calibration) calibration_ptrs.push_back(&l);
  note_missing_temperature(s, calibration_ptrs, o.calibration_logs, notes);
  if (!calibration.empty()) progress.stage("thresholds from the calibration logs");
  const std::string source = choose_thresholds(o, model, calibration, s, notes);
  s.df.quiet_time = o.quiet_time;

  progress.stage("replaying " + std::filesystem::path(o.log).filename().string() +
                 " through the detector");
  runtime::Detector det(model, s.friction, s.df.config);
  const runtime::ReplayResult r = runtime::replay(det, log, o.quiet_time);
  DetectionSummary summary;
  summary.source = source;
  summary.sensitivity = runtime::detection_sensitivity(model, s.df.config.thresholds, log);
  if (!calibration.empty()) progress.stage("counting false alarms on the calibration logs");
  summary.false_alarms = count_false_alarms(det, calibration, o.quiet_time);

  progress.stage("writing");
  write_outputs(o, model, log, r, s, summary);
  progress.clear();
  print_summary(o, model, log, r, s.df.config.thresholds, summary, s.calibration_screen);
  if (r.faults) {
    notes.add(
        fmt::format("{} samples flagged as faults (non-finite, time order, saturation, "
                    "implausible velocity or position) were not used",
                    r.faults));
  }
  notes.print();
  return 0;
}

}  // namespace ident::app
