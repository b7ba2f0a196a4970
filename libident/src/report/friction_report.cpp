// HTML reports and metrics.yaml. Why the choices:
// - No scripts: a report must open offline, in a mail client's preview and on paper; SVG + CSS do.
// - Time plots as min/max bands per pixel column: every peak (a collision, a stick-slip spike)
//   survives, at a cost independent of the log length. Scatter plots keep the first point per
//   grid cell and region: the shape of the cloud and its outliers, not its density.
// - The confidence band is the model's slip law +- band_sigma x sqrt(w^T C w), w the slip
//   regressor row (friction_model.hpp) and C the covariance of theta (or diag(stderr^2) when only
//   the standard errors are known: then correlations are ignored and the band is approximate).

#include "ident/report/friction_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>

#include "html_common.hpp"
#include "ident/core/atomic_file.hpp"
#include "ident/observe/regions.hpp"
#include "ident/report/decimate.hpp"
#include "ident/report/svg.hpp"

namespace ident::report {
namespace {

using detail::esc;
using detail::num;

constexpr const char* kColorSlip = "#4c72b0";
constexpr const char* kColorStick = "#55a868";
constexpr const char* kColorBreakaway = "#c44e52";
constexpr const char* kColorModel = "#222222";
constexpr const char* kColorObserved = "#4c72b0";
constexpr const char* kColorPredicted = "#dd8452";

Eigen::VectorXd zero_nan(Eigen::VectorXd v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) v[i] = 0.0;
  }
  return v;
}

std::string basename(const std::string& path) {
  const auto p = path.find_last_of('/');
  return p == std::string::npos ? path : path.substr(p + 1);
}

// R² is "-" where it measures nothing (no motion: fit/trust.hpp).
std::string metrics_row(const ResidualMetrics& m, bool r2_meaningful = true) {
  return fmt::format("<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>", m.samples,
                     num(m.rms), num(m.nrmse), r2_meaningful ? num(m.r2) : "-", num(m.max_error));
}

bool no_motion(const LogEvaluation& e, std::size_t ju) {
  return ju < e.trust.size() && e.trust[ju].has(TrustCheck::kNoMotion);
}

// The trust flags of one joint as a list ("" without flags).
std::string flag_list(const JointTrust& t) {
  std::string o;
  for (const TrustFlag& f : t.flags) {
    fmt::format_to(std::back_inserter(o), "<li class=\"bad\">{}: {}</li>\n", esc(f.parameter),
                   esc(f.message));
  }
  return o.empty() ? o : "<ul>\n" + o + "</ul>\n";
}

void check_evaluations(const FrictionReportInputs& in, const std::vector<LogEvaluation>& ev) {
  if (in.model == nullptr) throw std::invalid_argument("format_friction_report: model is null");
  const std::size_t logs = in.fit_logs.size() + in.heldout_logs.size();
  if (ev.size() != logs)
    throw std::invalid_argument(
        fmt::format("format_friction_report: expected {} evaluations, got {}", logs, ev.size()));
  const auto n = static_cast<std::size_t>(in.model->dof());
  if (in.friction.joints.size() != n) {
    throw std::invalid_argument(
        fmt::format("format_friction_report: expected {} joints in the friction file, got {}", n,
                    in.friction.joints.size()));
  }
  for (const auto& e : ev) {
    if (e.evaluation.joints.size() != n) {
      throw std::invalid_argument(
          fmt::format("format_friction_report: expected {} joints in {}, got {}", n, e.path,
                      e.evaluation.joints.size()));
    }
  }
  if (!in.covariance.empty() && in.covariance.size() != n) {
    throw std::invalid_argument(fmt::format(
        "format_friction_report: expected {} covariances, got {}", n, in.covariance.size()));
  }
}

/// One joint's parameters as the report shows them (theta in friction_model.hpp's column order).
struct JointView {
  JointView(const FrictionFile& ff, int j)
      : ju(static_cast<std::size_t>(j)),
        jf(ff.joints[ju]),
        off(jf.has_offset),
        names(friction_parameter_names(ff.model, ff.terms, off)),
        theta(friction_theta(ff.model, ff.terms, jf.params, off)),
        theta0(zero_nan(theta)),
        se(jf.standard_error ? friction_theta(ff.model, ff.terms, *jf.standard_error, off)
                             : Eigen::VectorXd::Constant(theta.size(), NAN)),
        eps(ff.velocity_deadband[j]) {}
  std::size_t ju;
  const JointFriction& jf;
  bool off;
  std::vector<std::string> names;
  Eigen::VectorXd theta, theta0, se;
  double eps;
};

/// The overview table: per joint identifiability, fit rms and R², and per log rms / R².
std::string overview_html(const FrictionReportInputs& in,
                          const std::vector<LogEvaluation>& evaluations) {
  const FrictionFile& ff = in.friction;
  const int n = in.model->dof();
  std::string o;
  auto out = std::back_inserter(o);
  // One row per joint, per log rms and r2 over all scored samples.
  o += "<h2>Overview</h2>\n<p>Prediction of the observer residual r by the model, "
       "F[&tau;<sub>f</sub>] vs r (rms in N·m, R²), all scored samples.</p>\n";
  const bool trust = in.trust.size() == static_cast<std::size_t>(n);
  o += "<table><tr><th class=\"l\">joint</th><th>identifiable</th>";
  if (trust) o += "<th>trust</th>";
  o += "<th>fit rms</th><th>fit R²</th>";
  for (const auto& e : evaluations)
    fmt::format_to(out, "<th>{}<br>{} rms / R²</th>", esc(basename(e.path)),
                   e.fitted ? "fit" : "held out");
  o += "</tr>\n";
  for (int j = 0; j < n; ++j) {
    const JointFriction& jf = ff.joints[static_cast<std::size_t>(j)];
    fmt::format_to(out, "<tr><td class=\"l\"><a href=\"#j{}\">{} {}</a></td><td{}>{}</td>", j + 1,
                   j + 1, esc(jf.name), jf.fit.identifiable ? "" : " class=\"bad\"",
                   jf.fit.identifiable ? "yes" : "no");
    if (trust) {
      const std::size_t flags = in.trust[static_cast<std::size_t>(j)].flags.size();
      if (flags == 0) {
        o += "<td>ok</td>";
      } else {
        fmt::format_to(out, "<td class=\"bad\">{} flag{}</td>", flags, flags == 1 ? "" : "s");
      }
    }
    fmt::format_to(out, "<td>{}</td><td>{}</td>", jf.has_fit ? num(jf.fit.rms) : "-",
                   jf.has_fit ? num(jf.fit.r2) : "-");
    for (const auto& e : evaluations) {
      const ResidualMetrics& m = e.evaluation.joints[static_cast<std::size_t>(j)].all;
      fmt::format_to(out, "<td>{} / {}</td>", num(m.rms, 3),
                     no_motion(e, static_cast<std::size_t>(j)) ? "-" : num(m.r2, 3));
    }
    o += "</tr>\n";
  }
  o += "</table>\n";

  return o;
}

/// The friction torque r against dq over all logs, coloured by region (thinned on a grid), with
/// the model's slip law, its band and +-tau_s.
std::string friction_velocity_plot(const FrictionReportInputs& in,
                                   const std::vector<LogEvaluation>& evaluations,
                                   const std::vector<const Log*>& logs,
                                   const std::vector<RegionMap>& regions, int j,
                                   const JointView& view) {
  const FrictionFile& ff = in.friction;
  const FrictionModelType type = ff.model;
  const std::size_t ju = view.ju;
  const JointFriction& jf = view.jf;
  const bool off = view.off;
  const Eigen::VectorXd& theta = view.theta;
  const Eigen::VectorXd& theta0 = view.theta0;
  const Eigen::VectorXd& se = view.se;
  const double eps = view.eps;
  std::string o;
  // Pooled dq, r, region over all logs.
  std::size_t total = 0;
  for (const Log* log : logs) total += log->n_samples();
  Eigen::RowVectorXd xs(static_cast<Eigen::Index>(total)), ys(static_cast<Eigen::Index>(total));
  std::vector<Region> rg(total);
  {
    std::size_t k = 0;
    for (std::size_t l = 0; l < logs.size(); ++l) {
      const Eigen::MatrixXd& r = evaluations[l].evaluation.observed;
      for (std::size_t s = 0; s < logs[l]->n_samples(); ++s, ++k) {
        xs[static_cast<Eigen::Index>(k)] = logs[l]->dq(j, static_cast<Eigen::Index>(s));
        ys[static_cast<Eigen::Index>(k)] = r(j, static_cast<Eigen::Index>(s));
        rg[k] = regions[l].at(j, s);
      }
    }
  }
  double xlo = total ? xs.minCoeff() : -1.0, xhi = total ? xs.maxCoeff() : 1.0;
  if (!(xhi > xlo)) {
    xlo -= 1.0;
    xhi += 1.0;
  }
  // Model curve and band over the slip range.
  const int m = static_cast<int>(theta.size());
  Eigen::MatrixXd cov;
  if (!in.covariance.empty() && in.covariance[ju].rows() == m && in.covariance[ju].cols() == m) {
    cov = in.covariance[ju].unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; });
  } else {
    cov = zero_nan(se).array().square().matrix().asDiagonal();
  }
  std::vector<double> cx, cy, blo, bhi;
  Eigen::VectorXd w(m);
  const int steps = 120;
  for (int side = 0; side < 2; ++side) {
    const double a = side == 0 ? xlo : eps, b = side == 0 ? -eps : xhi;
    if (b <= a) continue;
    if (side == 1 && !cx.empty()) {
      cx.push_back(NAN);
      cy.push_back(NAN);
      blo.push_back(NAN);
      bhi.push_back(NAN);
    }
    for (int i = 0; i <= steps; ++i) {
      const double dq = a + (b - a) * i / steps;
      // With terms: the curve at T_ref and zero transmitted torque (the Stribeck shape of the
      // joint's parameters).
      FrictionInput fin;
      fin.dq = dq;
      fin.hold_sign = sign_of(dq);
      friction_regressor(type, in.friction.terms, off, view.jf.params, fin, w);
      const double tau = w.dot(theta0);
      const double sd = std::sqrt(std::max(0.0, w.dot(cov * w)));
      cx.push_back(dq);
      cy.push_back(tau);
      blo.push_back(tau - in.plot.band_sigma * sd);
      bhi.push_back(tau + in.plot.band_sigma * sd);
    }
  }
  double ylo = total ? ys.minCoeff() : -1.0, yhi = total ? ys.maxCoeff() : 1.0;
  for (double v : cy) {
    if (std::isfinite(v)) {
      ylo = std::min(ylo, v);
      yhi = std::max(yhi, v);
    }
  }
  if (!(yhi > ylo)) {
    ylo -= 1.0;
    yhi += 1.0;
  }
  const double padx = 0.03 * (xhi - xlo), pady = 0.05 * (yhi - ylo);
  SvgPlot sc(fmt::format("fv{}", j + 1), in.plot.scatter_width, in.plot.scatter_height,
             fmt::format("joint {}: friction torque vs velocity", j + 1));
  sc.set_x_range(xlo - padx, xhi + padx);
  sc.set_y_range(ylo - pady, yhi + pady);
  sc.set_labels("dq (rad/s)", "r (N·m)");
  const int cells_x = in.plot.scatter_cells;
  const int cells_y = std::max(
      1, in.plot.scatter_cells * in.plot.scatter_height / std::max(1, in.plot.scatter_width));
  const struct {
    Region region;
    const char* color;
    const char* label;
  } kinds[] = {{Region::kSlip, kColorSlip, "slip"},
               {Region::kStick, kColorStick, "stick"},
               {Region::kBreakaway, kColorBreakaway, "breakaway"}};
  for (const auto& kd : kinds) {
    std::vector<bool> keep(total);
    for (std::size_t k = 0; k < total; ++k) keep[k] = rg[k] == kd.region;
    const auto idx =
        grid_thin(xs, ys, keep, xlo - padx, xhi + padx, ylo - pady, yhi + pady, cells_x, cells_y);
    std::vector<double> px, py;
    for (std::size_t k : idx) {
      px.push_back(xs[static_cast<Eigen::Index>(k)]);
      py.push_back(ys[static_cast<Eigen::Index>(k)]);
    }
    sc.scatter(px, py, kd.color, kd.label, 2.4);
  }
  sc.band(cx, blo, bhi, kColorModel, fmt::format("±{}σ", num(in.plot.band_sigma)), 0.18);
  sc.line(cx, cy, kColorModel, "model (slip)", 1.6);
  const double ts_pos = jf.params.positive.static_friction;
  const double ts_neg =
      type == FrictionModelType::kAsymmetric ? -jf.params.negative.static_friction : -ts_pos;
  if (std::isfinite(ts_pos) || std::isfinite(ts_neg)) {
    sc.line({-eps, eps, NAN, -eps, eps}, {ts_pos, ts_pos, NAN, ts_neg, ts_neg}, kColorBreakaway,
            "±τs", 2.0, true);
  }
  o += sc.render();

  return o;
}

/// The parameter table (value, 1 sigma, identifiability), deadband, observer gain and fit summary.
std::string parameter_table(const FrictionReportInputs& in, int j, const JointView& view) {
  const FrictionFile& ff = in.friction;
  const std::size_t ju = view.ju;
  const JointFriction& jf = view.jf;
  const std::vector<std::string>& names = view.names;
  const Eigen::VectorXd& theta = view.theta;
  const Eigen::VectorXd& se = view.se;
  const double eps = view.eps;
  const int m = static_cast<int>(theta.size());
  std::string o;
  auto out = std::back_inserter(o);
  o +=
      "<div><h3>Parameters</h3>\n<table><tr><th "
      "class=\"l\">parameter</th><th>value</th><th>1σ</th><th class=\"l\">identifiable</th></tr>\n";
  for (int i = 0; i < m; ++i) {
    const std::string& name = names[static_cast<std::size_t>(i)];
    const auto reason = jf.not_identifiable.find(name);
    fmt::format_to(
        out, "<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td class=\"l{}\">{}</td></tr>\n",
        esc(name), num(theta[i], 5), num(se[i], 3),
        reason == jf.not_identifiable.end() ? "" : " bad",
        reason == jf.not_identifiable.end() ? "yes" : esc("no: " + reason->second));
  }
  fmt::format_to(out,
                 "<tr><td class=\"l\">eps (deadband)</td><td>{}</td><td></td><td "
                 "class=\"l\">rad/s</td></tr>\n",
                 num(eps));
  if (ff.terms.stribeck) {
    const bool asym = ff.model == FrictionModelType::kAsymmetric;
    for (int side = 0; side < (asym ? 2 : 1); ++side) {
      const FrictionSide& sd = side == 0 ? jf.params.positive : jf.params.negative;
      const double sev = jf.standard_error ? (side == 0 ? jf.standard_error->positive
                                                        : jf.standard_error->negative)
                                                 .stribeck_velocity
                                           : NAN;
      fmt::format_to(out,
                     "<tr><td class=\"l\">{}stribeck v_s (delta {})</td><td>{}</td><td>{}</td><td "
                     "class=\"l\">rad/s</td></tr>\n",
                     asym ? (side == 0 ? "positive." : "negative.") : "",
                     num(sd.stribeck_exponent, 3), num(sd.stribeck_velocity, 4), num(sev, 3));
    }
  }
  if (ff.terms.temperature) {
    fmt::format_to(out,
                   "<tr><td class=\"l\">T_ref</td><td>{}</td><td></td><td "
                   "class=\"l\">°C (temperature coefficients per °C)</td></tr>\n",
                   num(jf.params.reference_temperature, 4));
  }
  fmt::format_to(out,
                 "<tr><td class=\"l\">K (observer)</td><td>{}</td><td></td><td "
                 "class=\"l\">1/s</td></tr>\n</table>\n",
                 num(ff.observer_gain[j]));
  if (jf.has_fit) {
    fmt::format_to(
        out,
        "<p>fit: {}, {} rows, rms {} N·m, R² {}, rank {}, condition {}, {} breakaway events</p>\n",
        to_string(jf.fit.method), jf.fit.samples, num(jf.fit.rms), num(jf.fit.r2), jf.fit.rank,
        num(jf.fit.condition, 3), jf.fit.breakaway_events);
  }
  if (in.fit != nullptr && ju < in.fit->joints.size()) {
    const JointFitDetail& d = in.fit->joints[ju];
    fmt::format_to(out, "<p>rows by region: slip + {}, slip − {}, stick {}, breakaway {}</p>\n",
                   d.slip_positive, d.slip_negative, d.stick, d.breakaway);
  }
  if (ju < in.trust.size()) {
    const JointTrust& t = in.trust[ju];
    o += t.trusted() ? "<p>trust: no flags (docs/identification.md “Trust”)</p>\n"
                     : "<p class=\"bad\">trust: flagged (docs/identification.md “Trust”)</p>\n" +
                           flag_list(t);
  }
  o += "</div>\n</div>\n";

  return o;
}

/// Per log, r and the model's F[tau_f] over time, min/max per pixel column.
std::string time_plots(const FrictionReportInputs& in,
                       const std::vector<LogEvaluation>& evaluations,
                       const std::vector<const Log*>& logs, int j) {
  std::string o;
  for (std::size_t l = 0; l < logs.size(); ++l) {
    const Log& log = *logs[l];
    if (log.n_samples() < 2) continue;
    const auto& ev = evaluations[l].evaluation;
    const double t0 = log.t.front(), t1 = log.t.back();
    const MinMaxSeries ro = minmax_decimate(log.t, ev.observed.row(j), t0, t1, in.plot.width);
    const MinMaxSeries rp = minmax_decimate(log.t, ev.predicted.row(j), t0, t1, in.plot.width);
    SvgPlot tp(
        fmt::format("tr{}-{}", j + 1, l + 1), in.plot.width, in.plot.time_height,
        fmt::format("joint {}: residual and model over time, {} ({})", j + 1,
                    basename(evaluations[l].path), evaluations[l].fitted ? "fit" : "held out"));
    tp.set_x_range(t0, t1);
    tp.set_labels("t (s)", "N·m");
    tp.band(ro.t, ro.lo, ro.hi, kColorObserved, "observer r", 0.55, 0.8);
    tp.band(rp.t, rp.lo, rp.hi, kColorPredicted, "model F[τf]", 0.55, 0.8);
    o += tp.render();
  }
  return o;
}

/// Per log, the prediction metrics (all, moving, rest) of joint ju.
std::string metrics_table(const std::vector<LogEvaluation>& evaluations, std::size_t ju) {
  std::string o;
  auto out = std::back_inserter(o);
  o += "<h3>Prediction metrics</h3>\n<table><tr><th class=\"l\">log</th><th "
       "class=\"l\">role</th><th "
       "class=\"l\">samples</th><th>n</th><th>rms</th><th>nrmse</th><th>R²</th><th>max "
       "|e|</th></tr>\n";
  for (const auto& e : evaluations) {
    const JointMetrics& jm = e.evaluation.joints[ju];
    const struct {
      const char* name;
      const ResidualMetrics* m;
    } parts[] = {{"all", &jm.all}, {"moving", &jm.moving}, {"rest", &jm.rest}};
    for (const auto& p : parts) {
      fmt::format_to(
          out, "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td class=\"l\">{}</td>{}</tr>\n",
          esc(basename(e.path)), e.fitted ? "fit" : "held out", p.name,
          metrics_row(*p.m, !no_motion(e, ju) || p.m == &jm.rest));
    }
  }
  o += "</table>\n";
  std::string flags;
  for (const auto& e : evaluations) {
    if (ju >= e.trust.size()) continue;
    for (const TrustFlag& f : e.trust[ju].flags) {
      fmt::format_to(std::back_inserter(flags), "<li class=\"bad\">{}: {}</li>\n",
                     esc(basename(e.path)), esc(f.message));
    }
  }
  if (!flags.empty()) o += "<ul>\n" + flags + "</ul>\n";
  return o;
}

/// Notes of the fit (when given) and the definitions of the metrics.
std::string notes_and_definitions(const FrictionReportInputs& in) {
  std::string o;
  auto out = std::back_inserter(o);
  if (in.fit != nullptr && !in.fit->notes.empty()) {
    o += "<h2>Notes</h2>\n<ul>\n";
    for (const auto& note : in.fit->notes) fmt::format_to(out, "<li>{}</li>\n", esc(note));
    o += "</ul>\n";
  }
  o += "<h2>Definitions</h2>\n<p>r: momentum-observer residual (N·m). Model: F[&tau;<sub>f</sub>], "
       "the friction law evaluated with the runtime rules and filtered by the observer's filter. "
       "e = model − r; rms = √mean e², nrmse = rms / √mean r², R² = 1 − Σe² / Σ(r − mean r)², max "
       "|e|. The first 5/K s of each log are not scored. "
       "Time plots show min and max per pixel column; scatter plots one point per grid cell and "
       "region.</p>\n";
  return o;
}

}  // namespace

namespace {

/// rms change of candidate value `v` against the base's `b`, "-12.3 %" ("-" when undefined).
std::string change_text(double v, double b) {
  if (!(std::isfinite(v) && std::isfinite(b) && b > 0.0)) return "-";
  return fmt::format("{:+.1f} %", 100.0 * (v / b - 1.0));
}

std::string term_selection_html(const FrictionFile& ff, const TermSelection& sel) {
  std::string o;
  auto out = std::back_inserter(o);
  o += "<section id=\"terms\">\n<h2>Friction terms: held-out error</h2>\n<p>Per joint the "
       "moving rms (N·m) of the observer residual's prediction on the held-out logs, for the base "
       "model and with each term (docs/identification.md \"Friction that changes\"); in brackets "
       "the change against the base model.</p>\n<table><tr><th class=\"l\">joint</th>";
  for (const TermCandidate& c : sel.candidates) fmt::format_to(out, "<th>{}</th>", esc(c.label));
  o += "</tr>\n";
  for (std::size_t j = 0; j < ff.joints.size(); ++j) {
    fmt::format_to(out, "<tr><td class=\"l\">{}</td>", esc(ff.joints[j].name));
    const double b = sel.candidates.front().rms[j];
    for (std::size_t c = 0; c < sel.candidates.size(); ++c) {
      const double v = sel.candidates[c].rms[j];
      fmt::format_to(out, "<td>{}{}</td>", num(v, 4),
                     c == 0 ? std::string() : " (" + change_text(v, b) + ")");
    }
    o += "</tr>\n";
  }
  o += "</table>\n</section>\n";
  return o;
}

}  // namespace

std::string format_term_selection(const FrictionFile& ff, const TermSelection& sel) {
  std::string o = "held-out moving rms per term (N·m; change against base):\n";
  auto out = std::back_inserter(o);
  fmt::format_to(out, "{:>2} {:<20}", "j", "name");
  for (const TermCandidate& c : sel.candidates) fmt::format_to(out, " {:>20}", c.label);
  o += "\n";
  for (std::size_t j = 0; j < ff.joints.size(); ++j) {
    fmt::format_to(out, "{:>2} {:<20}", j + 1, ff.joints[j].name);
    const double b = sel.candidates.front().rms[j];
    for (std::size_t c = 0; c < sel.candidates.size(); ++c) {
      const double v = sel.candidates[c].rms[j];
      const std::string val = std::isfinite(v) ? fmt::format("{:.4g}", v) : std::string("-");
      fmt::format_to(out, " {:>20}", c == 0 ? val : fmt::format("{} ({})", val, change_text(v, b)));
    }
    o += "\n";
  }
  return o;
}

std::string format_term_selection_yaml(const FrictionFile& ff, const TermSelection& sel) {
  std::string o = "term_selection:\n  score: held-out moving rms, N·m\n  models: [";
  auto out = std::back_inserter(o);
  for (std::size_t c = 0; c < sel.candidates.size(); ++c)
    fmt::format_to(out, "{}\"{}\"", c ? ", " : "", sel.candidates[c].label);
  o += "]\n  joints:\n";
  for (std::size_t j = 0; j < ff.joints.size(); ++j) {
    fmt::format_to(out, "    - {{name: {}, rms: [", ff.joints[j].name);
    for (std::size_t c = 0; c < sel.candidates.size(); ++c) {
      const double v = sel.candidates[c].rms[j];
      fmt::format_to(out, "{}{}", c ? ", " : "",
                     std::isfinite(v) ? fmt::format("{}", v) : std::string(".nan"));
    }
    o += "], samples: [";
    for (std::size_t c = 0; c < sel.candidates.size(); ++c)
      fmt::format_to(out, "{}{}", c ? ", " : "", sel.candidates[c].samples[j]);
    o += "]}\n";
  }
  return o;
}

std::string format_friction_report(const FrictionReportInputs& in,
                                   const std::vector<LogEvaluation>& evaluations) {
  check_evaluations(in, evaluations);
  const FrictionFile& ff = in.friction;
  const int n = in.model->dof();
  const FrictionModelType type = ff.model;
  std::vector<const Log*> logs = in.fit_logs;
  logs.insert(logs.end(), in.heldout_logs.begin(), in.heldout_logs.end());

  // Regions of every log, for colouring (the file's eps, look-ahead or dq_des as offline).
  std::vector<RegionMap> regions;
  for (const Log* log : logs) {
    RegionOptions ro;
    ro.eps = ff.velocity_deadband;
    ro.lookahead = in.lookahead;
    regions.push_back(classify_regions(*log, ro));
  }

  std::string o = detail::html_page_begin(in.title);
  auto out = std::back_inserter(o);
  fmt::format_to(out,
                 "<h1>{}</h1>\n<p class=\"sub\">model <b>{}</b>, {} joints; {} fitting log(s), {} "
                 "held-out log(s); regressor {}, observer {}</p>\n",
                 esc(in.title), to_string(type), n, in.fit_logs.size(), in.heldout_logs.size(),
                 ff.regressor ? to_string(*ff.regressor) : "-",
                 ff.discretization ? to_string(*ff.discretization) : "-");

  o += overview_html(in, evaluations);
  if (in.term_selection != nullptr) o += term_selection_html(ff, *in.term_selection);
  for (int j = 0; j < n; ++j) {
    const JointView v(ff, j);
    fmt::format_to(
        out, "<section class=\"joint\" id=\"j{}\">\n<h2>Joint {}: {}</h2>\n<div class=\"row\">\n",
        j + 1, j + 1, esc(v.jf.name));
    o += friction_velocity_plot(in, evaluations, logs, regions, j, v);
    o += parameter_table(in, j, v);
    o += time_plots(in, evaluations, logs, j);
    o += metrics_table(evaluations, v.ju);
    o += "</section>\n";
  }
  o += notes_and_definitions(in);
  o += detail::html_provenance(in.provenance);
  o += "</body>\n</html>\n";
  return o;
}

void write_friction_report(const std::string& path, const FrictionReportInputs& in,
                           const std::vector<LogEvaluation>& evaluations,
                           const std::vector<std::string>& inputs) {
  write_file_atomically(path, format_friction_report(in, evaluations), inputs);
}

}  // namespace ident::report
