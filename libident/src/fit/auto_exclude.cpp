// --auto-exclude for fit_friction (FrictionFitOptions::auto_exclude, friction_fit_steps.hpp): find
// the runs where a joint's residual jumps, drop their rows, refit; up to three passes.

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "friction_fit_steps.hpp"

namespace ident::friction_steps {
namespace {

/// One pass of --auto-exclude for one joint (FrictionFitOptions::auto_exclude): the current fit's
/// residual, its robust scale per speed band (the residual grows with speed without any contact),
/// runs where it exceeds auto_exclude_sigma x that scale for at least 2 / K, widened by 3 / K; the
/// rows inside are dropped (rows and their row_* kept in step) and `refit` called on the rest.
/// Returns the segments (empty: nothing dropped); *fraction gets the share of the rows they hold,
/// and nothing is dropped when it exceeds auto_exclude_max_fraction.
std::vector<TimeSegment> auto_exclude_pass(
    RegressionRows& rows, std::vector<double>& row_t, std::vector<double>& row_v,
    std::vector<int>& row_log, const JointFitDetail& d, double K, const FrictionFitOptions& opt,
    double* fraction_out, const std::function<void(const StreamingLeastSquares&)>& refit) {
  // A run touching a segment of an earlier pass (within 3 / K) is that contact's tail: any length.
  const int m = rows.m;
  const std::size_t R = rows.rows();
  const Eigen::VectorXd th = d.theta.unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; });
  std::vector<double> e(R);
  for (std::size_t i = 0; i < R; ++i) {
    double f = 0.0;
    for (int c = 0; c < m; ++c)
      f += rows.w[i * static_cast<std::size_t>(m) + static_cast<std::size_t>(c)] * th[c];
    e[i] = std::abs(rows.y[i] - f);
  }
  // Speed bands: 8 quantiles of |dq| over the rows; the scale of each is 1.4826 MAD of |e| in it.
  constexpr int kBands = 8;
  std::vector<double> v = row_v;
  std::sort(v.begin(), v.end());
  double edges[kBands + 1];
  for (int b = 0; b <= kBands; ++b)
    edges[b] = v[std::min(R - 1, R * static_cast<std::size_t>(b) / kBands)];
  auto band_of = [&](double x) {
    int b = 0;
    while (b + 1 < kBands && x > edges[b + 1]) ++b;
    return b;
  };
  std::vector<std::vector<double>> in_band(kBands);
  for (std::size_t i = 0; i < R; ++i)
    in_band[static_cast<std::size_t>(band_of(row_v[i]))].push_back(e[i]);
  // Floor of the scale: 1e-3 of the rms of y (noise-free data would otherwise flag rounding).
  double y2 = 0.0;
  for (double yi : rows.y) y2 += yi * yi;
  const double floor_scale = 1e-3 * std::sqrt(y2 / static_cast<double>(R));
  double scale[kBands];
  for (int b = 0; b < kBands; ++b) {
    std::vector<double>& x = in_band[static_cast<std::size_t>(b)];
    if (x.empty()) {
      scale[b] = std::numeric_limits<double>::infinity();
      continue;
    }
    std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2), x.end());
    scale[b] = std::max(1.4826 * x[x.size() / 2], floor_scale);
  }
  // A contact holds the residual up for longer than the observer's memory; a model mismatch at a
  // velocity reversal or a breakaway decays within it: only runs of consecutive rows above the
  // threshold lasting at least 2 / K count. Each is widened by 3 / K on both sides.
  const double margin = 3.0 / K, min_run = 2.0 / K;
  std::vector<TimeSegment> segments;  // in row order: by log, then time
  for (std::size_t i = 0; i < R;) {
    if (!(e[i] > opt.auto_exclude_sigma * scale[band_of(row_v[i])])) {
      ++i;
      continue;
    }
    std::size_t end = i + 1;
    while (end < R && row_log[end] == row_log[i] &&
           e[end] > opt.auto_exclude_sigma * scale[band_of(row_v[end])])
      ++end;
    const double start_t = row_t[i], end_t = row_t[end - 1];
    bool tail = false;
    for (const TimeSegment& p : d.auto_excluded) {
      tail = tail || (p.log == row_log[i] && start_t <= p.t1 + margin && end_t >= p.t0 - margin);
    }
    if (end_t - start_t >= min_run || tail) {
      const double t0 = start_t - margin, t1 = end_t + margin;
      if (!segments.empty() && segments.back().log == row_log[i] && t0 <= segments.back().t1) {
        segments.back().t1 = t1;
      } else {
        segments.push_back(TimeSegment{row_log[i], t0, t1});
      }
    }
    i = end;
  }
  std::vector<char> out(R, 0);
  std::size_t excluded = 0;
  for (std::size_t i = 0, g = 0; i < R && g < segments.size(); ++i) {
    while (g < segments.size() && (segments[g].log < row_log[i] ||
                                   (segments[g].log == row_log[i] && segments[g].t1 < row_t[i])))
      ++g;
    if (g < segments.size() && segments[g].log == row_log[i] && row_t[i] >= segments[g].t0) {
      out[i] = 1;
      ++excluded;
    }
  }
  *fraction_out = static_cast<double>(excluded) / static_cast<double>(R);
  if (excluded == 0 || *fraction_out > opt.auto_exclude_max_fraction)
    return excluded == 0 ? std::vector<TimeSegment>{} : segments;
  StreamingLeastSquares ls(m);
  RegressionRows kept;
  kept.m = m;
  std::vector<double> kt, kv;
  std::vector<int> kl;
  for (std::size_t i = 0; i < R; ++i) {
    if (out[i]) continue;
    ls.add(&rows.w[i * static_cast<std::size_t>(m)], rows.y[i]);
    kept.add(&rows.w[i * static_cast<std::size_t>(m)], rows.y[i]);
    kt.push_back(row_t[i]);
    kv.push_back(row_v[i]);
    kl.push_back(row_log[i]);
  }
  rows = std::move(kept);
  row_t = std::move(kt);
  row_v = std::move(kv);
  row_log = std::move(kl);
  refit(ls);
  return segments;
}

}  // namespace

void auto_exclude(int j, std::size_t n_logs, double K, const FrictionFitOptions& opt,
                  JointAccumulator& a, JointFitDetail& d,
                  const std::function<void(const StreamingLeastSquares&)>& refit,
                  std::vector<std::string>& notes) {
  // Up to three passes: the first fit is pulled by the contacts, so its residual's scale is
  // too large; each refit sharpens the next pass.
  const std::size_t rows0 = a.rows.rows();
  for (int pass = 0; pass < 3; ++pass) {
    double fraction = 0.0;
    std::vector<TimeSegment> seg =
        auto_exclude_pass(a.rows, a.row_t, a.row_v, a.row_log, d, K, opt, &fraction, refit);
    if (seg.empty()) break;
    if (fraction > opt.auto_exclude_max_fraction) {
      notes.push_back(
          fmt::format("joint {}: auto-exclusion: the residual jumps on {:.1f} % of the rows (more "
                      "than {:.0f} %): no more "
                      "left out (check the model; exclude known contacts)",
                      j + 1, 100.0 * fraction, 100.0 * opt.auto_exclude_max_fraction));
      break;
    }
    d.auto_excluded.insert(d.auto_excluded.end(), seg.begin(), seg.end());
  }
  if (d.auto_excluded.empty()) return;
  std::sort(d.auto_excluded.begin(), d.auto_excluded.end(),
            [](const TimeSegment& x, const TimeSegment& y) {
              return x.log != y.log ? x.log < y.log : x.t0 < y.t0;
            });
  std::vector<TimeSegment> merged;
  for (const TimeSegment& sg : d.auto_excluded) {
    if (!merged.empty() && merged.back().log == sg.log && sg.t0 <= merged.back().t1) {
      merged.back().t1 = std::max(merged.back().t1, sg.t1);
    } else {
      merged.push_back(sg);
    }
  }
  d.auto_excluded = std::move(merged);
  std::string list;
  for (std::size_t g = 0; g < std::min<std::size_t>(d.auto_excluded.size(), 5); ++g) {
    const TimeSegment& sg = d.auto_excluded[g];
    list += fmt::format("{}{}{:.3f}-{:.3f} s", g ? ", " : "",
                        n_logs > 1 ? fmt::format("log {} ", sg.log + 1) : "", sg.t0, sg.t1);
  }
  notes.push_back(
      fmt::format("joint {}: auto-exclusion left out {} ({:.1f} % of the rows; residual above {} "
                  "robust sigma of its "
                  "speed band for >= 2/K): {}{}",
                  j + 1, count_text(d.auto_excluded.size(), "segment"),
                  100.0 * static_cast<double>(rows0 - a.rows.rows()) / static_cast<double>(rows0),
                  opt.auto_exclude_sigma, list, d.auto_excluded.size() > 5 ? ", ..." : ""));
}

}  // namespace ident::friction_steps
