// The collision-detection report of `ident detect --report` (detection_report.hpp): events, the
// largest external torques, tau_ext over time per joint with its threshold and the contact truth.

#include "ident/report/detection_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>

#include "html_common.hpp"
#include "ident/core/atomic_file.hpp"
#include "ident/report/decimate.hpp"
#include "ident/report/svg.hpp"

namespace ident::report {
namespace {

using detail::esc;
using detail::num;

constexpr const char* kColorObserved = "#4c72b0";  // tau_ext, as the friction report's observer r

std::string force_cell(const runtime::JointSensitivity& s, double th) {
  const double best = s.force(th, true), median = s.force(th, false);
  if (!std::isfinite(best)) return "-";
  return num(best) + " / " + (std::isfinite(median) ? num(median) : std::string("-"));
}

/// Where the thresholds come from, the thresholds, the sensitivity and the false alarms.
std::string format_thresholds_section(const DetectionReportInputs& in) {
  std::string o;
  auto out = std::back_inserter(o);
  if (in.thresholds_source.empty() && in.thresholds == nullptr && in.sensitivity == nullptr &&
      !in.false_alarms)
    return o;
  o += "<h2>Thresholds and sensitivity</h2>\n";
  if (!in.thresholds_source.empty()) fmt::format_to(out, "<p>{}</p>\n", esc(in.thresholds_source));
  if (in.false_alarms) {
    fmt::format_to(out, "<p>False alarms on the {} calibration log(s): <b>{}</b></p>\n",
                   in.calibration_logs, *in.false_alarms);
  }
  const auto n = in.joint_names.size();
  if (in.thresholds != nullptr && in.sensitivity != nullptr && in.sensitivity->size() == n) {
    const runtime::Thresholds& th = *in.thresholds;
    o += "<p>The smallest external torque each threshold flags, and the tip force that is: a "
         "force F at the tip link gives tau = J_v<sup>T</sup> F, at most |F| |J_v column j| on "
         "joint j, so joint j sees no tip force below th_j / |J_v column j| (best pose / median "
         "pose of this log).</p>\n";
    o += "<table><tr><th class=\"l\">joint</th><th>rest (N·m)</th><th>moving th0 "
         "(N·m)</th><th>slope (N·m per rad/s)</th><th>tip force at rest (N)</th><th>moving at "
         "low speed (N·m)</th><th>tip force (N)</th><th>moving at the largest speed "
         "(N·m)</th><th>tip force (N)</th></tr>\n";
    for (std::size_t j = 0; j < n; ++j) {
      const auto& s = (*in.sensitivity)[j];
      const auto J = static_cast<Eigen::Index>(j);
      fmt::format_to(out,
                     "<tr><td class=\"l\">{} {}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
                     "<td>{} at {} rad/s</td><td>{}</td><td>{} at {} rad/s</td><td>{}</td></tr>\n",
                     j + 1, esc(in.joint_names[j]), num(th.rest[J]), num(th.moving[J]),
                     num(J < th.slope.size() ? th.slope[J] : 0.0), force_cell(s, s.rest),
                     num(s.moving_low), num(s.low_speed), force_cell(s, s.moving_low),
                     num(s.moving_high), num(s.high_speed), force_cell(s, s.moving_high));
    }
    o += "</table>\n";
  }
  return o;
}

}  // namespace

std::string format_detection_report(const DetectionReportInputs& in) {
  if (in.log == nullptr || in.result == nullptr)
    throw std::invalid_argument("format_detection_report: log and result are required");
  const Log& log = *in.log;
  const runtime::ReplayResult& r = *in.result;
  const int n = static_cast<int>(in.joint_names.size());
  if (r.tau_ext.rows() != n || r.tau_ext.cols() != static_cast<Eigen::Index>(log.n_samples()) ||
      r.threshold.rows() != n || r.threshold.cols() != r.tau_ext.cols()) {
    throw std::invalid_argument(fmt::format(
        "format_detection_report: expected {}x{} tau_ext and threshold, got {}x{} and {}x{}", n,
        log.n_samples(), r.tau_ext.rows(), r.tau_ext.cols(), r.threshold.rows(),
        r.threshold.cols()));
  }
  std::string o = detail::html_page_begin(in.title);
  auto out = std::back_inserter(o);
  fmt::format_to(out,
                 "<h1>{}</h1>\n<p class=\"sub\">{}: {} samples, {} joints; <b>{} event(s)</b>; {} "
                 "fault sample(s)</p>\n",
                 esc(in.title), esc(log.path.empty() ? "(in-memory log)" : log.path),
                 log.n_samples(), n, r.events.size(), r.faults);
  o += "<h2>Events</h2>\n";
  if (r.events.empty()) {
    o += "<p>none</p>\n";
  } else {
    o += "<table><tr><th>#</th><th>t_detect (s)</th><th>joint</th><th>tau_ext "
         "(N·m)</th><th>threshold (N·m)</th></tr>\n";
    for (std::size_t i = 0; i < r.events.size(); ++i) {
      const auto& e = r.events[i];
      fmt::format_to(out, "<tr><td>{}</td><td>{:.4f}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                     i + 1, e.t_detect, e.joint, num(e.residual), num(e.threshold));
    }
    o += "</table>\n";
  }
  o += "<table><tr><th class=\"l\">joint</th><th>max |tau_ext| at rest</th><th>max |tau_ext| "
       "moving</th></tr>\n";
  for (int j = 0; j < n; ++j) {
    fmt::format_to(out, "<tr><td class=\"l\">{} {}</td><td>{}</td><td>{}</td></tr>\n", j + 1,
                   esc(in.joint_names[static_cast<std::size_t>(j)]),
                   j < r.max_rest.size() ? num(r.max_rest[j]) : "-",
                   j < r.max_moving.size() ? num(r.max_moving[j]) : "-");
  }
  o += "</table>\n";
  o += format_thresholds_section(in);
  o += "<h2>Timeline</h2>\n<p>tau_ext (min/max per pixel column) with ± the threshold in "
       "force; events as red lines (solid on the isolated joint); ground-truth contact shaded when "
       "the log has it.</p>\n";

  // Contact intervals as one band series with NaN breaks.
  std::vector<std::pair<double, double>> contact;
  for (std::size_t k = 0; k < log.contact.size() && k < log.n_samples(); ++k) {
    if (!(log.contact[k] > 0.5)) continue;
    if (!contact.empty() && k > 0 && log.contact[k - 1] > 0.5)
      contact.back().second = log.t[k];
    else
      contact.emplace_back(log.t[k], log.t[k]);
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
                fmt::format("joint {}: {} external torque estimate", j + 1,
                            in.joint_names[static_cast<std::size_t>(j)]));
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
      for (const auto& e : r.events)
        p.vline(e.t_detect, e.joint == j + 1 ? "#d62728" : "#e99", "event", e.joint != j + 1);
      o += p.render();
    }
  }
  o += detail::html_provenance(in.provenance);
  o += "</body>\n</html>\n";
  return o;
}

void write_detection_report(const std::string& path, const DetectionReportInputs& in,
                            const std::vector<std::string>& inputs) {
  write_file_atomically(path, format_detection_report(in), inputs);
}

}  // namespace ident::report
