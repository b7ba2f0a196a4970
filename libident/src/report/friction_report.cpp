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

#include "ident/core/atomic_file.hpp"
#include "ident/observe/regions.hpp"
#include "ident/report/decimate.hpp"
#include "html_common.hpp"
#include "ident/report/svg.hpp"

namespace ident::report {
namespace {

constexpr const char* kColorSlip = "#4c72b0";
constexpr const char* kColorStick = "#55a868";
constexpr const char* kColorBreakaway = "#c44e52";
constexpr const char* kColorModel = "#222222";
constexpr const char* kColorObserved = "#4c72b0";
constexpr const char* kColorPredicted = "#dd8452";

constexpr const char* kCss = R"(body{font:14px/1.4 system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;color:#222;max-width:1060px;margin:24px auto;padding:0 16px}
h1{font-size:22px;margin:0 0 4px}h2{font-size:18px;margin:28px 0 8px;border-bottom:1px solid #ccc}h3{font-size:15px;margin:16px 0 6px}
table{border-collapse:collapse;margin:6px 0 12px;font-size:12.5px}th,td{border:1px solid #ddd;padding:2px 6px;text-align:right}
th{background:#f3f3f3}td.l,th.l{text-align:left}.bad{color:#b00}.sub{color:#555;margin:0 0 12px}
pre{background:#f6f6f6;padding:8px;white-space:pre-wrap;word-break:break-all;font-size:12px}
svg.plot{display:block;max-width:100%;height:auto;font:11px sans-serif}svg .ttl{font-weight:600;font-size:12px}
.row{display:flex;flex-wrap:wrap;gap:12px;align-items:flex-start}.row>div{flex:1 1 300px;min-width:300px}.joint{break-inside:avoid-page}
@media print{body{max-width:none;margin:0}.joint{break-before:page}h2{break-after:avoid}svg.plot{break-inside:avoid}}
)";

std::string esc(const std::string& s) { return xml_escape(s); }
std::string num(double v, int digits = 4) { return format_number(v, digits); }

std::string page_begin(const std::string& title) {
  return fmt::format("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>\n{}</style>\n</head>\n<body>\n",
                     esc(title), kCss);
}

std::string provenance_html(const Provenance& p) {
  std::string o = "<h2 id=\"provenance\">Provenance</h2>\n";
  fmt::format_to(std::back_inserter(o), "<p>ident {}</p>\n", esc(p.version.empty() ? "(version unknown)" : p.version));
  if (!p.command.empty()) fmt::format_to(std::back_inserter(o), "<pre>{}</pre>\n", esc(p.command));
  if (!p.inputs.empty()) {
    o += "<table><tr><th class=\"l\">input</th><th class=\"l\">path</th><th>bytes</th><th class=\"l\">FNV-1a 64</th></tr>\n";
    for (const auto& in : p.inputs) {
      fmt::format_to(std::back_inserter(o), "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td><td class=\"l\"><code>{}</code></td></tr>\n",
                     esc(in.role), esc(in.file.path), in.file.bytes, in.file.fnv1a64);
    }
    o += "</table>\n";
  }
  return o;
}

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

std::string metrics_row(const ResidualMetrics& m) {
  return fmt::format("<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>", m.samples, num(m.rms), num(m.nrmse), num(m.r2), num(m.max_error));
}

// y for YAML: shortest round-trip.
std::string ynum(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  return fmt::format("{}", v);
}

std::string yaml_string(const std::string& s) {
  const bool plain = !s.empty() && s.find_first_of(":#{}[],&*!|>'\"%@`\n\t ") == std::string::npos && s.front() != '-' &&
                     s.front() != '?' && s != "null" && s != "true" && s != "false" && s != "~";
  if (plain) return s;
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

void check_evaluations(const FrictionReportInputs& in, const std::vector<LogEvaluation>& ev) {
  if (in.model == nullptr) throw std::invalid_argument("format_friction_report: model is null");
  const std::size_t logs = in.fit_logs.size() + in.heldout_logs.size();
  if (ev.size() != logs) throw std::invalid_argument(fmt::format("format_friction_report: expected {} evaluations, got {}", logs, ev.size()));
  const auto n = static_cast<std::size_t>(in.model->dof());
  if (in.friction.joints.size() != n) {
    throw std::invalid_argument(fmt::format("format_friction_report: expected {} joints in the friction file, got {}", n, in.friction.joints.size()));
  }
  for (const auto& e : ev) {
    if (e.evaluation.joints.size() != n) {
      throw std::invalid_argument(fmt::format("format_friction_report: expected {} joints in {}, got {}", n, e.path, e.evaluation.joints.size()));
    }
  }
  if (!in.covariance.empty() && in.covariance.size() != n) {
    throw std::invalid_argument(fmt::format("format_friction_report: expected {} covariances, got {}", n, in.covariance.size()));
  }
}

}  // namespace

namespace detail {  // html_common.hpp: shared with payload_report.cpp
std::string html_page_begin(const std::string& title) { return page_begin(title); }
std::string html_provenance(const Provenance& provenance) { return provenance_html(provenance); }
std::string yaml_number(double v) { return ynum(v); }
std::string yaml_quote(const std::string& s) { return yaml_string(s); }
}  // namespace detail

void Provenance::add_input(const std::string& role, const std::string& path) { inputs.push_back({role, checksum_file(path)}); }

std::vector<LogEvaluation> evaluate_logs(const RobotModel& model, const FrictionFile& friction, const std::vector<const Log*>& fit_logs,
                                         const std::vector<const Log*>& heldout_logs, const EvaluateOptions& options) {
  std::vector<LogEvaluation> out;
  for (int pass = 0; pass < 2; ++pass) {
    for (const Log* log : pass == 0 ? fit_logs : heldout_logs) {
      if (log == nullptr) throw std::invalid_argument("evaluate_logs: null log");
      out.push_back({log->path, pass == 0, evaluate_friction(model, friction, *log, options)});
    }
  }
  return out;
}

std::string format_friction_report(const FrictionReportInputs& in, const std::vector<LogEvaluation>& evaluations) {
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

  std::string o = page_begin(in.title);
  auto out = std::back_inserter(o);
  fmt::format_to(out, "<h1>{}</h1>\n<p class=\"sub\">model <b>{}</b>, {} joints; {} fitting log(s), {} held-out log(s); regressor {}, observer {}</p>\n",
                 esc(in.title), to_string(type), n, in.fit_logs.size(), in.heldout_logs.size(), esc(ff.regressor.empty() ? "-" : ff.regressor),
                 esc(ff.discretization.empty() ? "-" : ff.discretization));

  // Overview: one row per joint, per log rms and r2 over all scored samples.
  o += "<h2>Overview</h2>\n<p>Prediction of the observer residual r by the model, F[&tau;<sub>f</sub>] vs r (rms in N·m, R²), all scored samples.</p>\n";
  o += "<table><tr><th class=\"l\">joint</th><th>identifiable</th><th>fit rms</th><th>fit R²</th>";
  for (const auto& e : evaluations) fmt::format_to(out, "<th>{}<br>{} rms / R²</th>", esc(basename(e.path)), e.fitted ? "fit" : "held out");
  o += "</tr>\n";
  for (int j = 0; j < n; ++j) {
    const JointFriction& jf = ff.joints[static_cast<std::size_t>(j)];
    fmt::format_to(out, "<tr><td class=\"l\"><a href=\"#j{}\">{} {}</a></td><td{}>{}</td><td>{}</td><td>{}</td>", j + 1, j + 1, esc(jf.name),
                   jf.fit.identifiable ? "" : " class=\"bad\"", jf.fit.identifiable ? "yes" : "no", jf.has_fit ? num(jf.fit.rms) : "-",
                   jf.has_fit ? num(jf.fit.r2) : "-");
    for (const auto& e : evaluations) {
      const ResidualMetrics& m = e.evaluation.joints[static_cast<std::size_t>(j)].all;
      fmt::format_to(out, "<td>{} / {}</td>", num(m.rms, 3), num(m.r2, 3));
    }
    o += "</tr>\n";
  }
  o += "</table>\n";

  const bool has_offset = std::any_of(ff.joints.begin(), ff.joints.end(), [](const JointFriction& jf) { return jf.has_offset; });
  for (int j = 0; j < n; ++j) {
    const auto ju = static_cast<std::size_t>(j);
    const JointFriction& jf = ff.joints[ju];
    const bool off = jf.has_offset;
    const std::vector<std::string> names = friction_parameter_names(type, off);
    const Eigen::VectorXd theta = friction_theta(type, jf.params, off);
    const Eigen::VectorXd theta0 = zero_nan(theta);
    const Eigen::VectorXd se = jf.has_stderr ? friction_theta(type, jf.stderr_, off) : Eigen::VectorXd::Constant(theta.size(), NAN);
    const double eps = ff.velocity_deadband[j];
    fmt::format_to(out, "<section class=\"joint\" id=\"j{}\">\n<h2>Joint {}: {}</h2>\n<div class=\"row\">\n", j + 1, j + 1, esc(jf.name));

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
        friction_regressor(type, off, Region::kSlip, dq, sign_of(dq), w);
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
    SvgPlot sc(fmt::format("fv{}", j + 1), in.plot.scatter_width, in.plot.scatter_height, fmt::format("joint {}: friction torque vs velocity", j + 1));
    sc.set_x_range(xlo - padx, xhi + padx);
    sc.set_y_range(ylo - pady, yhi + pady);
    sc.set_labels("dq (rad/s)", "r (N·m)");
    const int cells_x = in.plot.scatter_cells;
    const int cells_y = std::max(1, in.plot.scatter_cells * in.plot.scatter_height / std::max(1, in.plot.scatter_width));
    const struct {
      Region region;
      const char* color;
      const char* label;
    } kinds[] = {{Region::kSlip, kColorSlip, "slip"}, {Region::kStick, kColorStick, "stick"}, {Region::kBreakaway, kColorBreakaway, "breakaway"}};
    for (const auto& kd : kinds) {
      std::vector<bool> keep(total);
      for (std::size_t k = 0; k < total; ++k) keep[k] = rg[k] == kd.region;
      const auto idx = grid_thin(xs, ys, keep, xlo - padx, xhi + padx, ylo - pady, yhi + pady, cells_x, cells_y);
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
    const double ts_neg = type == FrictionModelType::kAsymmetric ? -jf.params.negative.static_friction : -ts_pos;
    if (std::isfinite(ts_pos) || std::isfinite(ts_neg)) {
      sc.line({-eps, eps, NAN, -eps, eps}, {ts_pos, ts_pos, NAN, ts_neg, ts_neg}, kColorBreakaway, "±τs", 2.0, true);
    }
    o += sc.render();

    // Parameter table.
    o += "<div><h3>Parameters</h3>\n<table><tr><th class=\"l\">parameter</th><th>value</th><th>1σ</th><th class=\"l\">identifiable</th></tr>\n";
    for (int i = 0; i < m; ++i) {
      const std::string& name = names[static_cast<std::size_t>(i)];
      const auto reason = jf.not_identifiable.find(name);
      fmt::format_to(out, "<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td class=\"l{}\">{}</td></tr>\n", esc(name), num(theta[i], 5),
                     num(se[i], 3), reason == jf.not_identifiable.end() ? "" : " bad",
                     reason == jf.not_identifiable.end() ? "yes" : esc("no: " + reason->second));
    }
    fmt::format_to(out, "<tr><td class=\"l\">eps (deadband)</td><td>{}</td><td></td><td class=\"l\">rad/s</td></tr>\n", num(eps));
    fmt::format_to(out, "<tr><td class=\"l\">K (observer)</td><td>{}</td><td></td><td class=\"l\">1/s</td></tr>\n</table>\n", num(ff.observer_gain[j]));
    if (jf.has_fit) {
      fmt::format_to(out, "<p>fit: {}, {} rows, rms {} N·m, R² {}, rank {}, condition {}, {} breakaway events</p>\n", esc(jf.fit.method),
                     jf.fit.samples, num(jf.fit.rms), num(jf.fit.r2), jf.fit.rank, num(jf.fit.condition, 3), jf.fit.breakaway_events);
    }
    if (in.fit != nullptr && ju < in.fit->joints.size()) {
      const JointFitDetail& d = in.fit->joints[ju];
      fmt::format_to(out, "<p>rows by region: slip + {}, slip − {}, stick {}, breakaway {}</p>\n", d.slip_positive, d.slip_negative, d.stick, d.breakaway);
    }
    o += "</div>\n</div>\n";

    // Time plots: r and the model's F[tau_f], min/max per pixel column.
    for (std::size_t l = 0; l < logs.size(); ++l) {
      const Log& log = *logs[l];
      if (log.n_samples() < 2) continue;
      const auto& ev = evaluations[l].evaluation;
      const double t0 = log.t.front(), t1 = log.t.back();
      const MinMaxSeries ro = minmax_decimate(log.t, ev.observed.row(j), t0, t1, in.plot.width);
      const MinMaxSeries rp = minmax_decimate(log.t, ev.predicted.row(j), t0, t1, in.plot.width);
      SvgPlot tp(fmt::format("tr{}-{}", j + 1, l + 1), in.plot.width, in.plot.time_height,
                 fmt::format("joint {}: residual and model over time, {} ({})", j + 1, basename(evaluations[l].path),
                             evaluations[l].fitted ? "fit" : "held out"));
      tp.set_x_range(t0, t1);
      tp.set_labels("t (s)", "N·m");
      tp.band(ro.t, ro.lo, ro.hi, kColorObserved, "observer r", 0.55, 0.8);
      tp.band(rp.t, rp.lo, rp.hi, kColorPredicted, "model F[τf]", 0.55, 0.8);
      o += tp.render();
    }
    // Metrics per log.
    o += "<h3>Prediction metrics</h3>\n<table><tr><th class=\"l\">log</th><th class=\"l\">role</th><th class=\"l\">samples</th><th>n</th><th>rms</th><th>nrmse</th><th>R²</th><th>max |e|</th></tr>\n";
    for (const auto& e : evaluations) {
      const JointMetrics& jm = e.evaluation.joints[ju];
      const struct {
        const char* name;
        const ResidualMetrics* m;
      } parts[] = {{"all", &jm.all}, {"moving", &jm.moving}, {"rest", &jm.rest}};
      for (const auto& p : parts) {
        fmt::format_to(out, "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td class=\"l\">{}</td>{}</tr>\n", esc(basename(e.path)),
                       e.fitted ? "fit" : "held out", p.name, metrics_row(*p.m));
      }
    }
    o += "</table>\n</section>\n";
  }
  (void)has_offset;

  if (in.fit != nullptr && !in.fit->notes.empty()) {
    o += "<h2>Notes</h2>\n<ul>\n";
    for (const auto& note : in.fit->notes) fmt::format_to(out, "<li>{}</li>\n", esc(note));
    o += "</ul>\n";
  }
  o += "<h2>Definitions</h2>\n<p>r: momentum-observer residual (N·m). Model: F[&tau;<sub>f</sub>], the friction law evaluated with the runtime rules and filtered by the observer's filter. "
       "e = model − r; rms = √mean e², nrmse = rms / √mean r², R² = 1 − Σe² / Σ(r − mean r)², max |e|. The first 5/K s of each log are not scored. "
       "Time plots show min and max per pixel column; scatter plots one point per grid cell and region.</p>\n";
  o += provenance_html(in.provenance);
  o += "</body>\n</html>\n";
  return o;
}

void write_friction_report(const std::string& path, const FrictionReportInputs& in, const std::vector<LogEvaluation>& evaluations,
                           const std::vector<std::string>& inputs) {
  write_file_atomically(path, format_friction_report(in, evaluations), inputs);
}

std::string format_metrics_yaml(const FrictionFile& friction, const std::string& friction_path, const std::vector<LogEvaluation>& evaluations) {
  std::string o = "format: ident-metrics/1\n";
  auto out = std::back_inserter(o);
  if (!friction_path.empty()) fmt::format_to(out, "friction: {}\n", yaml_string(friction_path));
  fmt::format_to(out, "model: {}\n", to_string(friction.model));
  o += evaluations.empty() ? "logs: []\n" : "logs:\n";
  auto part = [&](const char* name, const ResidualMetrics& m) {
    fmt::format_to(out, "        {}: {{samples: {}, rms: {}, nrmse: {}, r2: {}, max_error: {}}}\n", name, m.samples, ynum(m.rms), ynum(m.nrmse),
                   ynum(m.r2), ynum(m.max_error));
  };
  for (const auto& e : evaluations) {
    fmt::format_to(out, "  - path: {}\n    fitted: {}\n    joints:\n", yaml_string(e.path), e.fitted ? "true" : "false");
    for (std::size_t j = 0; j < e.evaluation.joints.size(); ++j) {
      const JointMetrics& m = e.evaluation.joints[j];
      const std::string name = j < friction.joints.size() ? friction.joints[j].name : fmt::format("joint{}", j + 1);
      fmt::format_to(out, "      - name: {}\n        samples: {}\n        rms: {}\n        nrmse: {}\n        r2: {}\n        max_error: {}\n",
                     yaml_string(name), m.all.samples, ynum(m.all.rms), ynum(m.all.nrmse), ynum(m.all.r2), ynum(m.all.max_error));
      part("moving", m.moving);
      part("rest", m.rest);
    }
  }
  return o;
}

void write_metrics_yaml(const std::string& path, const FrictionFile& friction, const std::string& friction_path,
                        const std::vector<LogEvaluation>& evaluations, const std::vector<std::string>& inputs) {
  write_file_atomically(path, format_metrics_yaml(friction, friction_path, evaluations), inputs);
}

std::string format_metrics_summary(const FrictionFile& friction, const std::vector<LogEvaluation>& evaluations) {
  std::string o;
  auto out = std::back_inserter(o);
  auto c = [](double v, int w) { return std::isfinite(v) ? fmt::format("{:>{}.3g}", v, w) : fmt::format("{:>{}}", "-", w); };
  for (const auto& e : evaluations) {
    fmt::format_to(out, "{} ({}):\n", e.path, e.fitted ? "fit" : "held out");
    fmt::format_to(out, "{:>3} {:<16} {:>8} {:>7} {:>7} {:>8} | {:>8} {:>7} | {:>8}\n", "j", "name", "rms", "nrmse", "r2", "max", "mov rms",
                   "mov r2", "rest rms");
    for (std::size_t j = 0; j < e.evaluation.joints.size(); ++j) {
      const JointMetrics& m = e.evaluation.joints[j];
      const std::string name = j < friction.joints.size() ? friction.joints[j].name : "";
      fmt::format_to(out, "{:>3} {:<16} {} {} {} {} | {} {} | {}\n", j + 1, name, c(m.all.rms, 8), c(m.all.nrmse, 7), c(m.all.r2, 7),
                     c(m.all.max_error, 8), c(m.moving.rms, 8), c(m.moving.r2, 7), c(m.rest.rms, 8));
    }
  }
  return o;
}

std::string format_detection_report(const DetectionReportInputs& in) {
  if (in.log == nullptr || in.result == nullptr) throw std::invalid_argument("format_detection_report: log and result are required");
  const Log& log = *in.log;
  const runtime::ReplayResult& r = *in.result;
  const int n = static_cast<int>(in.joint_names.size());
  if (r.tau_ext.rows() != n || r.tau_ext.cols() != static_cast<Eigen::Index>(log.n_samples()) || r.threshold.rows() != n ||
      r.threshold.cols() != r.tau_ext.cols()) {
    throw std::invalid_argument(fmt::format("format_detection_report: expected {}x{} tau_ext and threshold, got {}x{} and {}x{}", n,
                                            log.n_samples(), r.tau_ext.rows(), r.tau_ext.cols(), r.threshold.rows(), r.threshold.cols()));
  }
  std::string o = page_begin(in.title);
  auto out = std::back_inserter(o);
  fmt::format_to(out, "<h1>{}</h1>\n<p class=\"sub\">{}: {} samples, {} joints; <b>{} event(s)</b>; {} fault sample(s)</p>\n", esc(in.title),
                 esc(log.path.empty() ? "(in-memory log)" : log.path), log.n_samples(), n, r.events.size(), r.faults);
  o += "<h2>Events</h2>\n";
  if (r.events.empty()) {
    o += "<p>none</p>\n";
  } else {
    o += "<table><tr><th>#</th><th>t_detect (s)</th><th>joint</th><th>tau_ext (N·m)</th><th>threshold (N·m)</th></tr>\n";
    for (std::size_t i = 0; i < r.events.size(); ++i) {
      const auto& e = r.events[i];
      fmt::format_to(out, "<tr><td>{}</td><td>{:.4f}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n", i + 1, e.t_detect, e.joint, num(e.residual),
                     num(e.threshold));
    }
    o += "</table>\n";
  }
  o += "<table><tr><th class=\"l\">joint</th><th>max |tau_ext| at rest</th><th>max |tau_ext| moving</th></tr>\n";
  for (int j = 0; j < n; ++j) {
    fmt::format_to(out, "<tr><td class=\"l\">{} {}</td><td>{}</td><td>{}</td></tr>\n", j + 1, esc(in.joint_names[static_cast<std::size_t>(j)]),
                   j < r.max_rest.size() ? num(r.max_rest[j]) : "-", j < r.max_moving.size() ? num(r.max_moving[j]) : "-");
  }
  o += "</table>\n<h2>Timeline</h2>\n<p>tau_ext (min/max per pixel column) with ± the threshold in force; events as red lines (solid on the isolated joint); ground-truth contact shaded when the log has it.</p>\n";

  // Contact intervals as one band series with NaN breaks.
  std::vector<std::pair<double, double>> contact;
  for (std::size_t k = 0; k < log.contact.size() && k < log.n_samples(); ++k) {
    if (!(log.contact[k] > 0.5)) continue;
    if (!contact.empty() && k > 0 && log.contact[k - 1] > 0.5) contact.back().second = log.t[k];
    else contact.emplace_back(log.t[k], log.t[k]);
  }
  if (log.n_samples() >= 2) {
    const double t0 = log.t.front(), t1 = log.t.back();
    for (int j = 0; j < n; ++j) {
      const MinMaxSeries te = minmax_decimate(log.t, r.tau_ext.row(j), t0, t1, in.plot.width);
      const MinMaxSeries th = minmax_decimate(log.t, r.threshold.row(j), t0, t1, in.plot.width);
      double ymax = 0.0;
      for (double v : te.lo) ymax = std::max(ymax, std::abs(v));
      for (double v : te.hi) ymax = std::max(ymax, std::abs(v));
      for (double v : th.hi) ymax = std::max(ymax, std::abs(v));
      if (!(ymax > 0.0)) ymax = 1.0;
      ymax *= 1.08;
      SvgPlot p(fmt::format("det{}", j + 1), in.plot.width, in.plot.time_height,
                fmt::format("joint {}: {} external torque estimate", j + 1, in.joint_names[static_cast<std::size_t>(j)]));
      p.set_x_range(t0, t1);
      p.set_y_range(-ymax, ymax);
      p.set_labels("t (s)", "tau_ext (N·m)");
      if (!contact.empty()) {
        std::vector<double> cx, clo, chi;
        for (const auto& [a, b] : contact) {
          const double bb = std::max(b, a + (t1 - t0) / in.plot.width);
          cx.insert(cx.end(), {a, bb, NAN});
          clo.insert(clo.end(), {-ymax, -ymax, NAN});
          chi.insert(chi.end(), {ymax, ymax, NAN});
        }
        p.band(cx, clo, chi, "#f2c14e", "contact (truth)", 0.3);
      }
      p.band(te.t, te.lo, te.hi, kColorObserved, "tau_ext", 0.6, 0.8);
      std::vector<double> neg(th.hi.size());
      std::transform(th.hi.begin(), th.hi.end(), neg.begin(), [](double v) { return -v; });
      p.line(th.t, th.hi, "#c44e52", "± threshold", 1.0, true);
      p.line(th.t, neg, "#c44e52", "± threshold", 1.0, true);
      for (const auto& e : r.events) p.vline(e.t_detect, e.joint == j + 1 ? "#d62728" : "#e99", "event", e.joint != j + 1);
      o += p.render();
    }
  }
  o += provenance_html(in.provenance);
  o += "</body>\n</html>\n";
  return o;
}

void write_detection_report(const std::string& path, const DetectionReportInputs& in, const std::vector<std::string>& inputs) {
  write_file_atomically(path, format_detection_report(in), inputs);
}

}  // namespace ident::report
