// `ident payload`: robot + friction + logs -> payload.yaml (docs/formats.md, docs/cli.md); `--poses
// N`: the poses to record. Thin: options -> library -> summary.

#include <fmt/format.h>

#include <cmath>
#include <optional>
#include <cstdio>
#include <utility>

#include "flag_enum.hpp"
#include "commands.hpp"
#include "log_input.hpp"
#include "notes.hpp"
#include "progress.hpp"
#include "ident/core/atomic_file.hpp"
#include "ident/core/error.hpp"
#include "ident/fit/friction_fit.hpp"
#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/friction_yaml.hpp"
#include "ident/payload/excitation_poses.hpp"
#include "ident/payload/payload_fit.hpp"
#include "ident/payload/payload_yaml.hpp"
#include "ident/report/payload_report.hpp"
#include "payload_options.hpp"

namespace ident::app {
namespace {

std::string value_text(double v, double s, int decimals, const char* unit) {
  if (std::isnan(v)) return "NOT IDENTIFIABLE";
  if (std::isnan(s)) return fmt::format("{:>10.{}f}          {}", v, decimals, unit);
  return fmt::format("{:>10.{}f} ± {:<{}.{}f} {}", v, decimals, s, decimals + 2, decimals, unit);
}

void print_result(const PayloadFitResult& r, const std::string& frame) {
  fmt::print("{} ({}): {} rows, condition {:.3g}, rank {}, rms {:.3g} N·m, r2 {:.4f}{}\n",
             to_string(r.method), to_string(r.solver), r.rows, r.condition, r.rank, r.rms, r.r2,
             r.identifiable ? "" : "  -- NOT FULLY IDENTIFIABLE");
  fmt::print("  mass       {}\n", value_text(r.value.mass, r.standard_error.mass, 4, "kg"));
  const char* axis[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a)
    fmt::print("  com {}      {}   ({} frame)\n", axis[a],
               value_text(r.value.com[a], r.standard_error.com[a], 5, "m"), frame);
  if (r.inertia) {
    const char* names[6] = {"xx", "yy", "zz", "xy", "xz", "yz"};
    for (int a = 0; a < 6; ++a) {
      fmt::print("  inertia {}  {}   (about the com)\n", names[a],
                 value_text(r.value.inertia[a], r.standard_error.inertia[a], 5, "kg·m²"));
    }
  }
  for (const UnobservedDirections& u : r.unobserved) {
    std::string names;
    for (int i : u.confounded)
      names += (names.empty() ? "" : ", ") +
               std::string(payload_parameter_symbols()[static_cast<std::size_t>(i)]);
    fmt::print("  {}: {}\n", names, u.reason);
  }
  fmt::print("  physical consistency: {}", r.physical.consistent ? "ok" : "VIOLATED");
  if (!r.physical.checked.empty()) {
    std::string c;
    for (const std::string& s : r.physical.checked) c += (c.empty() ? "" : ", ") + s;
    fmt::print(" (checked {})", c);
  }
  fmt::print("\n");
  for (const std::string& v : r.physical.violations) fmt::print("    {}\n", v);
}

/// --poses-out: the poses as CSV (pose,q1,..,qn) after two comment lines.
std::string poses_csv(const PayloadOptions& o, const RobotModel& model, const PoseSelection& sel) {
  std::string csv = fmt::format(
      "# ident payload --poses {}: greedy D-optimal poses for [m, m c], robot {}, seed {}\n",
      o.poses, model.robot_yaml_path(), o.seed);
  csv += fmt::format(
      "# condition number (column-scaled): {:.4g}; median of 50 random {}-pose sets: {:.4g}\n",
      sel.final_condition, o.poses, sel.random_condition);
  csv += "pose";
  for (int j = 0; j < model.dof(); ++j) csv += fmt::format(",q{}", j + 1);
  csv += "\n";
  for (std::size_t i = 0; i < sel.poses.size(); ++i) {
    csv += fmt::format("{}", i + 1);
    for (int j = 0; j < model.dof(); ++j) csv += fmt::format(",{:.6f}", sel.poses[i][j]);
    csv += "\n";
  }
  return csv;
}

int run_poses(const PayloadOptions& o, const RobotModel& model) {
  PoseSelectionOptions po;
  po.poses = o.poses;
  po.candidates = o.candidates;
  po.seed = o.seed;
  po.range = o.pose_range;
  if (o.candidates < o.poses)
    throw InputError(
        fmt::format("--candidates {}: must be at least --poses {}", o.candidates, o.poses));
  if (!o.friction.empty()) {
    const FrictionFile f = read_friction_yaml(o.friction);
    if (static_cast<int>(f.joints.size()) == model.dof()) {
      po.sigma = default_torque_sigma(model);
      for (int j = 0; j < model.dof(); ++j) {
        const JointFriction& jf = f.joints[static_cast<std::size_t>(j)];
        if (jf.has_fit && std::isfinite(jf.fit.rms) && jf.fit.rms > 0.0) po.sigma[j] = jf.fit.rms;
      }
    }
  }
  const PoseSelection sel = select_payload_poses(model, po);
  const int n = model.dof();
  fmt::print(
      "{} poses for the payload's [m, m c] on {} (greedy D-optimal from {} random candidates in "
      "{:g} % of the joint ranges, seed {}):\n",
      o.poses, model.robot_yaml_path(), o.candidates, 100.0 * o.pose_range, o.seed);
  std::string head = fmt::format("{:>4}", "pose");
  for (int j = 0; j < n; ++j) head += fmt::format(" {:>8}", fmt::format("q{}", j + 1));
  fmt::print("{}  {:>10}\n", head, "condition");
  for (std::size_t i = 0; i < sel.poses.size(); ++i) {
    std::string line = fmt::format("{:>4}", i + 1);
    for (int j = 0; j < n; ++j) line += fmt::format(" {:>8.4f}", sel.poses[i][j]);
    fmt::print("{}  {:>10.4g}\n", line, sel.condition[i]);
  }
  fmt::print(
      "condition number (column-scaled) of all {}: {:.4g}; median of 50 random {}-pose sets: "
      "{:.4g}\n",
      o.poses, sel.final_condition, o.poses, sel.random_condition);
  fmt::print(
      "record a slow move through each pose with a rest of ~2 s there (every joint moving between "
      "poses); check every pose for\n"
      "reachability and collisions in your cell first\n");
  if (!o.poses_out.empty()) {
    std::vector<std::string> inputs = {o.robot};
    if (!o.friction.empty()) inputs.push_back(o.friction);
    OutputSet outputs(inputs);
    outputs.add(o.poses_out, poses_csv(o, model, sel));
    outputs.commit();
    fmt::print("written to {}\n", o.poses_out);
  }
  return 0;
}

/// The fit options from the flags, checked; `both` receives --method both (the dynamic fit
/// written, the static one as its cross-check).
PayloadFitOptions fit_options(const PayloadOptions& o, int n, bool& both) {
  PayloadFitOptions fo;
  fo.solver = flag_enum<FitMethod>("--loss", o.solver);
  const PayloadMethodChoice method = flag_enum<PayloadMethodChoice>("--method", o.method);
  both = method == PayloadMethodChoice::kBoth;
  fo.method =
      method == PayloadMethodChoice::kStatic ? PayloadMethod::kStatic : PayloadMethod::kDynamic;
  if (!o.gain.empty()) {
    if (o.gain.size() != 1 && o.gain.size() != static_cast<std::size_t>(n)) {
      throw InputError(
          fmt::format("--gain: expected 1 or {} values (one per joint), got {}", n, o.gain.size()));
    }
    fo.gain =
        Eigen::Map<const Eigen::VectorXd>(o.gain.data(), static_cast<Eigen::Index>(o.gain.size()));
  }
  auto positive = [](const char* flag, double v) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw InputError(fmt::format("{}: must be finite and > 0, got {}", flag, v));
  };
  if (!(o.min_speed >= 0.0) || !std::isfinite(o.min_speed))
    throw InputError(fmt::format("--min-speed: must be finite and >= 0, got {}", o.min_speed));
  positive("--slow-velocity", o.slow_velocity);
  positive("--slow-acceleration", o.slow_acceleration);
  positive("--max-com-radius", o.max_com_radius);
  positive("--min-pose-rest", o.min_rest);
  if (!(o.max_condition > 1.0))
    throw InputError(fmt::format("--max-condition: must be > 1, got {}", o.max_condition));
  if (!(o.max_condition_inertia > 1.0))
    throw InputError(
        fmt::format("--max-condition-inertia: must be > 1, got {}", o.max_condition_inertia));
  fo.inertia = o.inertia;
  fo.min_speed = o.min_speed;
  fo.slow_velocity = o.slow_velocity;
  fo.slow_acceleration = o.slow_acceleration;
  fo.max_condition = o.max_condition;
  fo.max_condition_inertia = o.max_condition_inertia;
  fo.max_com_radius = o.max_com_radius;
  fo.weights = !o.no_weights;
  fo.min_rest = o.min_rest;
  for (const std::string& e : o.exclude) fo.exclude.push_back(parse_time_segment(e));
  return fo;
}

/// The fit that is written and, with --method both, the static fit as its cross-check.
struct PayloadFits {
  PayloadFitResult main;
  std::optional<PayloadFitResult> cross;
  [[nodiscard]] const PayloadFitResult* cross_check() const { return cross ? &*cross : nullptr; }
};

PayloadFits run_fits(const RobotModel& model, const std::vector<Log>& logs,
                     const FrictionFile& friction, const PayloadFitOptions& fo, bool both) {
  PayloadFits fits{fit_payload(model, logs, friction, fo), std::nullopt};
  if (both) {
    PayloadFitOptions so = fo;
    so.method = PayloadMethod::kStatic;
    fits.cross = fit_payload(model, logs, friction, so);
  }
  return fits;
}

/// --report and --metrics as (path, contents), made before anything is written (all outputs
/// commit together); `evals` receives the per-log evaluations they are made of.
std::vector<std::pair<std::string, std::string>> report_and_metrics(
    const PayloadOptions& o, const RobotModel& model, const FrictionFile& friction,
    const PayloadFits& fits, const std::vector<Log>& logs,
    std::vector<report::PayloadLogEvaluation>& evals) {
  std::vector<std::pair<std::string, std::string>> staged;
  if (o.report.empty() && o.metrics.empty()) return staged;
  std::vector<const Log*> lp;
  for (const Log& l : logs) lp.push_back(&l);
  evals = report::evaluate_payload_logs(model, friction, fits.main, lp);
  std::string why;
  RobotModel loaded = model;
  report::payload_model(model, fits.main, loaded, why);
  if (!o.report.empty()) {
    report::PayloadReportInputs ri;
    ri.model = &model;
    ri.friction = &friction;
    ri.result = &fits.main;
    ri.cross_check = fits.cross_check();
    ri.logs = lp;
    ri.note = why;
    ri.max_condition = o.max_condition;
    ri.max_condition_inertia = o.max_condition_inertia;
    ri.provenance.command = o.command;
    ri.provenance.version = o.version;
    ri.provenance.add_input("robot", o.robot);
    ri.provenance.add_input("friction", o.friction);
    if (!o.columns.empty()) ri.provenance.add_input("columns", o.columns);
    for (const std::string& path : o.logs) ri.provenance.add_input("log", path);
    staged.emplace_back(o.report, report::format_payload_report(ri, evals));
  }
  if (!o.metrics.empty())
    staged.emplace_back(o.metrics, report::format_payload_metrics_yaml(model, friction, o.friction,
                                                                       fits.main, evals));
  return staged;
}

/// payload.yaml and the staged outputs, committed together (checked against the inputs first).
void write_outputs(const PayloadOptions& o, const RobotModel& model, const PayloadFits& fits,
                   std::vector<std::pair<std::string, std::string>> staged) {
  PayloadFile file = payload_file(model, fits.main, fits.cross_check());
  file.robot = o.robot;
  file.friction = o.friction;
  file.logs = o.logs;
  std::vector<std::string> inputs = o.logs;
  inputs.push_back(o.robot);
  inputs.push_back(o.friction);
  if (!o.columns.empty()) inputs.push_back(o.columns);
  OutputSet outputs(inputs);  // checked (folder, inputs) before it is written
  outputs.add(o.out, format_payload_yaml(file));
  for (auto& [path, text] : staged) outputs.add(path, std::move(text));
  outputs.commit();
}

/// "static - dynamic: mass ..." (--method both, both masses finite).
void print_cross_check(const PayloadFitResult& main, const PayloadFitResult& cross) {
  if (!std::isfinite(main.value.mass) || !std::isfinite(cross.value.mass)) return;
  const double dm = cross.value.mass - main.value.mass;
  const double sm = std::hypot(main.standard_error.mass, cross.standard_error.mass);
  fmt::print("static - dynamic: mass {:+.4f} kg ({:+.2f} %, {:.1f} sigma)", dm,
             main.value.mass != 0.0 ? 100.0 * dm / main.value.mass : 0.0,
             sm > 0.0 ? std::abs(dm) / sm : 0.0);
  if (main.value.com.allFinite() && cross.value.com.allFinite())
    fmt::print(", com {:.2f} mm apart", 1000.0 * (cross.value.com - main.value.com).norm());
  fmt::print("\n");
}

/// The rest poses found (checked against the estimate, not fitted).
void print_rest_poses(const RestPoseCheck& rc) {
  if (rc.poses.empty()) return;
  fmt::print(
      "rest poses: {} (not fitted: at rest the friction is an unknown holding torque up to "
      "tau_s)\n",
      rc.poses.size());
  if (rc.checked > 0) {
    fmt::print(
        "  holding friction implied by the estimate within +-tau_s at {} of {} joint-poses (max "
        "{:.2f} tau_s)\n",
        rc.within_band, rc.checked, rc.max_ratio);
  }
  if (rc.rest_only_available) {
    fmt::print(
        "  rest poses alone, |holding friction| <= tau_s: mass {:.3f} kg, worst-case error "
        "±{:.3f} kg (condition {:.3g}); not used\n",
        rc.rest_only[0], rc.rest_only_bound[0], rc.rest_only_condition);
  }
}

/// The stdout summary: header line, each fit, the cross-check, rest poses, rows per joint.
void print_summary(const PayloadOptions& o, const RobotModel& model, const FrictionFile& friction,
                   std::size_t log_count, const PayloadFits& fits) {
  const PayloadFitResult& main = fits.main;
  std::string k = fmt::format("{:g}", main.gain[0]);
  if ((main.gain.array() != main.gain[0]).any()) {
    k.clear();
    for (Eigen::Index j = 0; j < main.gain.size(); ++j)
      k += fmt::format("{}{:g}", j ? "," : "", main.gain[j]);
  }
  fmt::print("payload on '{}': {} log(s), friction {} (model {}), K = {} 1/s -> {}\n",
             model.tip_link(), log_count, o.friction, to_string(friction.model), k, o.out);
  print_result(main, model.tip_link());
  if (fits.cross) {
    print_result(*fits.cross, model.tip_link());
    print_cross_check(main, *fits.cross);
  }
  print_rest_poses(main.rest);
  fmt::print("per joint ({}): ", to_string(main.method));
  for (int j = 0; j < model.dof(); ++j) {
    const JointRows& jr = main.joints[static_cast<std::size_t>(j)];
    fmt::print("{}j{} {} rows / {} segments, rms {:.3g} N·m", j ? "; " : "", j + 1, jr.rows,
               jr.segments, jr.rms);
  }
  fmt::print(
      "\nstandard errors: least squares x {:.2f} for the filtered residual's correlation "
      "(docs/payload.md §3)\n",
      main.stderr_inflation);
}

}  // namespace

int run_payload(const PayloadOptions& o) {
  const RobotModel model = RobotModel::load(o.robot);
  if (o.poses > 0) return run_poses(o, model);
  if (o.friction.empty())
    throw UsageError(
        "--friction is required (friction.yaml from 'ident friction' on payload-free logs)");
  if (o.logs.empty())
    throw UsageError("--log is required: at least one log with the payload on the tip");
  if (o.out.empty()) throw UsageError("--out is required: the payload.yaml to write");
  bool both = false;
  const PayloadFitOptions fo = fit_options(o, model.dof(), both);

  const FrictionFile friction = read_friction_yaml(o.friction);
  warn_read_options(friction, o.friction,
                    {o.columns, o.skip_rows, o.allow_nan, o.drop_invalid_rows});
  const LogInput input(model, o.columns, o.allow_nan, o.skip_rows, o.drop_invalid_rows);
  std::vector<Log> logs;
  Progress progress;
  for (const std::string& path : o.logs) {
    progress.stage(reading(path, logs.size(), o.logs.size()));
    logs.push_back(input.read(path));
  }
  Notes notes;
  notes.set_logs(o.logs);
  for (const Log& l : logs) notes.add_dropped_rows(l);

  progress.stage("fitting the payload on " + logs_text(logs));
  const PayloadFits fits = run_fits(model, logs, friction, fo, both);
  std::vector<report::PayloadLogEvaluation> evals;
  progress.stage(o.report.empty() && o.metrics.empty() ? "writing" : "evaluating and writing");
  write_outputs(o, model, fits, report_and_metrics(o, model, friction, fits, logs, evals));
  progress.clear();
  for (const std::string& note : fits.main.notes) notes.add(note);
  if (fits.cross) {
    for (const std::string& note : fits.cross->notes) notes.add(note, " (static)");
  }

  print_summary(o, model, friction, logs.size(), fits);
  if (!evals.empty()) fmt::print("{}", report::format_payload_fit_summary(friction, evals));
  if (!o.report.empty()) fmt::print("report -> {}\n", o.report);
  if (!o.metrics.empty()) fmt::print("metrics -> {}\n", o.metrics);
  notes.print();
  return 0;
}

}  // namespace ident::app
