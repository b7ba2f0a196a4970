// The HTML report of a design (excite_report.hpp).

#include "ident/excite/excite_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "../report/html_common.hpp"
#include "ident/excite/limits.hpp"
#include "ident/report/svg.hpp"

namespace ident::excite {
namespace {

using report::SvgPlot;
using report::detail::esc;
using report::detail::num;

constexpr int kPlotPoints = 1200;  // samples drawn per curve (the page stays small)
constexpr const char* kFlexDiv = "<div style=\"display:flex;flex-wrap:wrap;gap:6px\">";

std::vector<double> row(const Eigen::MatrixXd& m, Eigen::Index j, Eigen::Index step) {
  std::vector<double> out;
  for (Eigen::Index k = 0; k < m.cols(); k += step) out.push_back(m(j, k));
  if ((m.cols() - 1) % step != 0) out.push_back(m(j, m.cols() - 1));
  return out;
}

// One panel: the design's curve, the best random start's (thin, grey) and +-limit (or [lo, hi]).
std::string panel(const std::string& id, const std::string& title, const std::string& unit,
                  const std::vector<double>& t, const std::vector<double>& design,
                  const std::vector<double>& random, double lo, double hi) {
  SvgPlot p(id, 470, 170, title);
  p.set_labels("t (s)", unit);
  p.line(t, random, "#bbbbbb", "best random start", 0.8);
  p.line(t, design, "#1f77b4", "designed", 1.2);
  if (std::isfinite(lo) && std::isfinite(hi)) {
    p.line({t.front(), t.back()}, {lo, lo}, "#d62728", "limit", 1.0, true);
    p.line({t.front(), t.back()}, {hi, hi}, "#d62728", "", 1.0, true);
  }
  return p.render();
}

std::string summary(const ExciteReportInputs& in) {
  const DesignResult& r = *in.result;
  const Excitation& e = r.trajectory;
  std::string o = "<h2 id=\"summary\">Summary</h2>\n<table>\n";
  auto rowl = [&](const std::string& k, const std::string& v) {
    o += fmt::format("<tr><td class=\"l\">{}</td><td class=\"l\">{}</td></tr>\n", esc(k), esc(v));
  };
  rowl("robot", in.model->robot_yaml_path());
  rowl("designed for", in.for_set);
  rowl("trajectory",
       fmt::format("{:g} s = {} periods of {:.4g} Hz ({} harmonics) + {} rest-to-motion moves",
                   e.duration, e.periods, e.fourier.base_frequency, e.fourier.harmonics(),
                   e.moves.size()));
  rowl("log det F designed / best random start",
       num(r.report.log_det, 6) + " / " + num(r.random_report.log_det, 6));
  rowl("condition designed / best random start",
       num(r.report.condition) + " / " + num(r.random_report.condition));
  rowl("parameters", fmt::format("{} (rank {})", r.report.names.size(), r.report.rank));
  rowl("design time", fmt::format("{:.1f} s, {} evaluations", r.seconds, r.evaluations));
  o += "</table>\n";
  for (const auto& n : r.notes) o += fmt::format("<p><em>note: {}</em></p>\n", esc(n));
  return o;
}

std::string trajectory_section(const ExciteReportInputs& in) {
  const DesignResult& r = *in.result;
  const Limits& lim = *in.limits;
  const TrajectorySamples s = sample(r.trajectory, in.rate);
  const TrajectorySamples sr = sample(r.random, in.rate);
  const Eigen::MatrixXd tau = predicted_torque(*in.model, s);
  const Eigen::MatrixXd tau_r = predicted_torque(*in.model, sr);
  const Eigen::Index step = std::max<Eigen::Index>(1, s.size() / kPlotPoints);
  std::vector<double> t;
  for (Eigen::Index k = 0; k < s.size(); k += step) t.push_back(s.t[k]);
  if ((s.size() - 1) % step != 0) t.push_back(s.t[s.size() - 1]);
  std::string o =
      "<h2 id=\"trajectory\">Trajectory per joint</h2>\n<p>Designed (blue) and the best random "
      "start (grey, scaled into the same limits), with the limits (red, dashed): the position "
      "range less the margin, the velocity and acceleration limits, and the torque limit for the "
      "model's torque M q'' + C q' + g (no friction).</p>\n";
  for (Eigen::Index j = 0; j < s.q.rows(); ++j) {
    const std::string name = in.model->bodies()[static_cast<std::size_t>(j)].joint;
    const std::string id = fmt::format("j{}", j + 1);
    o += fmt::format("<h3>joint {} ({})</h3>\n{}\n", j + 1, esc(name), kFlexDiv);
    o += panel(id + "q", "position", "rad", t, row(s.q, j, step), row(sr.q, j, step), lim.lower[j],
               lim.upper[j]);
    o += panel(id + "dq", "velocity", "rad/s", t, row(s.dq, j, step), row(sr.dq, j, step),
               -lim.velocity[j], lim.velocity[j]);
    o += panel(id + "ddq", "acceleration", "rad/s²", t, row(s.ddq, j, step), row(sr.ddq, j, step),
               -lim.acceleration[j], lim.acceleration[j]);
    o += panel(id + "tau", "model torque", "N·m", t, row(tau, j, step), row(tau_r, j, step),
               -lim.torque[j], lim.torque[j]);
    o += "</div>\n";
  }
  o += "<table><tr><th>joint</th><th>position: closest to the limit (rad)</th><th>velocity</th>"
       "<th>acceleration</th><th>torque</th></tr>\n";
  for (Eigen::Index j = 0; j < s.q.rows(); ++j)
    o += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n", j + 1,
                     num(-r.use.position_excess[j]), num(r.use.velocity[j]),
                     num(r.use.acceleration[j]), num(r.use.torque[j]));
  o += "</table>\n<p>Largest use of each limit over all rows (fractions of the limit).</p>\n";
  return o;
}

std::string parameter_section(const ExciteReportInputs& in) {
  const DesignResult& r = *in.result;
  std::string o = fmt::format(
      "<h2 id=\"parameters\">Expected standard deviation per parameter</h2>\n<p>sqrt(diag "
      "F<sup>-1</sup>) in SI units for white torque noise of {:g} of each joint's torque limit "
      "(docs/excite.md). Ratio below 1: the design determines the parameter better than the "
      "best random start.</p>\n<table><tr><th class=\"l\">parameter</th><th>designed</th>"
      "<th>best random start</th><th>ratio</th></tr>\n",
      in.noise);
  for (std::size_t i = 0; i < r.report.names.size(); ++i) {
    const Eigen::Index k = static_cast<Eigen::Index>(i);
    const double d = r.report.stddev[k];
    const double b = i < r.random_report.names.size() ? r.random_report.stddev[k] : NAN;
    auto cell = [](double v) { return std::isnan(v) ? std::string("unidentified") : num(v); };
    o += fmt::format(
        "<tr><td class=\"l\"><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td>"
        "</tr>\n",
        esc(r.report.names[i]), cell(d), cell(b), num(d / b, 3));
  }
  o += "</table>\n";
  if (!r.report.breakaways.empty()) {
    std::string b;
    for (int x : r.report.breakaways) b += (b.empty() ? "" : " ") + std::to_string(x);
    o += fmt::format("<p>Breakaway events per joint: {}</p>\n", esc(b));
  }
  return o;
}

std::string starts_section(const DesignResult& r) {
  std::string o =
      "<h2 id=\"starts\">Criterion: random starts and the optimizer</h2>\n<p>log det F on the "
      "optimizer's grid of one period, per start: the random start (scaled into the limits) and "
      "where SLSQP took it. The trajectory kept is the best optimized start; the best random "
      "start is the baseline above.</p>\n";
  const std::size_t n = std::min(r.start_criteria.size(), r.optimized_criteria.size());
  if (n == 0) return o + "<p>No starts recorded.</p>\n";
  std::vector<double> x, a, b;
  for (std::size_t i = 0; i < n; ++i) {
    x.push_back(static_cast<double>(i + 1));
    a.push_back(r.start_criteria[i]);
    b.push_back(r.optimized_criteria[i]);
  }
  SvgPlot p("starts", 470, 220, "log det F per start");
  p.set_labels("start", "log det F");
  p.set_x_range(0.5, static_cast<double>(n) + 0.5);
  p.scatter(x, a, "#7f7f7f", "random start", 7.0);
  p.scatter(x, b, "#1f77b4", "optimized", 7.0);
  o += std::string(kFlexDiv) + "\n" + p.render() + "</div>\n";
  o += "<table><tr><th>start</th><th>random</th><th>optimized</th><th>gain</th></tr>\n";
  for (std::size_t i = 0; i < n; ++i)
    o += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n", i + 1, num(a[i], 6),
                     num(b[i], 6), num(b[i] - a[i], 4));
  return o + "</table>\n";
}

}  // namespace

std::string format_excite_report(const ExciteReportInputs& in) {
  std::string o = report::detail::html_page_begin("ident excite: " + in.for_set);
  o += fmt::format("<h1>Excitation trajectory for {}</h1>\n", esc(in.for_set));
  o += summary(in);
  o += trajectory_section(in);
  o += parameter_section(in);
  o += starts_section(*in.result);
  o += report::detail::html_provenance(in.provenance);
  o += "</body>\n</html>\n";
  return o;
}

}  // namespace ident::excite
