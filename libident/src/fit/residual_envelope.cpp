// The residual envelope of the fit logs (header: the residual, the bins, the screening).

#include "ident/fit/residual_envelope.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <fmt/format.h>
#include <functional>
#include <limits>
#include <stdexcept>
#include <type_traits>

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

/// The double nearest to the shortest decimal that reads back as `x`: a float's value without
/// the binary digits beyond its precision (4.0514321, not 4.051432132720947).
double shortest(float x) {
  if (!std::isfinite(x)) return x;
  return std::strtod(fmt::format("{}", x).c_str(), nullptr);
}

/// envelope_quantile() for doubles or floats (a float's as shortest() gives it).
template <typename T>
double quantile_of(std::vector<T>& values, double q) {
  if (values.empty()) return kNaN;
  const double N = static_cast<double>(values.size());
  // ceil(q N)-th smallest, 1-based; q N is rounded first so that q = 0.999, N = 1000 gives 999.
  const double rank = std::ceil(std::round(q * N * 1e9) / 1e9);
  const std::size_t k = static_cast<std::size_t>(std::clamp(rank, 1.0, N)) - 1;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  if constexpr (std::is_same_v<T, float>)
    return shortest(values[k]);
  else
    return values[k];
}

/// The counted samples of every log, in time order: the same for every joint (the exclusions and
/// the unresolved stops are per sample). Each joint's |tau_ext| at them is a float, negative at
/// rest (the sign bit: -0 for a rest sample of 0): 4 bytes a sample and joint, the time, speed and
/// log coming from the log itself. The envelope's bounds are quantiles of these floats, within
/// 6e-8 (relative) of the same quantiles in double.
struct Counted {
  std::vector<const Log*> logs;
  std::vector<std::uint32_t> k;       ///< the sample in its log
  std::vector<std::size_t> begin;     ///< first counted sample of each log; begin.back() = k.size()
  std::vector<std::vector<float>> a;  ///< per joint, per counted sample: +-|tau_ext|, N·m
};

/// One joint's view of the counted samples.
struct JointSamples {
  const Counted& c;
  int j;
  [[nodiscard]] std::size_t size() const { return c.k.size(); }
  [[nodiscard]] double a(std::size_t i) const {
    return std::abs(c.a[static_cast<std::size_t>(j)][i]);
  }
  [[nodiscard]] bool rest(std::size_t i) const {
    return std::signbit(c.a[static_cast<std::size_t>(j)][i]);
  }
  /// The log of counted sample i (logs are few: a short search).
  [[nodiscard]] std::size_t log_of(std::size_t i) const {
    return static_cast<std::size_t>(std::upper_bound(c.begin.begin(), c.begin.end(), i) -
                                    c.begin.begin()) -
           1;
  }
  [[nodiscard]] double t(std::size_t l, std::size_t i) const { return c.logs[l]->t[c.k[i]]; }
  [[nodiscard]] double speed(std::size_t l, std::size_t i) const {
    return std::abs(c.logs[l]->dq(j, static_cast<Eigen::Index>(c.k[i])));
  }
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

/// 1.4826 x median of `x` (reordered); 0 when empty.
template <typename T>
double robust_scale(std::vector<T>& x) {
  if (x.empty()) return 0.0;
  const auto mid = x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2);
  std::nth_element(x.begin(), mid, x.end());
  return 1.4826 * *mid;
}

/// The class of every counted sample of joint s.j: 0 at rest, 1 + b in speed bin b.
std::vector<std::uint16_t> classes_of(const JointSamples& s, const std::vector<double>& edges) {
  std::vector<std::uint16_t> cls(s.size());
  for (std::size_t l = 0; l + 1 < s.c.begin.size(); ++l)
    for (std::size_t i = s.c.begin[l]; i < s.c.begin[l + 1]; ++i)
      cls[i] = s.rest(i) ? 0 : static_cast<std::uint16_t>(1 + bin_of(edges, s.speed(l, i)));
  return cls;
}

/// Marks (keep = 0) the samples of contact-like runs (header comment, "Screening") and returns
/// how many the runs hold; marks nothing when that exceeds max_fraction of the samples.
std::size_t screen(const JointSamples& s, const std::vector<double>& edges,
                   const std::vector<std::uint16_t>& cls, double K, const EnvelopeOptions& o,
                   std::vector<char>& keep) {
  const std::size_t N = s.size();
  const std::size_t bins = edges.size() - 1;
  // The scale floor: the robust scale of every moving sample (its copy freed before the classes').
  double floor_scale = 0.0;
  {
    std::vector<float> moving;
    for (std::size_t i = 0; i < N; ++i)
      if (keep[i] && !s.rest(i)) moving.push_back(static_cast<float>(s.a(i)));
    floor_scale = robust_scale(moving);
  }
  std::vector<double> limit(bins + 1);
  {
    std::vector<std::vector<float>> in_class(bins + 1);
    for (std::size_t i = 0; i < N; ++i)
      if (keep[i]) in_class[cls[i]].push_back(static_cast<float>(s.a(i)));
    for (std::size_t c = 0; c <= bins; ++c) {
      const double sc = std::max(robust_scale(in_class[c]), floor_scale);
      // No scale at all (a residual of exact zeros): nothing can be told apart.
      limit[c] = sc > 0.0 ? o.screen_sigma * sc : std::numeric_limits<double>::infinity();
    }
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
  for (std::size_t l = 0; l + 1 < s.c.begin.size(); ++l) {
    const std::size_t lb = s.c.begin[l], le = s.c.begin[l + 1];
    for (std::size_t i = lb; i < le;) {
      if (!(keep[i] && s.a(i) > limit[cls[i]])) {
        ++i;
        continue;
      }
      std::size_t end = i;
      bool rest = false;
      Run run{i, i, 0.0, 0};
      while (end < le && keep[end] && s.a(end) > limit[cls[end]]) {
        rest = rest || s.rest(end);
        if (s.a(end) > run.peak) {
          run.peak = s.a(end);
          run.peak_class = cls[end];
        }
        ++end;
      }
      if (rest || s.t(l, end - 1) - s.t(l, i) >= min_run) {
        const double t0 = s.t(l, i) - margin, t1 = s.t(l, end - 1) + margin;
        while (run.w0 > lb && s.t(l, run.w0 - 1) >= t0) --run.w0;
        run.w1 = end;
        while (run.w1 < le && s.t(l, run.w1) <= t1) ++run.w1;
        for (std::size_t k = run.w0; k < run.w1; ++k) candidate[k] = 1;
        runs.push_back(run);
      }
      i = end;
    }
  }
  if (runs.empty()) return 0;
  // The bulk's bound per class, without any candidate: a run is a contact only when it stands out
  // from it by screen_ratio (a rare excursion of the size of the bound is the arm's own).
  std::vector<double> bound(bins + 1);
  {
    std::vector<std::vector<float>> bulk(bins + 1);
    for (std::size_t i = 0; i < N; ++i)
      if (keep[i] && !candidate[i]) bulk[cls[i]].push_back(static_cast<float>(s.a(i)));
    for (std::size_t c = 0; c <= bins; ++c) {
      const double qb = quantile_of(bulk[c], o.quantile);
      bound[c] = std::isnan(qb) ? 0.0 : qb;
    }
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
                             const std::vector<double>& edges,
                             const std::vector<std::uint16_t>& cls, const EnvelopeOptions& o) {
  ResidualEnvelope e;
  e.quantile = o.quantile;
  const std::size_t bins = edges.size() - 1;
  std::vector<float> rest;
  std::vector<std::vector<float>> in_bin(bins);
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!keep[i]) continue;
    if (cls[i] == 0)
      rest.push_back(static_cast<float>(s.a(i)));
    else
      in_bin[cls[i] - 1].push_back(static_cast<float>(s.a(i)));
  }
  e.rest_samples = rest.size();
  e.rest = quantile_of(rest, o.quantile);
  // Merge from the slow end until a bin holds min_samples; a short remainder joins the last bin.
  const double min_samples = std::ceil(o.min_tail / std::max(1.0 - o.quantile, 1e-12));
  std::vector<std::vector<float>> merged;
  std::vector<double> upper;
  std::vector<float> cur;
  for (std::size_t b = 0; b < bins; ++b) {
    cur.insert(cur.end(), in_bin[b].begin(), in_bin[b].end());
    std::vector<float>().swap(in_bin[b]);  // its copy is in cur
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
    std::vector<float>& x = merged[static_cast<std::size_t>(b)];
    e.speed[b] = upper[static_cast<std::size_t>(b)];
    e.moving_samples.push_back(x.size());
    e.moving[b] = quantile_of(x, o.quantile);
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

/// detector_residual() block by block: `sink(k0, tau_ext)` with the n x nb residual of samples
/// [k0, k0 + nb) (the observer's blocks, ident/observe/observer_run.hpp).
void stream_detector_residual(
    const RobotModel& model, const FrictionFile& friction, const Log& log,
    const std::function<void(Eigen::Index, const Eigen::MatrixXd&)>& sink) {
  const int n = model.dof();
  friction_steps::check_log_and_friction(model, friction, log);
  // As runtime::Detector: logged dq, the torque read as sampled, the file's gains and step.
  ObserverOptions oo;
  oo.gain = friction.observer_gain;
  oo.discretization = friction.discretization.value_or(Discretization::kExact);
  const runtime::FrictionSet fs = runtime::friction_set(friction);
  const Eigen::MatrixXd& dq_des = log.has_dq_des ? log.dq_des : log.dq;
  const FrictionTerms& terms = friction.terms;
  const bool temps = terms.temperature && log.has_temperature && log.temperature.cols() > 0;
  // Each joint's replay state (hold sign, filter state), carried from block to block.
  std::vector<double> hold(static_cast<std::size_t>(n), 0.0), filtered(hold), raw(hold);
  Eigen::MatrixXd tau_ext;
  auto input = [&](Eigen::Index k0, Eigen::Index nb, Eigen::MatrixXd& dq, Eigen::MatrixXd& tau) {
    dq = log.dq.middleCols(k0, nb);
    tau = log.tau.middleCols(k0, nb);
  };
  stream_observer(model, log, oo, input, [&](const ObserverBlock& blk) {
    const Eigen::Index k0 = blk.k0, nb = blk.r.cols();
    tau_ext.resize(n, nb);
    // Each joint's replay is its own: one joint per task.
    parallel_for(n, [&](std::ptrdiff_t b, std::ptrdiff_t e) {
      for (int j = static_cast<int>(b); j < static_cast<int>(e); ++j) {
        const auto ju = static_cast<std::size_t>(j);
        const double eps = friction.velocity_deadband[j];
        const double K = blk.gain[j];
        for (Eigen::Index i = 0; i < nb; ++i) {
          const Eigen::Index k = k0 + i;
          const double dq = log.dq(j, k);
          const double r = blk.r(j, i);
          const double temp = temps ? log.temperature(j, k) : kNaN;
          // With terms: runtime_friction itself, with this sample's temperature and tau_l = tau
          // - r (the runtime convention).
          const double x = terms.any()
                               ? runtime::runtime_friction(fs, j, dq, dq_des(j, k), hold[ju], temp,
                                                           log.tau(j, k) - r)
                               : runtime::runtime_friction(fs, j, dq, dq_des(j, k), hold[ju]);
          const bool rest = std::abs(dq) < eps;
          if (rest) {
            // The band the detector clips r to at rest, at this sample's temperature.
            const runtime::HoldBand band = runtime::hold_band(fs, j, temp);
            filtered[ju] = std::clamp(r, -band.down, band.up);
            raw[ju] = filtered[ju];
          } else if (k == 0) {
            filtered[ju] = 0.0;
          } else {
            const auto ku = static_cast<std::size_t>(k);
            filtered[ju] = filter_step(K, log.t[ku] - log.t[ku - 1], oo.discretization)
                               .apply(filtered[ju], raw[ju], x);
          }
          if (!rest) raw[ju] = x;
          tau_ext(j, i) = k == 0 ? 0.0 : r - filtered[ju];
        }
      }
    });
    sink(k0, tau_ext);
  });
}

/// tau_ext of one observer run (a log, or a piece of one starting at sample `offset` of log l)
/// into the counted samples, and the largest |tau_ext| at rest and moving into `res`.
void add_samples(const RobotModel& model, const FrictionFile& friction, const Log& log, int l,
                 std::size_t offset, const EnvelopeOptions& o, Counted& c, EnvelopeResult& res) {
  const int n = model.dof();
  const auto N = static_cast<Eigen::Index>(log.n_samples());
  // Unresolved stops (runtime::CalibrationScreen): velocity steps between two samples that the
  // observer cannot follow, whatever the model; left out with the observer's 3/K tail.
  std::vector<std::uint8_t> stop(log.n_samples(), 0);
  if (o.stops.enabled) {
    Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic> at_rest(n, N);
    for (int j = 0; j < n; ++j)
      for (Eigen::Index k = 0; k < N; ++k)
        at_rest(j, k) = std::abs(log.dq(j, k)) < friction.velocity_deadband[j] ? 1 : 0;
    const double k_min = friction.observer_gain.size() ? friction.observer_gain.minCoeff() : 25.0;
    const double tail = o.stops.stop_tail >= 0.0 ? o.stops.stop_tail : 3.0 / k_min;
    std::size_t found = 0;
    stop = runtime::unresolved_stops(log, at_rest, tail, o.stops, &found);
    res.stops += found;
    for (Eigen::Index k = 1; k < N; ++k)
      if (stop[static_cast<std::size_t>(k)]) ++res.stop_samples;
  }
  // Per joint: runtime::Detector's rule, the rest threshold once the joint has been in its
  // deadband for rest_settle s (< 0: 3/K), so a velocity reversal's samples count as moving. The
  // time since the joint entered the deadband is carried from block to block.
  std::vector<double> since(static_cast<std::size_t>(n), kNaN), settle(since);
  for (int j = 0; j < n; ++j) {
    const double K = friction.observer_gain.size() == model.dof() ? friction.observer_gain[j]
                     : friction.observer_gain.size()              ? friction.observer_gain[0]
                                                                  : 25.0;
    settle[static_cast<std::size_t>(j)] = o.rest_settle >= 0.0 ? o.rest_settle : 3.0 / K;
    if (N > 0 && std::abs(log.dq(j, 0)) < friction.velocity_deadband[j])
      since[static_cast<std::size_t>(j)] = log.t.front();
  }
  std::vector<char> counted;
  stream_detector_residual(model, friction, log, [&](Eigen::Index k0, const Eigen::MatrixXd& tx) {
    const Eigen::Index nb = tx.cols();
    // The counted samples of the block (the same for every joint), then each joint's values.
    counted.assign(static_cast<std::size_t>(nb), 0);
    const std::size_t first = c.k.size();
    for (Eigen::Index i = 0; i < nb; ++i) {
      const Eigen::Index k = k0 + i;
      const auto ku = static_cast<std::size_t>(k);
      if (k == 0 || excluded(o.exclude, l, log.t[ku]) || stop[ku]) continue;
      counted[static_cast<std::size_t>(i)] = 1;
      c.k.push_back(static_cast<std::uint32_t>(offset + ku));
    }
    parallel_for(n, [&](std::ptrdiff_t jb, std::ptrdiff_t je) {
      for (int j = static_cast<int>(jb); j < static_cast<int>(je); ++j) {
        const auto ju = static_cast<std::size_t>(j);
        const double eps = friction.velocity_deadband[j];
        std::vector<float>& out = c.a[ju];
        out.resize(c.k.size());
        std::size_t at = first;
        for (Eigen::Index i = 0; i < nb; ++i) {
          const Eigen::Index k = k0 + i;
          if (k == 0) continue;
          const double t = log.t[static_cast<std::size_t>(k)];
          const double a = std::abs(tx(j, i)), v = std::abs(log.dq(j, k));
          if (!(v < eps))
            since[ju] = kNaN;
          else if (std::isnan(since[ju]))
            since[ju] = t;
          const bool rest = v < eps && t - since[ju] >= settle[ju] - 1e-9;
          if (!counted[static_cast<std::size_t>(i)]) continue;
          double& mx = rest ? res.max_rest[j] : res.max_moving[j];
          mx = std::max(mx, a);
          const float af = static_cast<float>(a);
          out[at++] = rest ? -af : af;
        }
      }
    });
  });
}

}  // namespace

double envelope_quantile(std::vector<double>& values, double q) { return quantile_of(values, q); }

Eigen::MatrixXd detector_residual(const RobotModel& model, const FrictionFile& friction,
                                  const Log& log) {
  Eigen::MatrixXd tau_ext(model.dof(), static_cast<Eigen::Index>(log.n_samples()));
  stream_detector_residual(model, friction, log,
                           [&](Eigen::Index k0, const Eigen::MatrixXd& block) {
                             tau_ext.middleCols(k0, block.cols()) = block;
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
  EnvelopeResult res;
  res.max_rest = Eigen::VectorXd::Zero(n);
  res.max_moving = Eigen::VectorXd::Zero(n);
  std::size_t total = 0;
  for (const Log* l : logs) {
    if (l->n_samples() > std::numeric_limits<std::uint32_t>::max())
      throw std::length_error(
          fmt::format("envelope: {} has {} samples, more than the {} one log's envelope indexes",
                      l->path.empty() ? std::string("a log") : l->path, l->n_samples(),
                      std::numeric_limits<std::uint32_t>::max()));
    total += l->n_samples();
  }
  Counted counted;
  counted.logs = logs;
  counted.k.reserve(total);
  counted.a.resize(static_cast<std::size_t>(n));
  for (std::vector<float>& a : counted.a) a.reserve(total);
  for (std::size_t l = 0; l < logs.size(); ++l) {
    counted.begin.push_back(counted.k.size());
    for (const auto& [k0, k1] : pieces(*logs[l], o.max_step)) {
      // A whole log is passed as it is (a conditional expression would copy it).
      if (k0 == 0 && k1 == static_cast<Eigen::Index>(logs[l]->n_samples()))
        add_samples(model, friction, *logs[l], static_cast<int>(l), 0, o, counted, res);
      else
        add_samples(model, friction, slice(*logs[l], k0, k1), static_cast<int>(l),
                    static_cast<std::size_t>(k0), o, counted, res);
    }
  }
  counted.begin.push_back(counted.k.size());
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
      const JointSamples s{counted, j};
      const double eps = friction.velocity_deadband[j];
      double v_max = 0.0;
      for (std::size_t l = 0; l + 1 < counted.begin.size(); ++l)
        for (std::size_t i = counted.begin[l]; i < counted.begin[l + 1]; ++i)
          v_max = std::max(v_max, s.speed(l, i));
      const std::vector<double> edges = v_max >= eps && v_max > 0.0
                                            ? geometric_edges(eps, v_max, o.bin_ratio)
                                            : std::vector<double>{eps, std::max(eps, 1e-300)};
      if (edges.size() > std::numeric_limits<std::uint16_t>::max())
        throw std::invalid_argument(fmt::format(
            "envelope: bin_ratio {} gives joint {} {} speed bins, more than {}", o.bin_ratio, j + 1,
            edges.size() - 1, std::numeric_limits<std::uint16_t>::max() - 1));
      const std::vector<std::uint16_t> cls = classes_of(s, edges);
      std::vector<char> keep(s.size(), 1);
      std::size_t left_out = 0;
      if (o.screen) {
        const std::size_t N = s.size();
        const std::size_t flagged = screen(s, edges, cls, friction.observer_gain[j], o, keep);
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
      res.joints[ju] = envelope_of(s, keep, edges, cls, o);
    }
  });
  for (std::string& note : joint_note)
    if (!note.empty()) res.notes.push_back(std::move(note));
  return res;
}

}  // namespace ident
