// ident detect: the runtime detector replayed over a log; events.csv out.

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <iterator>

#include "commands.hpp"
#include "log_input.hpp"
#include "notes.hpp"
#include "detect_options.hpp"
#include "ident/core/atomic_file.hpp"
#include "ident/core/error.hpp"
#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/payload/payload_yaml.hpp"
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

}  // namespace

int run_detect(const DetectOptions& o) {
  RobotModel model = RobotModel::load(o.robot);
  if (!o.payload.empty()) model = with_payload_file(model, o.payload);
  const int n = model.dof();
  runtime::DetectorFile df;
  runtime::DetectorConfig& cfg = df.config;
  cfg.mode = o.mode == "joint-torque" ? runtime::DetectorMode::kJointTorque
                                      : runtime::DetectorMode::kMotorTorque;
  runtime::FrictionSet friction;
  std::vector<std::string> inputs = {o.robot, o.log};
  if (!o.payload.empty()) inputs.push_back(o.payload);
  if (!o.friction.empty()) {
    const FrictionFile ff = read_friction_yaml(o.friction);
    if (static_cast<int>(ff.joints.size()) != n)
      throw InputError(
          fmt::format("{}: has {} joints, the robot has {}", o.friction, ff.joints.size(), n));
    for (int j = 0; j < n; ++j) {
      if (ff.joints[static_cast<std::size_t>(j)].name !=
          model.drives()[static_cast<std::size_t>(j)].name) {
        throw InputError(fmt::format(
            "{}: joint {} is '{}', the robot's is '{}': friction identified for another robot?",
            o.friction, j + 1, ff.joints[static_cast<std::size_t>(j)].name,
            model.drives()[static_cast<std::size_t>(j)].name));
      }
    }
    friction = runtime::friction_set(ff);
    cfg.observer_gain = ff.observer_gain;
    if (cfg.mode == runtime::DetectorMode::kJointTorque) {
      // tau_J excludes the drive's friction (sensorless or torque-sensor file alike): nothing to
      // compensate.
      fmt::print(
          stderr,
          "note: {}: --mode joint-torque uses no friction model; only its observer gain is taken\n",
          o.friction);
    }
    inputs.push_back(o.friction);
  } else if (cfg.mode == runtime::DetectorMode::kMotorTorque) {
    throw UsageError(
        "--friction is required (or --mode joint-torque for a joint-torque-sensor log)");
  }
  if (!o.gain.empty())
    cfg.observer_gain =
        Eigen::Map<const Eigen::VectorXd>(o.gain.data(), static_cast<Eigen::Index>(o.gain.size()));

  const LogInput input(model, o.columns, o.allow_nan, o.skip_rows, o.drop_invalid_rows);
  Notes notes;
  if (!o.columns.empty()) {
    inputs.push_back(o.columns);
  }
  const Log log = input.read(o.log);
  notes.add_dropped_rows(log);
  if (cfg.mode == runtime::DetectorMode::kJointTorque && !log.has_tau_j)
    throw InputError(o.log + ": --mode joint-torque needs tau_j<j> columns");

  if (!o.config.empty()) {
    if (!o.threshold.empty()) throw UsageError("--config and --threshold exclude each other");
    const runtime::DetectorFile read = runtime::read_detector_yaml(o.config, n);
    const auto mode = cfg.mode;
    df = read;
    if (!o.gain.empty())
      cfg.observer_gain = Eigen::Map<const Eigen::VectorXd>(
          o.gain.data(), static_cast<Eigen::Index>(o.gain.size()));
    if (read.config.mode != mode)
      throw InputError(fmt::format("{}: its mode differs from --mode", o.config));
    inputs.push_back(o.config);
  } else if (o.threshold == "auto") {
    if (o.calibration_logs.empty())
      throw UsageError(
          "--threshold auto needs --calibration-log (one or more collision-free logs)");
    std::vector<Log> cal;
    for (const auto& p : o.calibration_logs) {
      cal.push_back(input.read(p));
      notes.add_dropped_rows(cal.back());
      inputs.push_back(p);
    }
    cfg.thresholds = runtime::auto_thresholds(model, friction, cfg, cal, o.margin, o.floor,
                                              &df.max_rest, &df.max_moving);
    df.calibration_logs = o.calibration_logs;
    df.margin = o.margin;
  } else {
    Eigen::VectorXd th(n);
    if (o.threshold.empty()) {
      // Cho et al. 2012: 10 % of the rated torque.
      for (int j = 0; j < n; ++j) {
        const auto& lim = model.drives()[static_cast<std::size_t>(j)].torque_limit;
        if (!lim)
          throw UsageError(
              fmt::format("joint {} has no torque_limit in {}: give --threshold", j + 1, o.robot));
        th[j] = 0.1 * *lim;
      }
    } else {
      double v = 0.0;
      try {
        std::size_t used = 0;
        v = std::stod(o.threshold, &used);
        if (used != o.threshold.size()) throw std::invalid_argument("trailing");
      } catch (const std::exception&) {
        throw UsageError(
            fmt::format("--threshold: expected a torque in N·m or 'auto', got '{}'", o.threshold));
      }
      if (!(v > 0.0) || !std::isfinite(v))
        throw UsageError("--threshold: must be a positive torque in N·m");
      th.setConstant(v);
    }
    cfg.thresholds = {th, th, Eigen::VectorXd::Zero(n)};
  }
  df.quiet_time = o.quiet_time;

  runtime::Detector det(model, friction, cfg);
  const runtime::ReplayResult r = runtime::replay(det, log, o.quiet_time);

  std::string html;
  if (!o.report.empty()) {
    if (o.report == o.out || o.report == o.write_config)
      throw UsageError("--report must differ from --out and --write-config");
    report::DetectionReportInputs di;
    for (const auto& d : model.drives()) di.joint_names.push_back(d.name);
    di.log = &log;
    di.result = &r;
    di.provenance.command = o.command;
    di.provenance.version = o.version;
    for (const auto& p : inputs) di.provenance.add_input("input", p);
    html = report::format_detection_report(di);
  }
  std::string csv = "t_detect,joint,residual,threshold\n";
  for (const auto& e : r.events)
    fmt::format_to(std::back_inserter(csv), "{:.6f},{},{:.4f},{:.4f}\n", e.t_detect, e.joint,
                   e.residual, e.threshold);
  // All outputs checked (against the inputs and each other), then all written: a refused output
  // means no output at all.
  OutputSet outputs(inputs);
  outputs.add(o.out, csv);
  if (!o.write_config.empty()) {
    if (o.write_config == o.out) throw UsageError("--write-config must differ from --out");
    outputs.add(o.write_config, runtime::format_detector_yaml(df));
  }
  if (!o.report.empty()) outputs.add(o.report, html);
  outputs.commit();

  fmt::print("{} samples, {} collision events -> {}\n", log.n_samples(), r.events.size(), o.out);
  fmt::print("{:>2} {:<20} {:>10} {:>10} {:>12} {:>12}\n", "j", "joint", "th rest", "th moving",
             "max|ext| rest", "max|ext| mov");
  for (int j = 0; j < n; ++j) {
    fmt::print("{:>2} {:<20} {:>10.3f} {:>10.3f} {:>12.3f} {:>12.3f}\n", j + 1,
               model.drives()[static_cast<std::size_t>(j)].name, cfg.thresholds.rest[j],
               cfg.thresholds.moving[j], r.max_rest[j], r.max_moving[j]);
  }
  for (const auto& e : r.events)
    fmt::print("  t = {:.4f} s  joint {}  tau_ext {:.2f} N·m (threshold {:.2f})\n", e.t_detect,
               e.joint, e.residual, e.threshold);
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
