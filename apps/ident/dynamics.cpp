// `ident dynamics`: robot + logs -> corrected URDF + R2.robot.yaml + base parameters
// (docs/dynamics.mddocs/dynamics.md). Thin: options -> library -> outputs.

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "flag_enum.hpp"
#include "commands.hpp"
#include "dynamics_options.hpp"
#include "ident/core/atomic_file.hpp"
#include "ident/core/error.hpp"
#include "ident/dynamics/dynamics_fit.hpp"
#include "ident/dynamics/dynamics_output.hpp"
#include "ident/dynamics/regressor.hpp"
#include "ident/excite/information.hpp"
#include "log_input.hpp"
#include "notes.hpp"
#include "progress.hpp"
#include "on_off.hpp"

namespace ident::app {
namespace {

std::string num(double v, int width, int precision = 4) {
  if (std::isnan(v)) return fmt::format("{:>{}}", "-", width);
  return fmt::format("{:>{}.{}g}", v, width, precision);
}

/// A held (zero-order-hold) torque acts over [t_k, t_k+1): at t_k the mean of the two steps.
void center_held_torque(Log& log) {
  for (Eigen::Index k = log.tau.cols() - 1; k >= 1; --k)
    log.tau.col(k) = 0.5 * (log.tau.col(k) + log.tau.col(k - 1));
}

/// stdout: the fit's summary and its per-joint table (nominal vs corrected).
void print_fit(const RobotModel& model, const DynamicsFitResult& res, std::size_t n_logs) {
  const int n = model.dof();
  fmt::print(
      "rigid-body identification: {} log(s), {} samples, {} base parameters (of {}), condition "
      "{:.4g}, {} held at the URDF\n",
      n_logs, res.samples, res.base.rank, res.base.parameters, res.condition, res.held.size());
  fmt::print(
      "data cost (sum of squared weighted residuals): LS {:.6g}, physically consistent {:.6g}; "
      "{}\n",
      res.ls_chi2, res.consistent_chi2, res.ceres_report);
  fmt::print("{:>2} {:<22} {:>7} {:>9} {:>9} {:>8} {:>8} {:>9}\n", "j", "joint", "rows", "rms nom",
             "rms corr", "r2 nom", "r2 corr", "slip r/s");
  for (int j = 0; j < n; ++j) {
    const auto& nom = res.fit_nominal[static_cast<std::size_t>(j)];
    const auto& cor = res.fit_corrected[static_cast<std::size_t>(j)];
    fmt::print("{:>2} {:<22} {:>7} {} {} {} {} {}\n", j + 1,
               model.bodies()[static_cast<std::size_t>(j)].joint, nom.rows, num(nom.rms, 9, 4),
               num(cor.rms, 9, 4), num(nom.r2, 8, 4), num(cor.r2, 8, 4),
               num(res.slip_speed[j], 9, 3));
  }
}

/// stdout: the held-out prediction per joint (nominal vs corrected).
void print_validation(const RobotModel& model, const std::vector<JointPrediction>& val_nominal,
                      const std::vector<JointPrediction>& val_corrected, std::size_t n_logs) {
  const int n = model.dof();
  fmt::print("held-out prediction (tau = Y pi + friction, slip rows of {} log(s)):\n", n_logs);
  fmt::print("{:>2} {:<22} {:>7} {:>9} {:>9} {:>8} {:>8}\n", "j", "joint", "rows", "rms nom",
             "rms corr", "r2 nom", "r2 corr");
  for (int j = 0; j < n; ++j) {
    const auto& nom = val_nominal[static_cast<std::size_t>(j)];
    const auto& cor = val_corrected[static_cast<std::size_t>(j)];
    fmt::print("{:>2} {:<22} {:>7} {} {} {} {}\n", j + 1,
               model.bodies()[static_cast<std::size_t>(j)].joint, nom.rows, num(nom.rms, 9, 4),
               num(cor.rms, 9, 4), num(nom.r2, 8, 4), num(cor.r2, 8, 4));
  }
}

/// stdout: the drive gains from the payload logs.
void print_gains(const RobotModel& model, const DriveGainResult& g, std::size_t n_logs,
                 double payload_mass) {
  const int n = model.dof();
  fmt::print(
      "drive gains from {} payload log(s), {} kg (payload CoM on the way: [{:.4f}, {:.4f}, "
      "{:.4f}] m, tip frame):\n",
      n_logs, payload_mass, g.payload_com.x(), g.payload_com.y(), g.payload_com.z());
  fmt::print("{:>2} {:<22} {:>12} {:>10} {:>10} {:>8}\n", "j", "joint", "gain N*m/A", "scale",
             "1-sigma", "rows");
  for (int j = 0; j < n; ++j) {
    fmt::print("{:>2} {:<22} {} {} {} {:>8}\n", j + 1,
               model.bodies()[static_cast<std::size_t>(j)].joint, num(g.gain[j], 12, 5),
               num(g.scale[j], 10, 4), num(g.scale_stderr[j], 10, 2),
               g.rows[static_cast<std::size_t>(j)]);
  }
}

/// The velocity windows to try: {given}, or the candidates of --velocity-window auto.
std::vector<double> velocity_windows(const std::string& text) {
  if (text == "auto") return {0.01, 0.02, 0.04, 0.08, 0.16};
  std::size_t used = 0;
  double w = std::nan("");
  try {
    w = std::stod(text, &used);
  } catch (const std::exception&) {
  }
  if (used != text.size() || !(w > 0.0) || !std::isfinite(w))
    throw InputError(
        fmt::format("--velocity-window: expected 'auto' or a time > 0 in s, got '{}'", text));
  return {w};
}

/// The fit's options from the command's (the velocity window: the first of `windows`).
/// @throws InputError naming the flag for a value out of range.
DynamicsFitOptions fit_options(const DynamicsOptions& o, int n,
                               const std::vector<double>& windows) {
  DynamicsFitOptions fo;
  fo.friction = flag_enum<FrictionModelType>("--friction-model", o.model);
  if (!(o.block > 0.0) || !std::isfinite(o.block))
    throw InputError(fmt::format("--block: must be finite and > 0 (s), got {}", o.block));
  if (!(o.prior_weight >= 0.0) || !std::isfinite(o.prior_weight))
    throw InputError(
        fmt::format("--prior-weight: must be finite and >= 0, got {}", o.prior_weight));
  if (!o.slip_speed.empty() && o.slip_speed.size() != 1 &&
      o.slip_speed.size() != static_cast<std::size_t>(n)) {
    throw InputError(fmt::format("--slip-speed: expected 1 or {} values (one per joint), got {}", n,
                                 o.slip_speed.size()));
  }
  for (double v : o.slip_speed) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw InputError(fmt::format("--slip-speed: must be finite and > 0 (rad/s), got {}", v));
  }
  fo.velocity_window = windows.front();
  fo.block = o.block;
  fo.prior_weight = o.prior_weight;
  fo.despike = flag_enum<OnOff>("--despike", o.despike) == OnOff::kOn;
  fo.slip_speed = Eigen::Map<const Eigen::VectorXd>(o.slip_speed.data(),
                                                    static_cast<Eigen::Index>(o.slip_speed.size()));
  for (const std::string& e : o.exclude) fo.exclude.push_back(parse_time_segment(e));
  return fo;
}

/// Where the corrected URDF and the base-parameter YAML go: beside R2, named after its stem.
struct OutputNames {
  std::string urdf_name, urdf_out, base_out;
};
OutputNames output_names(const std::string& out) {
  const std::filesystem::path out_path(out);
  std::string stem = out_path.filename().string();
  for (const char* suffix : {".robot.yaml", ".yaml", ".yml"}) {
    const std::string s(suffix);
    if (stem.size() > s.size() && stem.compare(stem.size() - s.size(), s.size(), s) == 0) {
      stem = stem.substr(0, stem.size() - s.size());
      break;
    }
  }
  const std::filesystem::path dir = out_path.parent_path();
  return {stem + ".urdf", (dir / (stem + ".urdf")).string(),
          (dir / (stem + ".base_parameters.yaml")).string()};
}

/// stdout: the velocity window and, when chosen, every candidate's score.
void print_window(const std::optional<VelocityWindowChoice>& window, double given) {
  if (!window) {
    fmt::print("velocity window {} s (given)\n", given);
    return;
  }
  std::string tried;
  for (std::size_t i = 0; i < window->tried.size(); ++i)
    tried += fmt::format("{}{} s {:.4g}", i ? ", " : "", window->tried[i], window->score[i]);
  fmt::print(
      "velocity window {} s (auto: the shortest within {:g} % of the best in a 2-fold "
      "cross-validation over time on the fit logs, geometric-mean held-out rms: {} N·m)\n",
      window->window, 100.0 * kWindowTolerance, tried);
}

/// stdout: the excitation score of every fitted log (`ident excite --check --for dynamics`).
/// ident excite --check's criterion for the base parameters, one line per fit log.
std::vector<std::string> check_scores(const RobotModel& model, const std::vector<Log>& logs) {
  excite::ParameterSet rigid_body;
  rigid_body.dynamics = true;
  return excite::check_summaries(model, logs, rigid_body);
}

}  // namespace

int run_dynamics(const DynamicsOptions& o) {
  const RobotModel model = RobotModel::load(o.robot);
  const int n = model.dof();
  if (o.logs.empty()) throw InputError("--log: at least one log is needed");
  if (o.out.empty()) throw InputError("--out: an output file is needed");
  if (!o.payload_logs.empty() && !(o.payload_mass > 0.0))
    throw UsageError("--payload-log needs --payload-mass KG > 0");
  if (o.payload_logs.empty() && o.payload_mass != 0.0)
    throw UsageError("--payload-mass needs at least one --payload-log");
  const TorqueTiming timing = flag_enum<TorqueTiming>("--torque-timing", o.torque_timing);

  const std::vector<double> windows = velocity_windows(o.velocity_window);
  DynamicsFitOptions fo = fit_options(o, n, windows);

  const LogInput input(model, o.columns, o.allow_nan, o.skip_rows, o.drop_invalid_rows);
  Notes notes;
  Progress progress;
  auto read_all = [&](const std::vector<std::string>& paths) {
    std::vector<Log> out;
    for (const std::string& p : paths) {
      progress.stage(reading(p, out.size(), paths.size()));
      out.push_back(input.read(p));
      if (timing == TorqueTiming::kHeld) center_held_torque(out.back());
    }
    return out;
  };
  std::vector<Log> logs = read_all(o.logs);
  std::vector<Log> vlogs = read_all(o.validate);
  const std::vector<Log> plogs = read_all(o.payload_logs);
  for (const std::vector<Log>* set :
       std::initializer_list<const std::vector<Log>*>{&logs, &vlogs, &plogs}) {
    for (const Log& l : *set) notes.add_dropped_rows(l);
  }

  // The velocity window: given, or chosen by cross-validation over time on the fit logs.
  std::optional<VelocityWindowChoice> window;
  if (windows.size() > 1) {
    progress.stage(fmt::format("choosing the velocity window ({} candidates, cross-validated)",
                               windows.size()));
    window = choose_velocity_window(model, logs, fo, windows);
    fo.velocity_window = window->window;
  }

  // Drive gains first (docs/dynamics.md §5): every current log's torque is then rescaled by them.
  std::optional<DriveGainResult> gains;
  if (!plogs.empty()) {
    progress.stage("calibrating the drive gains on the payload logs");
    gains = calibrate_drive_gains(model, logs, plogs, o.payload_mass, fo);
    for (std::vector<Log>* set : {&logs, &vlogs}) {
      for (Log& log : *set) {
        if (log.tau_from_current) log.tau = gains->scale.asDiagonal() * log.tau;
      }
    }
  }

  progress.stage("fitting the rigid-body parameters on " + logs_text(logs));
  const DynamicsFitResult res = fit_dynamics(model, logs, fo);

  // Outputs: R2.robot.yaml, the corrected URDF and the base-parameter YAML beside it.
  const OutputNames names = output_names(o.out);

  DynamicsOutputInputs di;
  di.model = &model;
  di.fit = &res;
  di.urdf_file_name = names.urdf_name;
  di.command = o.command;
  di.version = o.version;
  if (gains) di.drive_gain = gains->gain;
  std::vector<std::string> inputs = o.logs;
  inputs.push_back(o.robot);
  inputs.push_back(model.urdf_path());
  if (!o.columns.empty()) inputs.push_back(o.columns);
  for (const auto& p : o.validate) inputs.push_back(p);
  for (const auto& p : o.payload_logs) inputs.push_back(p);

  std::vector<JointPrediction> val_nominal, val_corrected;
  std::vector<PredictionSeries> series_nominal, series_corrected;
  const bool plots = !o.report.empty();
  if (!vlogs.empty()) {
    progress.stage("predicting the held-out logs");
    val_nominal = predict_dynamics(model, vlogs, res.nominal, fo, res.slip_speed,
                                   plots ? &series_nominal : nullptr);
    val_corrected = predict_dynamics(model, vlogs, res.corrected, fo, res.slip_speed,
                                     plots ? &series_corrected : nullptr);
  }

  OutputSet outputs(inputs);
  outputs.add(o.out, format_corrected_robot_yaml(di));
  outputs.add(names.urdf_out, format_corrected_urdf(di));
  outputs.add(names.base_out, format_base_parameter_yaml(di));
  if (!o.metrics.empty())
    outputs.add(o.metrics, format_dynamics_metrics(di, val_nominal, val_corrected));
  if (!o.report.empty())
    outputs.add(o.report, format_dynamics_report(di, val_nominal, val_corrected, o.validate,
                                                 {&series_nominal, &series_corrected,
                                                  o.validate.empty() ? "" : o.validate[0]}));
  progress.stage("writing");
  outputs.commit();
  progress.stage("scoring the fit logs' excitation");
  const std::vector<std::string> scores = check_scores(model, logs);
  progress.clear();

  notes.set_logs(o.logs);
  for (const std::string& note : model.notes()) notes.add(note);
  for (const std::string& note : res.notes) notes.add(note);
  print_fit(model, res, logs.size());
  print_window(window, fo.velocity_window);
  for (std::size_t i = 0; i < logs.size(); ++i) fmt::print("check {}: {}\n", o.logs[i], scores[i]);
  if (!vlogs.empty()) print_validation(model, val_nominal, val_corrected, vlogs.size());
  if (gains) {
    for (const std::string& note : gains->notes) notes.add(note);
    print_gains(model, *gains, plogs.size(), o.payload_mass);
  }
  fmt::print("-> {}\n-> {}\n-> {}\n", o.out, names.urdf_out, names.base_out);
  if (!o.metrics.empty()) fmt::print("metrics -> {}\n", o.metrics);
  if (!o.report.empty()) fmt::print("report -> {}\n", o.report);
  notes.print();
  return 0;
}

}  // namespace ident::app
