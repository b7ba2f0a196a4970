// `ident excite`: design an excitation trajectory (traj.csv + traj.yaml), or score a log with
// --check (docs/excite.md). Thin: options -> library -> summary.

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "commands.hpp"
#include "ident/core/atomic_file.hpp"
#include "ident/core/error.hpp"
#include "ident/excite/design.hpp"
#include "ident/excite/excite_report.hpp"
#include "ident/excite/urscript.hpp"
#include "ident/excite/information.hpp"
#include "ident/excite/limits.hpp"
#include "ident/model/robot_model.hpp"
#include "log_input.hpp"
#include "notes.hpp"

namespace ident::app {
namespace {

using namespace ident::excite;

std::string yaml_path_beside(const std::string& csv) {
  const std::string ext = ".csv";
  if (csv.size() > ext.size() && csv.compare(csv.size() - ext.size(), ext.size(), ext) == 0)
    return csv.substr(0, csv.size() - ext.size()) + ".yaml";
  return csv + ".yaml";
}

std::string joined(const std::vector<int>& v) {
  std::string s;
  for (int x : v) s += fmt::format("{}{}", s.empty() ? "" : " ", x);
  return s;
}

// log det F grows by p log c when the data are repeated c times: the per-sample figure,
// log det (F / K), the information of an average sample, compares logs of different lengths and
// rates (for the same torque noise per sample).
void print_information(const InformationReport& r, const char* what, double seconds) {
  const double per_sample =
      r.log_det - static_cast<double>(r.names.size()) * std::log(static_cast<double>(r.samples));
  fmt::print(
      "{}: log det F {:.3f} ({:.3f} per sample), condition {:.4g}, rank {}/{}, "
      "{} samples over {:.1f} s\n",
      what, r.log_det, per_sample, r.condition, r.rank, r.names.size(), r.samples, seconds);
}

void print_parameters(const InformationReport& r, double noise) {
  fmt::print("expected 1-sigma per parameter (white torque noise {:g} of torque_limit):\n", noise);
  for (std::size_t i = 0; i < r.names.size(); ++i) {
    const double s = r.stddev[static_cast<Eigen::Index>(i)];
    if (std::isnan(s))
      fmt::print("  {:<18} NOT IDENTIFIED\n", r.names[i]);
    else
      fmt::print("  {:<18} {:.4g}\n", r.names[i], s);
  }
  if (!r.breakaways.empty()) fmt::print("breakaway events per joint: {}\n", joined(r.breakaways));
  if (r.unidentified.empty())
    fmt::print("every parameter identified\n");
  else {
    std::string s;
    for (const auto& n : r.unidentified) s += (s.empty() ? "" : ", ") + n;
    fmt::print("unidentified ({}): {}\n", r.unidentified.size(), s);
  }
}

}  // namespace

int run_excite(const ExciteOptions& o) {
  ParameterSet set;
  if (!parse_parameter_set(o.for_set, set))
    throw UsageError(
        fmt::format("--for: expected a comma-separated list of friction, payload, "
                    "dynamics, got '{}'",
                    o.for_set));
  const RobotModel model = RobotModel::load(o.robot);
  LimitOptions lo;
  lo.margin = o.margin;
  lo.velocity = o.velocity_limit;
  lo.acceleration = o.acceleration_limit;
  lo.start = o.start;
  InformationOptions io;
  io.noise = o.noise;
  io.deadband = o.deadband;

  if (!o.check.empty()) {
    // Velocity limits only set the friction columns' units: the URDF's, or 1 rad/s.
    io.velocity_limit = Eigen::VectorXd::Ones(model.dof());
    for (int j = 0; j < model.dof(); ++j) {
      const auto& v = model.bodies()[static_cast<std::size_t>(j)].velocity_limit;
      if (v && *v > 0.0) io.velocity_limit[j] = *v;
    }
    if (!o.velocity_limit.empty()) io.velocity_limit = make_limits(model, lo).velocity;
    InformationModel info(model, set, io);
    LogInput input(model, o.columns, o.allow_nan, o.skip_rows, o.drop_invalid_rows);
    const Log log = input.read(o.check);
    Notes notes;
    notes.add_dropped_rows(log);
    const InformationReport r = info.score(log);
    fmt::print("check {} for {}\n", o.check, to_string(set));
    print_information(r, "criterion", log.t.back() - log.t.front());
    print_parameters(r, o.noise);
    notes.print();
    return 0;
  }

  if (o.out.empty()) throw UsageError("--out is required (or --check LOG)");
  if (!o.urscript.empty() && model.dof() != 6)
    throw UsageError(
        fmt::format("--urscript: a UR arm has 6 joints, {} has {}", o.robot, model.dof()));
  const Limits limits =
      make_limits(model, lo);  // impossible limits: one-line error, nothing written
  io.velocity_limit = limits.velocity;
  InformationModel info(model, set, io);
  DesignOptions d;
  d.duration = o.duration;
  d.harmonics = o.harmonics;
  d.base_frequency = o.base_frequency;
  d.rate = o.rate;
  d.seed = o.seed;
  d.starts = o.starts;
  d.max_evaluations = o.max_evaluations;
  const bool tty = isatty(fileno(stderr)) != 0;
  if (tty) d.progress = [](const std::string& line) { fmt::print(stderr, "\r{:<100}", line); };
  const DesignResult r = design_excitation(model, limits, info, d);
  if (tty) fmt::print(stderr, "\r{:<100}\r", "");

  const Excitation& e = r.trajectory;
  const TrajectorySamples s = sample(e, o.rate);
  std::string extra = fmt::format(
      "design:\n  for: {}\n  seed: {}\n  rate: {:g}\n  log_det: {:.6g}\n  condition: {:.6g}\n"
      "  random_start_log_det: {:.6g}\n  random_start_condition: {:.6g}\n  seconds: {:.3g}\n",
      to_string(set), o.seed, o.rate, r.report.log_det, r.report.condition, r.random_report.log_det,
      r.random_report.condition, r.seconds);
  OutputSet outs({o.robot});
  if (!o.report.empty()) {
    ExciteReportInputs ri;
    ri.model = &model;
    ri.limits = &limits;
    ri.result = &r;
    ri.for_set = to_string(set);
    ri.noise = o.noise;
    ri.rate = o.rate;
#ifdef IDENT_VERSION
    ri.provenance.version = IDENT_VERSION;
#endif
    ri.provenance.add_input("robot", o.robot);
    outs.add(o.report, format_excite_report(ri));
  }
  if (!o.urscript.empty()) {
    UrscriptOptions uo;
    uo.comment = fmt::format("written by ident excite for {} ({}), seed {}", o.robot,
                             to_string(set), o.seed);
    outs.add(o.urscript, format_urscript(e, uo));
  }
  outs.add(o.out, format_trajectory_csv(s));
  outs.add(yaml_path_beside(o.out), format_trajectory_yaml(e, extra));
  if (!o.write_random.empty()) {
    const std::string random_extra = fmt::format(
        "design:\n  for: {}\n  seed: {}\n  rate: {:g}\n  best_random_start: true\n"
        "  log_det: {:.6g}\n  condition: {:.6g}\n",
        to_string(set), o.seed, o.rate, r.random_report.log_det, r.random_report.condition);
    outs.add(o.write_random, format_trajectory_csv(sample(r.random, o.rate)));
    outs.add(yaml_path_beside(o.write_random), format_trajectory_yaml(r.random, random_extra));
  }
  outs.commit();

  fmt::print(
      "excite: {} joints for {}: {:g} s = {} periods of {:.4g} Hz ({} harmonics) + "
      "{} rest-to-motion moves\n",
      model.dof(), to_string(set), e.duration, e.periods, e.fourier.base_frequency,
      e.fourier.harmonics(), e.moves.size());
  print_information(r.report, "designed", e.duration);
  print_information(r.random_report, "best random start", e.duration);
  print_parameters(r.report, o.noise);
  fmt::print("limits used (max over rows, fraction of each joint's limit):\n");
  for (int j = 0; j < model.dof(); ++j)
    fmt::print(
        "  joint {}: position to within {:.3f} rad of its limit, velocity {:.3f}, "
        "acceleration {:.3f}, torque {:.3f}\n",
        j + 1, -r.use.position_excess[j], r.use.velocity[j], r.use.acceleration[j],
        r.use.torque[j]);
  for (const auto& n : r.notes) fmt::print("note: {}\n", n);
  fmt::print("design time {:.1f} s ({} starts, {} evaluations)\n", r.seconds, o.starts,
             r.evaluations);
  fmt::print("wrote {} ({} rows) and {}\n", o.out, s.size(), yaml_path_beside(o.out));
  if (!o.write_random.empty())
    fmt::print("wrote {} and {} (the best random start)\n", o.write_random,
               yaml_path_beside(o.write_random));
  if (!o.report.empty()) fmt::print("wrote {}\n", o.report);
  if (!o.urscript.empty()) fmt::print("wrote {} (URScript, servoj every 2 ms)\n", o.urscript);
  return 0;
}

}  // namespace ident::app
