// `ident friction`: robot + logs -> friction.yaml (docs/formats.md, docs/cli.md). Thin: options ->
// library.

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <cstdio>

#include "flag_enum.hpp"
#include "friction_options.hpp"
#include "ident/core/error.hpp"
#include "ident/excite/information.hpp"
#include "ident/fit/evaluate.hpp"
#include "ident/fit/friction_fit.hpp"
#include "ident/core/memory.hpp"
#include "ident/fit/residual_envelope.hpp"
#include "ident/fit/term_selection.hpp"
#include "ident/observe/friction_yaml.hpp"
#include "ident/core/atomic_file.hpp"
#include "ident/report/friction_report.hpp"
#include "commands.hpp"
#include "log_input.hpp"
#include "notes.hpp"
#include "progress.hpp"
#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/model/robot_model.hpp"

namespace ident::app {
namespace {

std::string cell(double v, int width, int precision = 4) {
  if (std::isnan(v)) return fmt::format("{:>{}}", "-", width);
  return fmt::format("{:>{}.{}g}", v, width, precision);
}

/// The residual envelope of the fit logs (ident/fit/residual_envelope.hpp) into every joint of
/// `file`; the --exclude segments stay out as in the fit.
EnvelopeResult add_envelope(const RobotModel& model, const std::vector<Log>& logs,
                            const FrictionFitOptions& fo, double quantile, FrictionFile& file) {
  if (!(quantile >= 0.5 && quantile <= 1.0))
    throw InputError(fmt::format("--envelope-quantile: must be in [0.5, 1], got {}", quantile));
  EnvelopeOptions eo;
  eo.quantile = quantile;
  eo.exclude = fo.exclude;
  std::vector<const Log*> ptrs;
  for (const Log& l : logs) ptrs.push_back(&l);
  EnvelopeResult env = residual_envelope(model, file, ptrs, eo);
  for (std::size_t j = 0; j < file.joints.size(); ++j) file.joints[j].envelope = env.joints[j];
  return env;
}

/// One line per joint: rest bound, then each speed bin's bound with its upper edge.
void print_envelope(const FrictionFile& file, const EnvelopeResult& env) {
  if (env.joints.empty()) return;
  fmt::print(
      "residual envelope (|tau_ext| quantile {} of the fit logs, N·m): rest | moving "
      "bound (up to |dq| rad/s) ...\n",
      env.joints.front().quantile);
  for (std::size_t j = 0; j < env.joints.size(); ++j) {
    const ResidualEnvelope& e = env.joints[j];
    std::string moving;
    for (Eigen::Index b = 0; b < e.moving.size(); ++b)
      moving += fmt::format(" {:.3g} ({:.3g})", e.moving[b], e.speed[b]);
    fmt::print("{:>2} {:<20} {} |{}{}\n", j + 1, file.joints[j].name, cell(e.rest, 8, 3),
               moving.empty() ? " -" : moving,
               env.screened[j] ? fmt::format("   ({} samples screened out)", env.screened[j])
                               : std::string());
  }
}

/// The terms' parameters per joint (and side): Stribeck v_s (stderr) and the events' static
/// friction for comparison, T_ref and the temperature coefficients, mu.
void print_terms(const FrictionFitResult& res, const FrictionFitOptions& fo) {
  const bool asym = fo.model == FrictionModelType::kAsymmetric;
  const FrictionTerms& t = fo.terms;
  std::string head = fmt::format("terms ({}):\n{:>2} {:<20} {:>4}",
                                 fmt::join(friction_term_names(t), ", "), "j", "name", "side");
  if (t.stribeck) head += fmt::format(" {:>9} {:>9} {:>11}", "v_s", "+-", "static(ev)");
  if (t.temperature)
    head += fmt::format(" {:>6} {:>10} {:>10} {:>10} {:>10} {:>10} {:>12}", "T_ref", "dC/dT",
                        "dS/dT", "db1/dT", "db2/dT", "db3/dT", "T range");
  if (t.load) head += fmt::format(" {:>9}", "mu");
  fmt::print("{}\n", head);
  for (std::size_t j = 0; j < res.file.joints.size(); ++j) {
    const JointFriction& jf = res.file.joints[j];
    const JointFitDetail& d = res.joints[j];
    for (int side = 0; side < (asym ? 2 : 1); ++side) {
      const FrictionSide& s = side == 0 ? jf.params.positive : jf.params.negative;
      const FrictionSide* se = jf.standard_error ? (side == 0 ? &jf.standard_error->positive
                                                              : &jf.standard_error->negative)
                                                 : nullptr;
      std::string line = fmt::format("{:>2} {:<20} {:>4}", j + 1, side == 0 ? jf.name : "",
                                     asym ? (side == 0 ? "+" : "-") : "");
      if (t.stribeck) {
        const double ev = d.static_events.size() > side ? d.static_events[side] : NAN;
        line +=
            fmt::format(" {} {} {}", cell(s.stribeck_velocity > 0.0 ? s.stribeck_velocity : NAN, 9),
                        cell(se ? se->stribeck_velocity : NAN, 9, 2), cell(ev, 11));
      }
      if (t.temperature) {
        const FrictionCoefficients& c = s.temperature;
        line += fmt::format(
            " {} {} {} {} {} {} {:>12}", cell(jf.params.reference_temperature, 6),
            cell(c.coulomb, 10, 3), cell(c.static_friction, 10, 3), cell(c.viscous[0], 10, 3),
            cell(c.viscous[1], 10, 3), cell(c.viscous[2], 10, 3),
            std::isnan(d.temperature_min)
                ? std::string("-")
                : fmt::format("{:.1f}..{:.1f}", d.temperature_min, d.temperature_max));
      }
      if (t.load) line += fmt::format(" {}", cell(s.load, 9, 3));
      fmt::print("{}\n", line);
    }
  }
}

/// The header line and the parameter table: one row per joint (and side), then its parameters
/// that are not identifiable, with the reason.
void print_parameters(const FrictionFitResult& res, const FrictionFitOptions& fo,
                      std::size_t n_logs, const std::string& out) {
  const bool asym = fo.model == FrictionModelType::kAsymmetric;
  fmt::print("friction model '{}'{}, fit {}, {} regressor, source {}, {} log(s) -> {}\n",
             to_string(fo.model),
             fo.terms.any() ? fmt::format(" + {}", fmt::join(friction_term_names(fo.terms), ", "))
                            : std::string(),
             to_string(fo.method), to_string(fo.regressor), to_string(fo.source), n_logs, out);
  fmt::print("{:>2} {:<20} {:>4} {:>9} {:>9} {:>10} {:>10} {:>10} {:>8} {:>7} {:>6} {:>8} {}\n",
             "j", "name", "side", "coulomb", "static", "b1", "b2", "b3", "rms", "r2", "events",
             "eps", "identifiable");
  for (std::size_t j = 0; j < res.file.joints.size(); ++j) {
    const JointFriction& jf = res.file.joints[j];
    for (int side = 0; side < (asym ? 2 : 1); ++side) {
      const FrictionSide& s = side == 0 ? jf.params.positive : jf.params.negative;
      fmt::print("{:>2} {:<20} {:>4} {} {} {} {} {} {} {} {:>6} {} {}\n", j + 1,
                 side == 0 ? jf.name : "", asym ? (side == 0 ? "+" : "-") : "", cell(s.coulomb, 9),
                 cell(s.static_friction, 9), cell(s.viscous[0], 10), cell(s.viscous[1], 10),
                 cell(s.viscous[2], 10), cell(jf.fit.rms, 8, 3), cell(jf.fit.r2, 7, 3),
                 jf.fit.breakaway_events,
                 cell(res.file.velocity_deadband[static_cast<Eigen::Index>(j)], 8, 2),
                 side == 0 ? (jf.fit.identifiable ? "yes" : "no") : "");
    }
    for (const auto& [param, reason] : jf.not_identifiable)
      fmt::print("     {}: not identifiable: {}\n", param, reason);
  }
}

/// The fit's options from the command line, every value checked (InputError naming the flag).
FrictionFitOptions fit_options(const FrictionOptions& o, int n) {
  FrictionFitOptions fo;
  fo.model = flag_enum<FrictionModelType>("--friction-model", o.model);
  fo.method = flag_enum<FitMethod>("--method", o.method);
  fo.regressor = flag_enum<RegressorKind>("--regressor", o.regressor);
  fo.observer.discretization = flag_enum<Discretization>("--discretization", o.discretization);
  fo.rest = flag_enum<RestSamples>("--rest", o.rest);
  fo.observer_velocity = flag_enum<ObserverVelocity>("--observer-velocity", o.observer_velocity);
  fo.regressor_velocity =
      flag_enum<RegressorVelocity>("--regressor-velocity", o.regressor_velocity);
  if (!(o.velocity_window > 0.0) || !std::isfinite(o.velocity_window)) {
    throw InputError(
        fmt::format("--velocity-window: must be finite and > 0 (s), got {}", o.velocity_window));
  }
  fo.velocity_window = o.velocity_window;
  fo.despike = flag_enum<OnOff>("--despike", o.despike) == OnOff::kOn;
  fo.auto_exclude = o.auto_exclude;
  fo.observer.torque_timing = flag_enum<TorqueTiming>("--torque-timing", o.torque_timing);
  fo.source = flag_enum<FrictionSource>("--source", o.source);
  if (o.gain.size() != 1 && o.gain.size() != static_cast<std::size_t>(n)) {
    throw InputError(
        fmt::format("--gain: expected 1 or {} values (one per joint), got {}", n, o.gain.size()));
  }
  for (double k : o.gain) {
    if (!(k > 0.0) || !std::isfinite(k))
      throw InputError(fmt::format("--gain: K must be finite and > 0 (1/s), got {}", k));
  }
  fo.observer.gain =
      Eigen::Map<const Eigen::VectorXd>(o.gain.data(), static_cast<Eigen::Index>(o.gain.size()));
  fo.deadband = Eigen::Map<const Eigen::VectorXd>(o.deadband.data(),
                                                  static_cast<Eigen::Index>(o.deadband.size()));
  fo.offset = o.offset;
  fo.terms = parse_friction_terms(o.terms);
  if (!std::isnan(o.reference_temperature)) {
    if (!std::isfinite(o.reference_temperature))
      throw InputError(fmt::format("--reference-temperature: must be finite (°C), got {}",
                                   o.reference_temperature));
    if (!fo.terms.temperature)
      throw InputError("--reference-temperature: needs --terms temperature");
    fo.reference_temperature = o.reference_temperature;
  }
  for (const std::string& e : o.exclude) fo.exclude.push_back(parse_time_segment(e));
  if (!(o.lookahead > 0.0))
    throw InputError(fmt::format("--lookahead: must be > 0 s, got {}", o.lookahead));
  if (!(o.min_rest > 0.0))
    throw InputError(fmt::format("--min-rest: must be > 0 s, got {}", o.min_rest));
  fo.lookahead = o.lookahead;
  fo.breakaway.min_rest = o.min_rest;
  return fo;
}

}  // namespace

int run_friction(const FrictionOptions& o) {
  const RobotModel model = RobotModel::load(o.robot);
  const int n = model.dof();
  if (o.logs.empty()) throw InputError("--log: at least one log is needed");
  if (o.out.empty()) throw InputError("--out: an output file is needed");

  const FrictionFitOptions fo = fit_options(o, n);

  const LogInput input(model, o.columns, o.allow_nan, o.skip_rows, o.drop_invalid_rows);
  Notes notes;
  Progress progress;
  std::vector<Log> logs;
  for (const std::string& path : o.logs) {
    progress.stage(reading(path, logs.size(), o.logs.size()));
    logs.push_back(input.read(path));
    if (fo.source == FrictionSource::kTorqueSensor && !logs.back().has_tau_j) {
      throw InputError(
          fmt::format("{}: --source torque_sensor needs joint torque columns tau_j1..tau_j{} (map "
                      "them with --columns if they have other names)",
                      path, n));
    }
  }

  progress.stage("fitting friction on " + logs_text(logs));
  FrictionFitResult res = fit_friction(model, logs, fo);
  release_free_memory();  // the fit's working memory, before the envelope's (performance.md)
  progress.stage("residual envelope of the fit logs (the default detection thresholds)");
  res.file.read = LogReadOptions{o.columns, o.skip_rows, o.allow_nan, o.drop_invalid_rows};
  res.file.robot = o.robot;
  const EnvelopeResult envelope = add_envelope(model, logs, fo, o.envelope_quantile, res.file);
  std::vector<std::string> inputs = o.logs;
  inputs.push_back(o.robot);
  if (!o.columns.empty()) inputs.push_back(o.columns);
  for (const auto& p : o.validate) inputs.push_back(p);
  if (!o.report.empty() && (o.report == o.out || o.report == o.metrics))
    throw UsageError("--report must differ from --out and --metrics");
  if (!o.metrics.empty() && o.metrics == o.out)
    throw UsageError("--metrics must differ from --out");

  // Everything is computed before anything is written: a failure leaves no partial output.
  std::vector<Log> vlogs;
  for (const std::string& path : o.validate) {
    progress.stage(reading(path, vlogs.size(), o.validate.size()));
    vlogs.push_back(input.read(path));
  }
  for (const Log& l : logs) notes.add_dropped_rows(l);
  for (const Log& l : vlogs) notes.add_dropped_rows(l);
  if (fo.terms.temperature) {
    for (const Log& l : vlogs) {
      if (!l.has_temperature)
        notes.add(
            fmt::format("{}: no temperature columns: the temperature term is evaluated at "
                        "each joint's reference temperature",
                        l.path));
    }
  }
  std::vector<const Log*> fit_logs, held_out;
  for (const Log& l : logs) fit_logs.push_back(&l);
  for (const Log& l : vlogs) held_out.push_back(&l);
  const bool evaluate = !o.validate.empty() || !o.report.empty() || !o.metrics.empty();
  if (evaluate) progress.stage("evaluating the fit on its logs and the held-out ones");
  const std::vector<report::LogEvaluation> evals =
      evaluate ? report::evaluate_logs(model, res.file, fit_logs, held_out,
                                       EvaluateOptions{fo.lookahead, 5.0})
               : std::vector<report::LogEvaluation>{};
  // Model selection help: with terms and held-out logs, how much each term lowers the error.
  TermSelection selection;
  const bool select = fo.terms.any() && !held_out.empty();
  if (select) {
    progress.stage("comparing the friction terms on the held-out logs");
    selection = compare_terms(model, logs, held_out, fo, res.file);
  }
  const auto trust = assess_friction(res.file, speeds_seen(fit_logs), velocity_limits(model));
  std::vector<std::string> scores;  // --score: ident excite --check's line per fit log
  if (o.score) {
    progress.stage("scoring the fit logs' excitation");
    excite::ParameterSet set;
    set.friction = true;
    scores = excite::check_summaries(model, logs, set);
  }
  std::string html;
  if (!o.report.empty()) {
    report::FrictionReportInputs ri;
    ri.trust = trust;
    ri.model = &model;
    ri.friction = res.file;
    ri.fit_logs = fit_logs;
    ri.heldout_logs = held_out;
    ri.fit = &res;
    ri.lookahead = fo.lookahead;
    if (select) ri.term_selection = &selection;
    if (fo.method == FitMethod::kLeastSquares) {
      for (const auto& jd : res.joints) ri.covariance.push_back(jd.ls.covariance);
    }
    ri.provenance.command = o.command;
    ri.provenance.version = o.version;
    ri.provenance.add_input("robot", o.robot);
    for (const auto& p : o.logs) ri.provenance.add_input("log (fit)", p);
    for (const auto& p : o.validate) ri.provenance.add_input("log (held out)", p);
    html = report::format_friction_report(ri, evals);
  }

  // All outputs checked (against the inputs and each other), then all written: a refused output
  // means no output at all.
  OutputSet outputs(inputs);
  outputs.add(o.out, format_friction_yaml(res.file));
  if (!o.metrics.empty())
    outputs.add(o.metrics, report::format_metrics_yaml(res.file, o.out, evals, trust) +
                               (select ? report::format_term_selection_yaml(res.file, selection)
                                       : std::string()));
  if (!o.report.empty()) outputs.add(o.report, html);
  progress.stage("writing");
  outputs.commit();
  progress.clear();

  print_parameters(res, fo, logs.size(), o.out);

  if (fo.terms.any()) print_terms(res, fo);
  fmt::print("{}", report::format_trust_summary(res.file, trust, "the fit's data"));
  print_envelope(res.file, envelope);
  if (!evals.empty()) fmt::print("{}", report::format_metrics_summary(res.file, evals));
  if (select) fmt::print("{}", report::format_term_selection(res.file, selection));
  for (std::size_t i = 0; i < scores.size(); ++i)
    fmt::print("check {}: {}\n", o.logs[i], scores[i]);
  if (!o.report.empty()) fmt::print("report -> {}\n", o.report);
  if (!o.metrics.empty()) fmt::print("metrics -> {}\n", o.metrics);
  notes.set_logs(o.logs);
  for (const std::string& note : res.notes) notes.add(note);
  for (const std::string& note : envelope.notes) notes.add(note);
  notes.print();
  return 0;
}

}  // namespace ident::app
