// The payload report and metrics. Why the choices:
// - Fit quality is shown as what the estimate explains: the observer residual r with the robot
//   modelled without and with the payload, against the friction model's F[tau_f]. The payload fit's
//   own rows (restarted slip segments) are not a signal a person can read over time; r is, and it
//   is the quantity the detector will see. Only moving samples are comparable: at rest the holding
//   friction is unknown (docs/payload.md §2), so the tables lead with "moving".
// - Unknown values are reported as unknown everywhere ("not identifiable" with the reason), never
// as
//   a number; the "with payload" evaluation takes unknown com components as 0 and says so.

#include "ident/report/payload_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>

#include "html_common.hpp"
#include "ident/core/error.hpp"
#include "ident/payload/regressor_filter.hpp"
#include "ident/report/decimate.hpp"
#include "ident/report/svg.hpp"
#include "yaml/strict_yaml.hpp"

namespace ident::report {
namespace {

constexpr const char* kColorWithout = "#999999";
constexpr const char* kColorWith = "#4c72b0";
constexpr const char* kColorModel = "#dd8452";

std::string esc(const std::string& s) { return xml_escape(s); }
std::string num(double v, int digits = 4) { return format_number(v, digits); }

std::string basename(const std::string& path) {
  const auto p = path.find_last_of('/');
  return p == std::string::npos ? path : path.substr(p + 1);
}

Eigen::Matrix3d inertia_matrix(const Eigen::Matrix<double, 6, 1>& I) {  // xx, yy, zz, xy, xz, yz
  Eigen::Matrix3d m;
  m << I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2];
  return m;
}

// The value names of payload.yaml in order, with their unit and the 1-sigma, value accessors.
struct ValueRow {
  std::string name, unit;
  double value, sigma;
};

std::vector<ValueRow> value_rows(const PayloadValues& v, const PayloadValues& s, bool inertia) {
  std::vector<ValueRow> rows = {{"mass", "kg", v.mass, s.mass}};
  const char* axes[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a)
    rows.push_back({std::string("com.") + axes[a], "m", v.com[a], s.com[a]});
  if (inertia) {
    const char* names[6] = {"xx", "yy", "zz", "xy", "xz", "yz"};
    for (int a = 0; a < 6; ++a)
      rows.push_back({std::string("inertia.") + names[a], "kg·m²", v.inertia[a], s.inertia[a]});
  }
  return rows;
}

double static_friction(const JointFriction& jf, FrictionModelType type, double sign) {
  return type == FrictionModelType::kAsymmetric && sign < 0 ? jf.params.negative.static_friction
                                                            : jf.params.positive.static_friction;
}

void check_inputs(const PayloadReportInputs& in, const std::vector<PayloadLogEvaluation>& ev) {
  if (in.model == nullptr || in.friction == nullptr || in.result == nullptr) {
    throw std::invalid_argument("format_payload_report: model, friction and result are required");
  }
  if (ev.size() != in.logs.size()) {
    throw std::invalid_argument(fmt::format(
        "format_payload_report: expected {} evaluations, got {}", in.logs.size(), ev.size()));
  }
  const auto n = static_cast<std::size_t>(in.model->dof());
  if (in.friction->joints.size() != n) {
    throw std::invalid_argument(
        fmt::format("format_payload_report: expected {} joints in the friction file, got {}", n,
                    in.friction->joints.size()));
  }
  for (std::size_t l = 0; l < ev.size(); ++l) {
    if (in.logs[l] == nullptr) throw std::invalid_argument("format_payload_report: null log");
    const auto N = static_cast<Eigen::Index>(in.logs[l]->n_samples());
    auto bad = [&](const FrictionEvaluation& e) {
      return e.joints.size() != n || e.observed.rows() != static_cast<Eigen::Index>(n) ||
             e.observed.cols() != N || e.predicted.rows() != static_cast<Eigen::Index>(n) ||
             e.predicted.cols() != N;
    };
    if (bad(ev[l].without) || (ev[l].has_with && bad(ev[l].with))) {
      throw std::invalid_argument(fmt::format(
          "format_payload_report: expected {} joints x {} samples in the evaluation of {}", n, N,
          ev[l].path));
    }
  }
}

std::string fit_line(const PayloadFitResult& r) {
  return fmt::format(
      "{} method, {} solver{}: {} rows, rms {} N·m, R² {}, rank {}, condition {} (column-scaled), "
      "{} in reference units; "
      "standard errors × {} for the filtered residual's correlation",
      to_string(r.method), to_string(r.solver), r.robust_used ? " (robust)" : "", r.rows,
      num(r.rms, 3), num(r.r2, 4), r.rank, num(r.condition, 3), num(r.reference_condition, 3),
      num(r.stderr_inflation, 3));
}

// Title line: the tip link, the logs, the friction model and the verdict.
void write_title(const PayloadReportInputs& in, std::string& o) {
  const RobotModel& model = *in.model;
  const FrictionFile& ff = *in.friction;
  const PayloadFitResult& r = *in.result;
  const int n = model.dof();
  const std::string frame = model.tip_link();
  auto out = std::back_inserter(o);
  const bool trusted = r.identifiable && r.physical.consistent;
  const RestPoseCheck& rc = r.rest;
  const std::string rest_warning =
      rc.checked > rc.within_band
          ? fmt::format(
                "; rest poses: holding friction beyond τs at {} of {} joint-poses (max {} τs)",
                rc.checked - rc.within_band, rc.checked, num(rc.max_ratio, 3))
          : "";
  fmt::format_to(out,
                 "<h1>{}</h1>\n<p class=\"sub\">payload on <b>{}</b> ({} joints), {} log(s), "
                 "friction model {}; verdict: <b{}>{}</b>{}</p>\n",
                 esc(in.title), esc(frame), n, in.logs.size(), to_string(ff.model),
                 trusted ? "" : " class=\"bad\"",
                 !r.identifiable ? "not fully identifiable"
                                 : (r.physical.consistent ? "identified, physically consistent"
                                                          : "physically inconsistent"),
                 esc(rest_warning));
}

// The estimate with its 1σ and identifiability, and the cross-check beside it.
void write_estimate(const PayloadReportInputs& in, std::string& o) {
  const RobotModel& model = *in.model;
  const PayloadFitResult& r = *in.result;
  const PayloadFitResult* cc = in.cross_check;
  const std::string frame = model.tip_link();
  auto out = std::back_inserter(o);
  o += "<h2 id=\"estimate\">Estimate</h2>\n";
  fmt::format_to(out, "<p>{}. Centre of mass in the <b>{}</b> frame{}.</p>\n", esc(fit_line(r)),
                 esc(frame),
                 r.inertia ? esc("; inertia about the centre of mass, " + frame + " axes") : "");
  o += "<table><tr><th class=\"l\">value</th><th>estimate</th><th>1σ</th><th "
       "class=\"l\">unit</th><th class=\"l\">identifiable</th>";
  std::vector<ValueRow> cross_rows;
  if (cc != nullptr) {
    fmt::format_to(out, "<th>{} (cross-check)</th><th>1σ</th><th>difference / σ</th>",
                   to_string(cc->method));
    cross_rows = value_rows(cc->value, cc->standard_error, r.inertia && cc->inertia);
  }
  o += "</tr>\n";
  const std::vector<ValueRow> rows = value_rows(r.value, r.standard_error, r.inertia);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const ValueRow& v = rows[i];
    const auto reason = r.not_identifiable.find(v.name);
    const bool known = std::isfinite(v.value) && reason == r.not_identifiable.end();
    fmt::format_to(
        out,
        "<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td class=\"l\">{}</td><td "
        "class=\"l{}\">{}</td>",
        esc(v.name), known ? num(v.value, 5) : "unknown", known ? num(v.sigma, 3) : "-",
        esc(v.unit), known ? "" : " bad",
        known ? "yes" : (reason == r.not_identifiable.end() ? "no" : esc("no: " + reason->second)));
    if (cc != nullptr) {
      if (i < cross_rows.size()) {
        const ValueRow& c = cross_rows[i];
        const double s = std::hypot(v.sigma, c.sigma);
        const bool both = known && std::isfinite(c.value);
        fmt::format_to(out, "<td>{}</td><td>{}</td><td>{}</td>",
                       std::isfinite(c.value) ? num(c.value, 5) : "unknown", num(c.sigma, 3),
                       both && s > 0.0 ? num((c.value - v.value) / s, 3) : "-");
      } else {
        o += "<td>-</td><td>-</td><td>-</td>";
      }
    }
    o += "</tr>\n";
  }
  o += "</table>\n";
  if (cc != nullptr) fmt::format_to(out, "<p>cross-check: {}</p>\n", esc(fit_line(*cc)));
}

// Condition number; per unobserved direction its reason and the poses that would observe it.
void write_identifiability(const PayloadReportInputs& in, std::string& o) {
  const RobotModel& model = *in.model;
  const PayloadFitResult& r = *in.result;
  const int n = model.dof();
  const std::string frame = model.tip_link();
  auto out = std::back_inserter(o);
  o += "<h2 id=\"identifiability\">Identifiability</h2>\n";
  fmt::format_to(out,
                 "<p>Condition number of the regressor in reference units (1 kg, 0.1 kg·m, 0.01 "
                 "kg·m²): <b>{}</b>; a direction weaker than 1/{} of the strongest{} is reported "
                 "not identifiable. A good excitation gives 2-4.</p>\n",
                 num(r.reference_condition, 3), num(in.max_condition),
                 r.inertia
                     ? fmt::format(" (1/{} for inertia directions)", num(in.max_condition_inertia))
                     : "");
  if (r.unobserved.empty()) {
    o += "<p>Every parameter is identifiable from these logs.</p>\n";
  }
  const auto& sym = payload_parameter_symbols();
  for (std::size_t u = 0; u < r.unobserved.size(); ++u) {
    const UnobservedDirections& d = r.unobserved[u];
    std::string names;
    for (int i : d.confounded)
      names += (names.empty() ? "" : ", ") + std::string(sym[static_cast<std::size_t>(i)]);
    fmt::format_to(out, "<h3>Not observed: {}</h3>\n<p class=\"bad\">{}</p>\n", esc(names),
                   esc(d.reason));
    if (!d.description.empty()) {
      o += "<table><tr><th class=\"l\">unobserved combination (reference units)</th><th>singular "
           "value / largest</th></tr>\n";
      for (std::size_t k = 0; k < d.description.size(); ++k) {
        fmt::format_to(out, "<tr><td class=\"l\">{}</td><td>{}</td></tr>\n", esc(d.description[k]),
                       k < d.singular_ratio.size() ? num(d.singular_ratio[k], 3) : "-");
      }
      o += "</table>\n";
    }
    if (d.gravity_axis) {
      fmt::format_to(out, "<p>gravity in the {} frame in every sample used: ({}, {}, {})</p>\n",
                     esc(frame), num(d.gravity_tip[0], 3), num(d.gravity_tip[1], 3),
                     num(d.gravity_tip[2], 3));
    }
    if (!d.suggested_poses.empty()) {
      o += "<p>Poses that would observe it (record a slow move through each, with a rest "
           "there):</p>\n<table><tr><th>pose</th>";
      for (int j = 0; j < n; ++j) fmt::format_to(out, "<th>q{} (rad)</th>", j + 1);
      o += "</tr>\n";
      for (std::size_t p = 0; p < d.suggested_poses.size(); ++p) {
        fmt::format_to(out, "<tr><td>{}</td>", p + 1);
        for (Eigen::Index j = 0; j < d.suggested_poses[p].size(); ++j)
          fmt::format_to(out, "<td>{:.4f}</td>", d.suggested_poses[p][j]);
        o += "</tr>\n";
      }
      o += "</table>\n";
    }
  }
}

// Physical consistency of the estimate, and the rest poses it is checked against.
void write_physical(const PayloadReportInputs& in, std::string& o) {
  const RobotModel& model = *in.model;
  const FrictionFile& ff = *in.friction;
  const PayloadFitResult& r = *in.result;
  const RestPoseCheck& rc = r.rest;
  const int n = model.dof();
  auto out = std::back_inserter(o);
  o += "<h2 id=\"physical\">Physical consistency</h2>\n";
  std::string checked;
  for (const std::string& c : r.physical.checked) checked += (checked.empty() ? "" : ", ") + c;
  fmt::format_to(
      out, "<p>{}{}</p>\n",
      r.physical.consistent ? "consistent" : "<span class=\"bad\">VIOLATED</span>",
      checked.empty()
          ? " (nothing known to check)"
          : esc(" (checked " + checked + ": m > 0, |c| within the plausible radius" +
                (r.inertia ? ", inertia positive definite with the triangle inequalities)" : ")")));
  if (!r.physical.violations.empty()) {
    o += "<ul>\n";
    for (const std::string& v : r.physical.violations)
      fmt::format_to(out, "<li class=\"bad\">{}</li>\n", esc(v));
    o += "</ul>\n";
  }
  o += "<h3>Rest poses (checked, not fitted)</h3>\n";
  if (rc.poses.empty()) {
    o += "<p>no rest pose in the logs (every joint at rest for the minimum time)</p>\n";
  } else {
    fmt::format_to(out,
                   "<p>At rest the friction holds whatever the drive leaves, up to τs. The holding "
                   "friction the estimate implies, u − Yg π, is within ±τs at <b>{} of {}</b> "
                   "joint-poses (max {} τs).</p>\n",
                   rc.within_band, rc.checked, num(rc.max_ratio, 3));
    o += "<table><tr><th>#</th><th class=\"l\">log</th><th>t (s)</th>";
    for (int j = 0; j < n; ++j) fmt::format_to(out, "<th>j{} f/τs</th>", j + 1);
    o += "</tr>\n";
    for (std::size_t p = 0; p < rc.poses.size(); ++p) {
      const RestPose& rp = rc.poses[p];
      fmt::format_to(out, "<tr><td>{}</td><td class=\"l\">{}</td><td>{:.2f}-{:.2f}</td>", p + 1,
                     rp.log < in.logs.size() ? esc(basename(in.logs[rp.log]->path))
                                             : std::to_string(rp.log + 1),
                     rp.t0, rp.t1);
      for (int j = 0; j < n; ++j) {
        const double f = j < rp.friction.size() ? rp.friction[j] : NAN;
        const double ts = static_friction(ff.joints[static_cast<std::size_t>(j)], ff.model, f);
        const double ratio = std::isfinite(f) && std::isfinite(ts) && ts > 0.0 ? f / ts : NAN;
        fmt::format_to(out, "<td{}>{}</td>", std::abs(ratio) > 1.0 ? " class=\"bad\"" : "",
                       num(ratio, 3));
      }
      o += "</tr>\n";
    }
    o += "</table>\n";
    if (rc.rest_only_available) {
      fmt::format_to(out,
                     "<p>The rest poses alone (gravity only, |holding friction| ≤ τs): mass {} kg, "
                     "worst-case error ±{} kg (condition {}); not used.</p>\n",
                     num(rc.rest_only[0]), num(rc.rest_only_bound[0], 3),
                     num(rc.rest_only_condition, 3));
    }
  }
}

// Rows per joint, and the friction model against the observer residual per log and joint.
void write_fit_quality(const PayloadReportInputs& in,
                       const std::vector<PayloadLogEvaluation>& evaluations, std::string& o) {
  const RobotModel& model = *in.model;
  const FrictionFile& ff = *in.friction;
  const PayloadFitResult& r = *in.result;
  const int n = model.dof();
  auto out = std::back_inserter(o);
  o += "<h2 id=\"fit\">Fit quality</h2>\n";
  o += "<p>Rows of the fit per joint (slip segments only), the joint's weight and the residual of "
       "its rows at the estimate:</p>\n";
  o += "<table><tr><th class=\"l\">joint</th><th>rows</th><th>segments</th><th>weight "
       "(1/N·m)</th><th>rms (N·m)</th></tr>\n";
  for (int j = 0; j < n; ++j) {
    const auto ju = static_cast<std::size_t>(j);
    if (ju < r.joints.size()) {
      const JointRows& jr = r.joints[ju];
      fmt::format_to(
          out, "<tr><td class=\"l\">{} {}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
          j + 1, esc(ff.joints[ju].name), jr.rows, jr.segments, num(jr.weight, 3), num(jr.rms, 3));
    }
  }
  o += "</table>\n";
  o += "<p>Prediction of the observer residual r by the friction model F[τ<sub>f</sub>], moving "
       "samples (|dq| ≥ eps), with the robot modelled without and with the estimated payload: what "
       "the estimate explains. At rest the holding friction is unknown (see all / rest in the last "
       "columns).</p>\n";
  if (!in.note.empty()) fmt::format_to(out, "<p class=\"bad\">{}</p>\n", esc(in.note));
  for (std::size_t l = 0; l < evaluations.size(); ++l) {
    const PayloadLogEvaluation& e = evaluations[l];
    fmt::format_to(out,
                   "<h3>{}</h3>\n<table><tr><th class=\"l\">joint</th><th>n moving</th><th>rms "
                   "without</th><th>R² without</th><th>rms with</th><th>R² with</th><th>max |e| "
                   "with</th><th>rms all, with</th><th>rms rest, with</th></tr>\n",
                   esc(basename(e.path)));
    for (int j = 0; j < n; ++j) {
      const auto ju = static_cast<std::size_t>(j);
      const JointMetrics& a = e.without.joints[ju];
      fmt::format_to(out, "<tr><td class=\"l\">{} {}</td><td>{}</td><td>{}</td><td>{}</td>", j + 1,
                     esc(ff.joints[ju].name), a.moving.samples, num(a.moving.rms, 3),
                     num(a.moving.r2, 3));
      if (e.has_with) {
        const JointMetrics& b = e.with.joints[ju];
        // Flagged when modelling the payload makes the joint clearly worse (beyond noise-level
        // changes).
        const bool better = b.moving.rms <= 1.1 * a.moving.rms;
        fmt::format_to(out, "<td{}>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                       better ? "" : " class=\"bad\"", num(b.moving.rms, 3), num(b.moving.r2, 3),
                       num(b.moving.max_error, 3), num(b.all.rms, 3), num(b.rest.rms, 3));
      } else {
        o += "<td>-</td><td>-</td><td>-</td><td>-</td><td>-</td></tr>\n";
      }
    }
    o += "</table>\n";
  }
}

// Residual and prediction over time, per joint and log.
void write_time_plots(const PayloadReportInputs& in,
                      const std::vector<PayloadLogEvaluation>& evaluations, std::string& o) {
  const RobotModel& model = *in.model;
  const FrictionFile& ff = *in.friction;
  const int n = model.dof();
  o += "<p>Residual and prediction over time (min/max per pixel column): grey r without the "
       "payload modelled, blue r with it, orange the friction model. Where the payload is right, "
       "blue follows orange while the joint moves.</p>\n";
  for (int j = 0; j < n; ++j) {
    for (std::size_t l = 0; l < evaluations.size(); ++l) {
      const Log& log = *in.logs[l];
      if (log.n_samples() < 2) continue;
      const PayloadLogEvaluation& e = evaluations[l];
      const double t0 = log.t.front(), t1 = log.t.back();
      SvgPlot p(fmt::format("pl{}-{}", j + 1, l + 1), in.plot.width, in.plot.time_height,
                fmt::format("joint {} {}: residual and prediction over time, {}", j + 1,
                            ff.joints[static_cast<std::size_t>(j)].name, basename(e.path)));
      p.set_x_range(t0, t1);
      p.set_labels("t (s)", "N·m");
      const MinMaxSeries a =
          minmax_decimate(log.t, e.without.observed.row(j), t0, t1, in.plot.width);
      p.band(a.t, a.lo, a.hi, kColorWithout, "r, payload not modelled", 0.45, 0.8);
      if (e.has_with) {
        const MinMaxSeries b =
            minmax_decimate(log.t, e.with.observed.row(j), t0, t1, in.plot.width);
        p.band(b.t, b.lo, b.hi, kColorWith, "r, payload modelled", 0.55, 0.8);
      }
      const MinMaxSeries m =
          minmax_decimate(log.t, e.without.predicted.row(j), t0, t1, in.plot.width);
      p.band(m.t, m.lo, m.hi, kColorModel, "model F[τf]", 0.6, 0.8);
      o += p.render();
    }
  }
}

// The fit's notes (and the cross-check's), and the definitions of the quantities shown.
void write_notes_and_definitions(const PayloadReportInputs& in, std::string& o) {
  const PayloadFitResult& r = *in.result;
  const PayloadFitResult* cc = in.cross_check;
  auto out = std::back_inserter(o);
  std::vector<std::string> notes = r.notes;
  if (cc != nullptr) {
    for (const std::string& s : cc->notes)
      notes.push_back("(" + std::string(to_string(cc->method)) + ") " + s);
  }
  if (!notes.empty()) {
    o += "<h2>Notes</h2>\n<ul>\n";
    for (const std::string& s : notes) fmt::format_to(out, "<li>{}</li>\n", esc(s));
    o += "</ul>\n";
  }
  o += "<h2>Definitions</h2>\n<p>π = [m, m c, I] of the payload on the tip link (docs/payload.md). "
       "r: momentum-observer residual (N·m) of the robot model without, "
       "or with, the estimated payload. e = F[τ<sub>f</sub>] − r; rms = √mean e², R² = 1 − Σe² / "
       "Σ(r − mean r)²; the first 5/K s of each log are not scored. "
       "1σ: least-squares standard errors inflated for the filtered residual's correlation; they "
       "cover noise, not model error. "
       "Time plots show min and max per pixel column.</p>\n";
}

}  // namespace

bool payload_model(const RobotModel& model, const PayloadFitResult& result, RobotModel& out,
                   std::string& why) {
  const PayloadValues& v = result.value;
  if (!std::isfinite(v.mass)) {
    why = "the mass is not identifiable, so no payload can be added to the model";
    return false;
  }
  if (!(v.mass > 0.0)) {
    why = fmt::format(
        "the estimated mass {} kg is not positive, so no payload can be added to the model",
        num(v.mass));
    return false;
  }
  const Eigen::Vector3d com = v.com.unaryExpr([](double c) { return std::isfinite(c) ? c : 0.0; });
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  if (result.inertia && v.inertia.allFinite()) inertia = inertia_matrix(v.inertia);
  try {
    out = model.with_payload(v.mass, com, inertia);
  } catch (const InputError&) {
    if (inertia.isZero()) throw;
    out = model.with_payload(v.mass, com, Eigen::Matrix3d::Zero());
    why = "the estimated inertia is not physical; the payload is modelled as a point mass";
    return true;
  }
  why = v.com.allFinite()
            ? ""
            : "unknown centre-of-mass components are taken as 0 in the 'with payload' model";
  return true;
}

std::vector<PayloadLogEvaluation> evaluate_payload_logs(const RobotModel& model,
                                                        const FrictionFile& friction,
                                                        const PayloadFitResult& result,
                                                        const std::vector<const Log*>& logs,
                                                        const EvaluateOptions& options) {
  RobotModel loaded = model;
  std::string why;
  const bool with = payload_model(model, result, loaded, why);
  std::vector<PayloadLogEvaluation> out;
  for (const Log* log : logs) {
    if (log == nullptr) throw std::invalid_argument("evaluate_payload_logs: null log");
    PayloadLogEvaluation e;
    e.path = log->path;
    e.without = evaluate_friction(model, friction, *log, options);
    if (with) {
      e.with = evaluate_friction(loaded, friction, *log, options);
      e.has_with = true;
    }
    out.push_back(std::move(e));
  }
  return out;
}

std::string format_payload_report(const PayloadReportInputs& in,
                                  const std::vector<PayloadLogEvaluation>& evaluations) {
  check_inputs(in, evaluations);
  std::string o = detail::html_page_begin(in.title);
  write_title(in, o);
  write_estimate(in, o);
  write_identifiability(in, o);
  write_physical(in, o);
  write_fit_quality(in, evaluations, o);
  write_time_plots(in, evaluations, o);
  write_notes_and_definitions(in, o);
  o += detail::html_provenance(in.provenance);
  o += "</body>\n</html>\n";
  return o;
}

std::string format_payload_metrics_yaml(const RobotModel& model, const FrictionFile& friction,
                                        const std::string& friction_path,
                                        const PayloadFitResult& result,
                                        const std::vector<PayloadLogEvaluation>& evaluations) {
  std::string o = "format: ident-metrics/1\n";
  auto out = std::back_inserter(o);
  if (!friction_path.empty()) fmt::format_to(out, "friction: {}\n", yaml::str(friction_path));
  fmt::format_to(out, "model: {}\n", to_string(friction.model));
  const PayloadValues& v = result.value;
  const PayloadValues& s = result.standard_error;
  auto vec = [&](const auto& x) {
    std::string t = "[";
    for (Eigen::Index i = 0; i < x.size(); ++i) t += (i ? ", " : "") + yaml::number(x[i]);
    return t + "]";
  };
  fmt::format_to(out, "payload:\n  frame: {}\n  method: {}\n  mass: {}\n  com: {}\n",
                 yaml::str(model.tip_link()), to_string(result.method), yaml::number(v.mass),
                 vec(v.com));
  if (result.inertia) fmt::format_to(out, "  inertia: {}\n", vec(v.inertia));
  fmt::format_to(out, "  stderr: {{mass: {}, com: {}", yaml::number(s.mass), vec(s.com));
  if (result.inertia) fmt::format_to(out, ", inertia: {}", vec(s.inertia));
  fmt::format_to(out,
                 "}}\n  identifiable: {}\n  consistent: {}\n  condition: {}\n  "
                 "reference_condition: {}\n  rows: {}\n  rms: {}\n",
                 result.identifiable ? "true" : "false",
                 result.physical.consistent ? "true" : "false", yaml::number(result.condition),
                 yaml::number(result.reference_condition), result.rows, yaml::number(result.rms));
  fmt::format_to(out, "  rest_poses_within_static_friction: {}\n  rest_poses_checked: {}\n",
                 result.rest.within_band, result.rest.checked);
  o += evaluations.empty() ? "logs: []\n" : "logs:\n";
  auto part = [&](const char* indent, const char* name, const ResidualMetrics& m) {
    detail::append_residual_metrics(o, indent, name, m);
  };
  for (const PayloadLogEvaluation& e : evaluations) {
    fmt::format_to(out, "  - path: {}\n    fitted: true\n    payload_modelled: {}\n    joints:\n",
                   yaml::str(e.path), e.has_with ? "true" : "false");
    for (std::size_t j = 0; j < e.without.joints.size(); ++j) {
      const JointMetrics& m = e.has_with ? e.with.joints[j] : e.without.joints[j];
      const std::string name =
          j < friction.joints.size() ? friction.joints[j].name : fmt::format("joint{}", j + 1);
      detail::append_joint_metrics(o, name, m);
      o += "        without_payload:\n";
      const JointMetrics& w = e.without.joints[j];
      part("          ", "all", w.all);
      part("          ", "moving", w.moving);
      part("          ", "rest", w.rest);
    }
  }
  return o;
}

std::string format_payload_fit_summary(const FrictionFile& friction,
                                       const std::vector<PayloadLogEvaluation>& evaluations) {
  std::string o;
  auto out = std::back_inserter(o);
  auto c = [](double v, int w) {
    return std::isfinite(v) ? fmt::format("{:>{}.3g}", v, w) : fmt::format("{:>{}}", "-", w);
  };
  for (const PayloadLogEvaluation& e : evaluations) {
    fmt::format_to(
        out,
        "{}: friction model vs observer residual, moving samples, without | with the payload\n",
        e.path);
    fmt::format_to(out, "{:>3} {:<20} {:>8} {:>7} | {:>8} {:>7}\n", "j", "name", "rms", "r2", "rms",
                   "r2");
    for (std::size_t j = 0; j < e.without.joints.size(); ++j) {
      const JointMetrics& a = e.without.joints[j];
      const std::string name = j < friction.joints.size() ? friction.joints[j].name : "";
      fmt::format_to(out, "{:>3} {:<20} {} {} | ", j + 1, name, c(a.moving.rms, 8),
                     c(a.moving.r2, 7));
      if (e.has_with) {
        fmt::format_to(out, "{} {}\n", c(e.with.joints[j].moving.rms, 8),
                       c(e.with.joints[j].moving.r2, 7));
      } else {
        fmt::format_to(out, "{:>8} {:>7}\n", "-", "-");
      }
    }
  }
  return o;
}

}  // namespace ident::report
