// The residual envelope of the fit logs (header: the residual, the bins, the screening).

#include "ident/fit/residual_envelope.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <stdexcept>

#include "ident/core/error.hpp"
#include "ident/core/parallel.hpp"
#include "ident/observe/filter.hpp"
#include "ident/observe/observer_run.hpp"
#include "ident/runtime/detector.hpp"
#include "ident/runtime/detector_config.hpp"
#include "friction_fit_steps.hpp"

namespace ident {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// One joint's counted samples over every log, in time order.
struct JointSamples {
  std::vector<double> a;      ///< |tau_ext|, N·m
  std::vector<double> speed;  ///< |dq|, rad/s
  std::vector<double> t;      ///< s, the log's clock
  std::vector<int> log;       ///< index into the logs
  /// 1 where the rest threshold applies: at rest (|dq| < eps) for the detector's rest_settle
  std::vector<std::uint8_t> rest;
};

/// Geometric bin edges eps * ratio^i (i >= 1) up to and including v_max; edges[0] = eps.
std::vector<double> geometric_edges(double eps, double v_max, double ratio) {
  std::vector<double> edges{eps};
  // A deadband of 0 has no scale: start the geometry at 1e-3 v_max.
  double e = eps > 0.0 ? eps : 1e-3 * v_max;
  while (e * ratio < v_max) {
    e *= ratio;
    if (e > edges.back()) edges.push_back(e);
  }
  edges.push_back(v_max);
  return edges;
}

/// Index of the bin (edges[i], edges[i+1]] holding `v` (bin 0 from edges[0] inclusive).
std::size_t bin_of(const std::vector<double>& edges, double v) {
  const auto it = std::lower_bound(edges.begin() + 1, edges.end() - 1, v);
  return static_cast<std::size_t>(it - (edges.begin() + 1));
}

/// 1.4826 x median of `x` (copied); 0 when empty.
double robust_scale(std::vector<double> x) {
  if (x.empty()) return 0.0;
  const auto mid = x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2);
  std::nth_element(x.begin(), mid, x.end());
  return 1.4826 * *mid;
}

/// Marks (keep = 0) the samples of contact-like runs (header comment, "Screening") and returns
/// how many the runs hold; marks nothing when that exceeds max_fraction of the samples.
std::size_t screen(const JointSamples& s, const std::vector<double>& edges, double K,
                   const EnvelopeOptions& o, std::vector<char>& keep) {
  const std::size_t N = s.a.size();
  const std::size_t bins = edges.size() - 1;
  // Class 0: at rest; class 1 + b: speed bin b.
  std::vector<std::vector<double>> in_class(bins + 1);
  std::vector<double> moving;
  auto class_of = [&](std::size_t i) {
    return s.rest[i] ? std::size_t{0} : 1 + bin_of(edges, s.speed[i]);
  };
  for (std::size_t i = 0; i < N; ++i) {
    if (!keep[i]) continue;
    in_class[class_of(i)].push_back(s.a[i]);
    if (!s.rest[i]) moving.push_back(s.a[i]);
  }
  const double floor_scale = robust_scale(moving);
  std::vector<double> limit(bins + 1);
  for (std::size_t c = 0; c <= bins; ++c) {
    const double sc = std::max(robust_scale(in_class[c]), floor_scale);
    // No scale at all (a residual of exact zeros): nothing can be told apart.
    limit[c] = sc > 0.0 ? o.screen_sigma * sc : std::numeric_limits<double>::infinity();
  }
  // Candidate runs, each with its window (widened by 3/K) and its peak.
  struct Run {
    std::size_t w0, w1;  ///< window [w0, w1) of sample indices
    double peak;
    std::size_t peak_class;
  };
  const double min_run = o.screen_min_run / K, margin = 3.0 / K;
  std::vector<Run> runs;
  std::vector<char> candidate(N, 0);
  for (std::size_t i = 0; i < N;) {
    if (!(keep[i] && s.a[i] > limit[class_of(i)])) {
      ++i;
      continue;
    }
    std::size_t end = i;
    bool rest = false;
    Run run{i, i, 0.0, 0};
    while (end < N && s.log[end] == s.log[i] && keep[end] && s.a[end] > limit[class_of(end)]) {
      rest = rest || s.rest[end];
      if (s.a[end] > run.peak) {
        run.peak = s.a[end];
        run.peak_class = class_of(end);
      }
      ++end;
    }
    if (rest || s.t[end - 1] - s.t[i] >= min_run) {
      const double t0 = s.t[i] - margin, t1 = s.t[end - 1] + margin;
      while (run.w0 > 0 && s.log[run.w0 - 1] == s.log[i] && s.t[run.w0 - 1] >= t0) --run.w0;
      run.w1 = end;
      while (run.w1 < N && s.log[run.w1] == s.log[i] && s.t[run.w1] <= t1) ++run.w1;
      for (std::size_t k = run.w0; k < run.w1; ++k) candidate[k] = 1;
      runs.push_back(run);
    }
    i = end;
  }
  if (runs.empty()) return 0;
  // The bulk's bound per class, without any candidate: a run is a contact only when it stands out
  // from it by screen_ratio (a rare excursion of the size of the bound is the arm's own).
  std::vector<std::vector<double>> bulk(bins + 1);
  for (std::size_t i = 0; i < N; ++i)
    if (keep[i] && !candidate[i]) bulk[class_of(i)].push_back(s.a[i]);
  std::vector<double> bound(bins + 1);
  for (std::size_t c = 0; c <= bins; ++c) {
    const double qb = envelope_quantile(bulk[c], o.quantile);
    bound[c] = std::isnan(qb) ? 0.0 : qb;
  }
  std::vector<char> out(N, 0);
  std::size_t marked = 0;
  for (const Run& run : runs) {
    if (!(run.peak > o.screen_ratio * bound[run.peak_class])) continue;
    for (std::size_t k = run.w0; k < run.w1; ++k) out[k] = 1;
  }
  for (std::size_t i = 0; i < N; ++i) marked += out[i] && keep[i] ? 1 : 0;
  if (static_cast<double>(marked) > o.screen_max_fraction * static_cast<double>(N)) return marked;
  for (std::size_t i = 0; i < N; ++i)
    if (out[i]) keep[i] = 0;
  return marked;
}

/// Rest quantile and the merged speed bins of one joint from its kept samples.
ResidualEnvelope envelope_of(const JointSamples& s, const std::vector<char>& keep,
                             const std::vector<double>& edges, const EnvelopeOptions& o) {
  ResidualEnvelope e;
  e.quantile = o.quantile;
  std::vector<double> rest;
  const std::size_t bins = edges.size() - 1;
  std::vector<std::vector<double>> in_bin(bins);
  for (std::size_t i = 0; i < s.a.size(); ++i) {
    if (!keep[i]) continue;
    if (s.rest[i])
      rest.push_back(s.a[i]);
    else
      in_bin[bin_of(edges, s.speed[i])].push_back(s.a[i]);
  }
  e.rest_samples = rest.size();
  e.rest = envelope_quantile(rest, o.quantile);
  // Merge from the slow end until a bin holds min_samples; a short remainder joins the last bin.
  const double min_samples = std::ceil(o.min_tail / std::max(1.0 - o.quantile, 1e-12));
  std::vector<std::vector<double>> merged;
  std::vector<double> upper;
  std::vector<double> cur;
  for (std::size_t b = 0; b < bins; ++b) {
    cur.insert(cur.end(), in_bin[b].begin(), in_bin[b].end());
    if (static_cast<double>(cur.size()) >= min_samples) {
      merged.push_back(std::move(cur));
      upper.push_back(edges[b + 1]);
      cur.clear();
    }
  }
  if (!cur.empty()) {
    if (merged.empty()) {
      merged.push_back(std::move(cur));
      upper.push_back(edges.back());
    } else {
      merged.back().insert(merged.back().end(), cur.begin(), cur.end());
      upper.back() = edges.back();
    }
  }
  const auto m = static_cast<Eigen::Index>(merged.size());
  e.speed.resize(m);
  e.moving.resize(m);
  for (Eigen::Index b = 0; b < m; ++b) {
    std::vector<double>& x = merged[static_cast<std::size_t>(b)];
    e.speed[b] = upper[static_cast<std::size_t>(b)];
    e.moving_samples.push_back(x.size());
    e.moving[b] = envelope_quantile(x, o.quantile);
  }
  return e;
}

/// Samples [k0, k1) of `log` (t, q, dq, tau, dq_des: what the detector reads).
Log slice(const Log& log, Eigen::Index k0, Eigen::Index k1) {
  Log s;
  s.path = log.path;
  s.n_joints = log.n_joints;
  s.t.assign(log.t.begin() + k0, log.t.begin() + k1);
  s.q = log.q.middleCols(k0, k1 - k0);
  s.dq = log.dq.middleCols(k0, k1 - k0);
  s.tau = log.tau.middleCols(k0, k1 - k0);
  s.has_dq_des = log.has_dq_des;
  if (log.has_dq_des) s.dq_des = log.dq_des.middleCols(k0, k1 - k0);
  s.has_temperature = log.has_temperature;
  if (log.has_temperature) s.temperature = log.temperature.middleCols(k0, k1 - k0);
  return s;
}

/// The pieces of `log` the detector runs its observer over without a restart: a step longer than
/// max_step is a gap, the sample after it and the next kConfirmSamples - 1 are flagged (not
/// valid) and the observer restarts at the one after them (runtime/detector.hpp). [k0, k1) each.
std::vector<std::pair<Eigen::Index, Eigen::Index>> pieces(const Log& log, double max_step) {
  std::vector<std::pair<Eigen::Index, Eigen::Index>> out;
  const auto N = static_cast<Eigen::Index>(log.n_samples());
  Eigen::Index k0 = 0;
  for (Eigen::Index k = 1; k < N; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    if (log.t[ku] - log.t[ku - 1] <= max_step) continue;
    out.emplace_back(k0, k);
    k0 = k + runtime::kConfirmSamples;
  }
  if (k0 < N) out.emplace_back(k0, N);
  return out;
}

bool excluded(const std::vector<TimeSegment>& segments, int log, double t) {
  for (const TimeSegment& g : segments)
    if ((g.log < 0 || g.log == log) && t >= g.t0 && t <= g.t1) return true;
  return false;
}

/// tau_ext of one observer run (a log, or a piece of one) into each joint's samples, and the
/// largest |tau_ext| at rest and moving into `res`.
void add_samples(const RobotModel& model, const FrictionFile& friction, const Log& log, int l,
                 const EnvelopeOptions& o, std::vector<JointSamples>& samples,
                 EnvelopeResult& res) {
  const Eigen::MatrixXd tau_ext = detector_residual(model, friction, log);
  // Unresolved stops (runtime::CalibrationScreen): velocity steps between two samples that the
  // observer cannot follow, whatever the model; left out with the observer's 3/K tail.
  std::vector<std::uint8_t> stop(log.n_samples(), 0);
  if (o.stops.enabled) {
    Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic> at_rest(model.dof(),
                                                                        tau_ext.cols());
    for (int j = 0; j < model.dof(); ++j)
      for (Eigen::Index k = 0; k < tau_ext.cols(); ++k)
        at_rest(j, k) = std::abs(log.dq(j, k)) < friction.velocity_deadband[j] ? 1 : 0;
    const double k_min = friction.observer_gain.size() ? friction.observer_gain.minCoeff() : 25.0;
    const double tail = o.stops.stop_tail >= 0.0 ? o.stops.stop_tail : 3.0 / k_min;
    std::size_t found = 0;
    stop = runtime::unresolved_stops(log, at_rest, tail, o.stops, &found);
    res.stops += found;
    for (Eigen::Index k = 1; k < tau_ext.cols(); ++k)
      if (stop[static_cast<std::size_t>(k)]) ++res.stop_samples;
  }
  // Per joint: its own samples and maxima (one joint per task).
  parallel_for(model.dof(), [&](std::ptrdiff_t jb, std::ptrdiff_t je) {
    for (int j = static_cast<int>(jb); j < static_cast<int>(je); ++j) {
      JointSamples& s = samples[static_cast<std::size_t>(j)];
      const double eps = friction.velocity_deadband[j];
      // runtime::Detector's rule: the rest threshold once the joint has been in its deadband for
      // rest_settle s (< 0: 3/K), so a velocity reversal's samples count as moving.
      const double K = friction.observer_gain.size() == model.dof() ? friction.observer_gain[j]
                       : friction.observer_gain.size()              ? friction.observer_gain[0]
                                                                    : 25.0;
      const double settle = o.rest_settle >= 0.0 ? o.rest_settle : 3.0 / K;
      double since = std::abs(log.dq(j, 0)) < eps ? log.t.front() : kNaN;
      for (Eigen::Index k = 1; k < tau_ext.cols(); ++k) {
        const double t = log.t[static_cast<std::size_t>(k)];
        const double a = std::abs(tau_ext(j, k)), v = std::abs(log.dq(j, k));
        if (!(v < eps))
          since = kNaN;
        else if (std::isnan(since))
          since = t;
        const bool rest = v < eps && t - since >= settle - 1e-9;
        if (excluded(o.exclude, l, t) || stop[static_cast<std::size_t>(k)]) continue;
        double& mx = rest ? res.max_rest[j] : res.max_moving[j];
        mx = std::max(mx, a);
        s.a.push_back(a);
        s.speed.push_back(v);
        s.t.push_back(t);
        s.log.push_back(l);
        s.rest.push_back(rest ? 1 : 0);
      }
    }
  });
}

}  // namespace

double envelope_quantile(std::vector<double>& values, double q) {
  if (values.empty()) return kNaN;
  const double N = static_cast<double>(values.size());
  // ceil(q N)-th smallest, 1-based; q N is rounded first so that q = 0.999, N = 1000 gives 999.
  const double rank = std::ceil(std::round(q * N * 1e9) / 1e9);
  const std::size_t k = static_cast<std::size_t>(std::clamp(rank, 1.0, N)) - 1;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

Eigen::MatrixXd detector_residual(const RobotModel& model, const FrictionFile& friction,
                                  const Log& log) {
  const int n = model.dof();
  friction_steps::check_log_and_friction(model, friction, log);
  // As runtime::Detector: logged dq, the torque read as sampled, the file's gains and step.
  ObserverOptions oo;
  oo.gain = friction.observer_gain;
  oo.discretization = friction.discretization.value_or(Discretization::kExact);
  const ObserverRun run = run_observer(model, log, oo);
  const runtime::FrictionSet fs = runtime::friction_set(friction);
  const Eigen::MatrixXd& dq_des = log.has_dq_des ? log.dq_des : log.dq;
  const auto N = static_cast<Eigen::Index>(log.n_samples());
  Eigen::MatrixXd tau_ext = Eigen::MatrixXd::Zero(n, N);
  const FrictionTerms& terms = friction.terms;
  const bool temps = terms.temperature && log.has_temperature && log.temperature.cols() > 0;
  // Each joint's replay is its own (hold sign, filter state): one joint per task.
  parallel_for(n, [&](std::ptrdiff_t b, std::ptrdiff_t e) {
    for (int j = static_cast<int>(b); j < static_cast<int>(e); ++j) {
      const double eps = friction.velocity_deadband[j];
      const double K = run.gain[j];
      double hold = 0.0, filtered = 0.0, raw = 0.0;
      for (Eigen::Index k = 0; k < N; ++k) {
        const double dq = log.dq(j, k);
        const double r = run.r(j, k);
        const double temp = temps ? log.temperature(j, k) : kNaN;
        // With terms: runtime_friction itself, with this sample's temperature and tau_l = tau - r
        // (the runtime convention).
        const double x = terms.any() ? runtime::runtime_friction(fs, j, dq, dq_des(j, k), hold,
                                                                 temp, log.tau(j, k) - r)
                                     : runtime::runtime_friction(fs, j, dq, dq_des(j, k), hold);
        const bool rest = std::abs(dq) < eps;
        if (rest) {
          // The band the detector clips r to at rest, at this sample's temperature.
          const runtime::HoldBand band = runtime::hold_band(fs, j, temp);
          filtered = std::clamp(r, -band.down, band.up);
          raw = filtered;
        } else if (k == 0) {
          filtered = 0.0;
        } else {
          const auto ku = static_cast<std::size_t>(k);
          filtered =
              filter_step(K, log.t[ku] - log.t[ku - 1], oo.discretization).apply(filtered, raw, x);
        }
        if (!rest) raw = x;
        tau_ext(j, k) = k == 0 ? 0.0 : r - filtered;
      }
    }
  });
  return tau_ext;
}

EnvelopeResult residual_envelope(const RobotModel& model, const FrictionFile& friction,
                                 const std::vector<const Log*>& logs, const EnvelopeOptions& o) {
  if (!(o.quantile > 0.0 && o.quantile <= 1.0))
    throw std::invalid_argument(
        fmt::format("envelope: quantile must be in (0, 1], got {}", o.quantile));
  if (!(o.bin_ratio > 1.0) || !std::isfinite(o.bin_ratio))
    throw std::invalid_argument("envelope: bin_ratio must be finite and > 1");
  if (!(o.min_tail > 0.0) || !std::isfinite(o.min_tail))
    throw std::invalid_argument("envelope: min_tail must be finite and > 0");
  const int n = model.dof();
  std::vector<JointSamples> samples(static_cast<std::size_t>(n));
  EnvelopeResult res;
  res.max_rest = Eigen::VectorXd::Zero(n);
  res.max_moving = Eigen::VectorXd::Zero(n);
  std::size_t total = 0;
  for (const Log* l : logs) total += l->n_samples();
  for (JointSamples& s : samples) {
    s.a.reserve(total);
    s.speed.reserve(total);
    s.t.reserve(total);
    s.log.reserve(total);
    s.rest.reserve(total);
  }
  for (std::size_t l = 0; l < logs.size(); ++l) {
    for (const auto& [k0, k1] : pieces(*logs[l], o.max_step)) {
      // A whole log is passed as it is (a conditional expression would copy it).
      if (k0 == 0 && k1 == static_cast<Eigen::Index>(logs[l]->n_samples()))
        add_samples(model, friction, *logs[l], static_cast<int>(l), o, samples, res);
      else
        add_samples(model, friction, slice(*logs[l], k0, k1), static_cast<int>(l), o, samples, res);
    }
  }
  if (res.stops > 0) {
    res.notes.push_back(fmt::format(
        "envelope: {} samples in {} unresolved stop(s) left out (a velocity step between two "
        "samples the observer cannot follow, and its 3/K tail)",
        res.stop_samples, res.stops));
  }
  // Per joint (one per task): its screening and bins; the notes in joint order afterwards.
  res.screened.assign(static_cast<std::size_t>(n), 0);
  res.joints.assign(static_cast<std::size_t>(n), ResidualEnvelope{});
  std::vector<std::string> joint_note(static_cast<std::size_t>(n));
  parallel_for(n, [&](std::ptrdiff_t jb, std::ptrdiff_t je) {
    for (int j = static_cast<int>(jb); j < static_cast<int>(je); ++j) {
      const auto ju = static_cast<std::size_t>(j);
      const JointSamples& s = samples[ju];
      const double eps = friction.velocity_deadband[j];
      double v_max = 0.0;
      for (double v : s.speed) v_max = std::max(v_max, v);
      const std::vector<double> edges = v_max >= eps && v_max > 0.0
                                            ? geometric_edges(eps, v_max, o.bin_ratio)
                                            : std::vector<double>{eps, std::max(eps, 1e-300)};
      std::vector<char> keep(s.a.size(), 1);
      std::size_t left_out = 0;
      if (o.screen) {
        const std::size_t N = s.a.size();
        const std::size_t flagged = screen(s, edges, friction.observer_gain[j], o, keep);
        left_out = N - static_cast<std::size_t>(std::count(keep.begin(), keep.end(), 1));
        // screen() keeps everything when its runs exceed the budget; say so.
        if (flagged > left_out) {
          joint_note[ju] = fmt::format(
              "joint {}: envelope: residual runs above {} robust sigma cover {:.1f} % of the "
              "samples (more than {:.0f} %): taken as the model's normal behaviour, none left "
              "out",
              j + 1, o.screen_sigma, 100.0 * static_cast<double>(flagged) / static_cast<double>(N),
              100.0 * o.screen_max_fraction);
        }
      }
      res.screened[ju] = left_out;
      res.joints[ju] = envelope_of(s, keep, edges, o);
    }
  });
  for (std::string& note : joint_note)
    if (!note.empty()) res.notes.push_back(std::move(note));
  return res;
}

}  // namespace ident
