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
/// the unresolved stops are per sample), kept as runs of consecutive samples. Each joint's
/// |tau_ext| at them is a float, negative at rest (the sign bit: -0 for a rest sample of 0):
/// 4 bytes a sample and joint, the time, speed and log coming from the log itself. The envelope's
/// bounds are quantiles of these floats, within one float ulp of the same quantiles in double.
struct Counted {
  struct Run {
    std::size_t i0;   ///< its first counted sample
    std::size_t k0;   ///< ... which is sample k0 of log `log`
    std::size_t len;  ///< samples k0 .. k0 + len - 1
    std::size_t log;
  };
  std::vector<const Log*> logs;
  std::vector<Run> runs;
  std::size_t size = 0;
  std::vector<std::vector<float>> a;  ///< per joint, per counted sample: +-|tau_ext|, N·m
  /// Counts sample k of log l (the next counted sample).
  void add(std::size_t l, std::size_t k) {
    if (runs.empty() || runs.back().log != l || runs.back().k0 + runs.back().len != k)
      runs.push_back(Run{size, k, 0, l});
    ++runs.back().len;
    ++size;
  }
  /// The run holding counted sample i.
  [[nodiscard]] const Run& run_of(std::size_t i) const {
    const auto it = std::upper_bound(runs.begin(), runs.end(), i,
                                     [](std::size_t x, const Run& r) { return x < r.i0; });
    return *(it == runs.begin() ? it : it - 1);  // i < size, so there is a run (runs[0].i0 = 0)
  }
};

/// One joint's view of the counted samples.
struct JointSamples {
  const Counted& c;
  int j;
  [[nodiscard]] std::size_t size() const { return c.size; }
  [[nodiscard]] double a(std::size_t i) const {
    return std::abs(c.a[static_cast<std::size_t>(j)][i]);
  }
  [[nodiscard]] bool rest(std::size_t i) const {
    return std::signbit(c.a[static_cast<std::size_t>(j)][i]);
  }
  /// The time of counted sample i, s.
  [[nodiscard]] double t(std::size_t i) const {
    const Counted::Run& r = c.run_of(i);
    return c.logs[r.log]->t[r.k0 + (i - r.i0)];
  }
  /// f(i, speed) for every counted sample in order, speed = |dq| of the joint.
  template <typename F>
  void for_each_speed(F&& f) const {
    for (const Counted::Run& r : c.runs) {
      const Log& log = *c.logs[r.log];
      for (std::size_t d = 0; d < r.len; ++d)
        f(r.i0 + d, std::abs(log.dq(j, static_cast<Eigen::Index>(r.k0 + d))));
    }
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

/// The class of every counted sample of joint s.j: 0 at rest, 1 + b in speed bin b (C holds the
/// number of bins + 1).
template <typename C>
std::vector<C> classes_of(const JointSamples& s, const std::vector<double>& edges) {
  std::vector<C> cls(s.size());
  s.for_each_speed([&](std::size_t i, double v) {
    cls[i] = s.rest(i) ? C{0} : static_cast<C>(1 + bin_of(edges, v));
  });
  return cls;
}

/// The values |tau_ext| of the samples i with take(i), grouped by class (each group sized before
/// it is filled: no vector grows by doubling on a 10M-sample joint).
template <typename C, typename Take>
std::vector<std::vector<float>> by_class(const JointSamples& s, const std::vector<C>& cls,
                                         std::size_t classes, Take&& take) {
  std::vector<std::size_t> count(classes, 0);
  for (std::size_t i = 0; i < s.size(); ++i)
    if (take(i)) ++count[cls[i]];
  std::vector<std::vector<float>> out(classes);
  for (std::size_t c = 0; c < classes; ++c) out[c].reserve(count[c]);
  for (std::size_t i = 0; i < s.size(); ++i)
    if (take(i)) out[cls[i]].push_back(static_cast<float>(s.a(i)));
  return out;
}

/// Marks (keep = 0) the samples of contact-like runs (header comment, "Screening") and returns
/// how many the runs hold; marks nothing when that exceeds max_fraction of the samples.
template <typename C>
std::size_t screen(const JointSamples& s, const std::vector<double>& edges,
                   const std::vector<C>& cls, double K, const EnvelopeOptions& o,
                   std::vector<char>& keep) {
  const std::size_t N = s.size();
  const std::size_t bins = edges.size() - 1;
  // The scale floor: the robust scale of every moving sample (its copy freed before the classes').
  double floor_scale = 0.0;
  {
    std::size_t count = 0;
    for (std::size_t i = 0; i < N; ++i) count += keep[i] && !s.rest(i) ? 1 : 0;
    std::vector<float> moving;
    moving.reserve(count);
    for (std::size_t i = 0; i < N; ++i)
      if (keep[i] && !s.rest(i)) moving.push_back(static_cast<float>(s.a(i)));
    floor_scale = robust_scale(moving);
  }
  std::vector<double> limit(bins + 1);
  {
    std::vector<std::vector<float>> in_class =
        by_class(s, cls, bins + 1, [&](std::size_t i) { return keep[i] != 0; });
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
  // Per sample: bit 0 inside a candidate's window, bit 1 inside a contact's (marked below).
  std::vector<std::uint8_t> mark(N, 0);
  // Each log's counted samples [lb, le): the runs of the screen do not cross logs.
  std::vector<std::pair<std::size_t, std::size_t>> logs;
  for (std::size_t q = 0; q < s.c.runs.size(); ++q) {
    const Counted::Run& r = s.c.runs[q];
    if (q == 0 || s.c.runs[q - 1].log != r.log)
      logs.emplace_back(r.i0, r.i0 + r.len);
    else
      logs.back().second = r.i0 + r.len;
  }
  for (const auto& [lb, le] : logs) {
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
      if (rest || s.t(end - 1) - s.t(i) >= min_run) {
        const double t0 = s.t(i) - margin, t1 = s.t(end - 1) + margin;
        while (run.w0 > lb && s.t(run.w0 - 1) >= t0) --run.w0;
        run.w1 = end;
        while (run.w1 < le && s.t(run.w1) <= t1) ++run.w1;
        for (std::size_t k = run.w0; k < run.w1; ++k) mark[k] = 1;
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
    std::vector<std::vector<float>> bulk =
        by_class(s, cls, bins + 1, [&](std::size_t i) { return keep[i] && !mark[i]; });
    for (std::size_t c = 0; c <= bins; ++c) {
      const double qb = quantile_of(bulk[c], o.quantile);
      bound[c] = std::isnan(qb) ? 0.0 : qb;
    }
  }
  std::size_t marked = 0;
  for (const Run& run : runs) {
    if (!(run.peak > o.screen_ratio * bound[run.peak_class])) continue;
    for (std::size_t k = run.w0; k < run.w1; ++k) mark[k] |= 2;
  }
  for (std::size_t i = 0; i < N; ++i) marked += (mark[i] & 2) && keep[i] ? 1 : 0;
  if (static_cast<double>(marked) > o.screen_max_fraction * static_cast<double>(N)) return marked;
  for (std::size_t i = 0; i < N; ++i)
    if (mark[i] & 2) keep[i] = 0;
  return marked;
}

/// Rest quantile and the merged speed bins of one joint from its kept samples.
template <typename C>
ResidualEnvelope envelope_of(const JointSamples& s, const std::vector<char>& keep,
                             const std::vector<double>& edges, const std::vector<C>& cls,
                             const EnvelopeOptions& o) {
  ResidualEnvelope e;
  e.quantile = o.quantile;
  const std::size_t bins = edges.size() - 1;
  // Class 0: at rest; class 1 + b: speed bin b.
  std::vector<std::vector<float>> in_class =
      by_class(s, cls, bins + 1, [&](std::size_t i) { return keep[i] != 0; });
  e.rest_samples = in_class[0].size();
  e.rest = quantile_of(in_class[0], o.quantile);
  std::vector<float>().swap(in_class[0]);
  // Merge from the slow end until a bin holds min_samples; a short remainder joins the last bin.
  // The groups first (from the counts), then each group's values, its bins freed as they go in.
  const double min_samples = std::ceil(o.min_tail / std::max(1.0 - o.quantile, 1e-12));
  std::vector<std::pair<std::size_t, std::size_t>> groups;  // bins [first, last]
  std::vector<double> upper;
  std::size_t first = 0, held = 0;
  for (std::size_t b = 0; b < bins; ++b) {
    held += in_class[b + 1].size();
    if (static_cast<double>(held) >= min_samples) {
      groups.emplace_back(first, b);
      upper.push_back(edges[b + 1]);
      first = b + 1;
      held = 0;
    }
  }
  if (held > 0) {
    if (groups.empty()) {
      groups.emplace_back(first, bins - 1);
      upper.push_back(edges.back());
    } else {
      groups.back().second = bins - 1;
      upper.back() = edges.back();
    }
  }
  std::vector<std::vector<float>> merged;
  for (const auto& [b0, b1] : groups) {
    std::size_t size = 0;
    for (std::size_t b = b0; b <= b1; ++b) size += in_class[b + 1].size();
    std::vector<float>& x = merged.emplace_back();
    x.reserve(size);
    for (std::size_t b = b0; b <= b1; ++b) {
      x.insert(x.end(), in_class[b + 1].begin(), in_class[b + 1].end());
      std::vector<float>().swap(in_class[b + 1]);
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
    if (k > k0) out.emplace_back(k0, k);  // none when a gap comes while the last one confirms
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
/// [k0, k0 + nb) (the observer's blocks, ident/observe/observer_run.hpp). `range`: those samples
/// only, the detector starting at range.begin as after a restart (sample indices stay the log's).
void stream_detector_residual(const RobotModel& model, const FrictionFile& friction, const Log& log,
                              const std::function<void(Eigen::Index, const Eigen::MatrixXd&)>& sink,
                              SampleRange range = {}) {
  const int n = model.dof();
  friction_steps::check_log_and_friction(model, friction, log);
  const auto N = static_cast<Eigen::Index>(log.n_samples());
  if (log.dq.rows() != n || log.dq.cols() != N || log.tau.rows() != n || log.tau.cols() != N)
    throw_size_mismatch("detector_residual: samples in dq/tau", log.n_samples(),
                        static_cast<std::size_t>(std::min(log.dq.cols(), log.tau.cols())));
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
  std::vector<FilterStepCache> step(static_cast<std::size_t>(n));
  Eigen::MatrixXd tau_ext;
  auto input = [&](Eigen::Index k0, Eigen::Index nb, Eigen::MatrixXd& dq, Eigen::MatrixXd& tau) {
    dq = log.dq.middleCols(k0, nb);
    tau = log.tau.middleCols(k0, nb);
  };
  const Eigen::Index first = range.begin;
  stream_observer(
      model, log, oo, input,
      [&](const ObserverBlock& blk) {
        const Eigen::Index k0 = blk.k0, nb = blk.r.cols();
        tau_ext.resize(n, nb);
        // Each joint's replay is its own: one joint per task.
        parallel_for(n, [&](std::ptrdiff_t b, std::ptrdiff_t e) {
          for (int j = static_cast<int>(b); j < static_cast<int>(e); ++j) {
            const auto ju = static_cast<std::size_t>(j);
            const double eps = friction.velocity_deadband[j];
            const double K = blk.gain[j];
            // The state in locals while the block runs (the joints' entries share cache lines).
            double h_j = hold[ju], filtered_j = filtered[ju], raw_j = raw[ju];
            FilterStepCache step_j = step[ju];
            for (Eigen::Index i = 0; i < nb; ++i) {
              const Eigen::Index k = k0 + i;
              const double dq = log.dq(j, k);
              const double r = blk.r(j, i);
              const double temp = temps ? log.temperature(j, k) : kNaN;
              // With terms: runtime_friction itself, with this sample's temperature and tau_l = tau
              // - r (the runtime convention).
              const double x = terms.any()
                                   ? runtime::runtime_friction(fs, j, dq, dq_des(j, k), h_j, temp,
                                                               log.tau(j, k) - r)
                                   : runtime::runtime_friction(fs, j, dq, dq_des(j, k), h_j);
              const bool rest = std::abs(dq) < eps;
              if (rest) {
                // The band the detector clips r to at rest, at this sample's temperature.
                const runtime::HoldBand band = runtime::hold_band(fs, j, temp);
                filtered_j = std::clamp(r, -band.down, band.up);
                raw_j = filtered_j;
              } else if (k == first) {
                filtered_j = 0.0;
              } else {
                const auto ku = static_cast<std::size_t>(k);
                filtered_j = step_j(K, log.t[ku] - log.t[ku - 1], oo.discretization)
                                 .apply(filtered_j, raw_j, x);
              }
              if (!rest) raw_j = x;
              tau_ext(j, i) = k == first ? 0.0 : r - filtered_j;
            }
            hold[ju] = h_j;
            filtered[ju] = filtered_j;
            raw[ju] = raw_j;
            step[ju] = step_j;
          }
        });
        sink(k0, tau_ext);
      },
      kObserverBlock, range);
}

/// tau_ext of one observer run over samples [piece.begin, piece.end) of log l (the whole log, or
/// a piece between gaps: the detector restarts there) into the counted samples, and the largest
/// |tau_ext| at rest and moving into `res`. Sample indices are the log's; i counts from
/// piece.begin. @pre check_log_and_friction(model, friction, log) has passed.
void add_samples(const RobotModel& model, const FrictionFile& friction, const Log& log, int l,
                 SampleRange piece, const EnvelopeOptions& o, Counted& c, EnvelopeResult& res) {
  const int n = model.dof();
  const Eigen::Index start = piece.begin;
  const Eigen::Index N = piece.end - start;
  // Unresolved stops (runtime::CalibrationScreen): velocity steps between two samples that the
  // observer cannot follow, whatever the model; left out with the observer's 3/K tail.
  std::vector<std::uint8_t> stop(static_cast<std::size_t>(N), 0);
  if (o.stops.enabled) {
    Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic> at_rest(n, N);
    parallel_for(
        N,
        [&](std::ptrdiff_t b, std::ptrdiff_t e) {
          for (Eigen::Index i = b; i < e; ++i)
            for (int j = 0; j < n; ++j)
              at_rest(j, i) =
                  std::abs(log.dq(j, start + i)) < friction.velocity_deadband[j] ? 1 : 0;
        },
        kSampleChunk);
    const double k_min = friction.observer_gain.size() ? friction.observer_gain.minCoeff() : 25.0;
    const double tail = o.stops.stop_tail >= 0.0 ? o.stops.stop_tail : 3.0 / k_min;
    std::size_t found = 0;
    stop = runtime::unresolved_stops(log, start, piece.end, at_rest, tail, o.stops, &found);
    res.stops += found;
    for (Eigen::Index i = 1; i < N; ++i)
      if (stop[static_cast<std::size_t>(i)]) ++res.stop_samples;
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
    if (N > 0 && std::abs(log.dq(j, start)) < friction.velocity_deadband[j])
      since[static_cast<std::size_t>(j)] = log.t[static_cast<std::size_t>(start)];
  }
  std::vector<char> counted;
  auto sink = [&](Eigen::Index k0, const Eigen::MatrixXd& tx) {
    const Eigen::Index nb = tx.cols();
    // The counted samples of the block (the same for every joint), then each joint's values.
    counted.assign(static_cast<std::size_t>(nb), 0);
    const std::size_t first = c.size;
    for (Eigen::Index i = 0; i < nb; ++i) {
      const Eigen::Index k = k0 + i;
      const auto ku = static_cast<std::size_t>(k);
      if (k == start || excluded(o.exclude, l, log.t[ku]) ||
          stop[static_cast<std::size_t>(k - start)])
        continue;
      counted[static_cast<std::size_t>(i)] = 1;
      c.add(static_cast<std::size_t>(l), ku);
    }
    parallel_for(n, [&](std::ptrdiff_t jb, std::ptrdiff_t je) {
      for (int j = static_cast<int>(jb); j < static_cast<int>(je); ++j) {
        const auto ju = static_cast<std::size_t>(j);
        const double eps = friction.velocity_deadband[j];
        std::vector<float>& out = c.a[ju];
        out.resize(c.size);
        std::size_t at = first;
        // Locals while the block runs (the joints' entries share cache lines).
        double since_j = since[ju], max_rest = res.max_rest[j], max_moving = res.max_moving[j];
        for (Eigen::Index i = 0; i < nb; ++i) {
          const Eigen::Index k = k0 + i;
          if (k == start) continue;
          const double t = log.t[static_cast<std::size_t>(k)];
          const double a = std::abs(tx(j, i)), v = std::abs(log.dq(j, k));
          if (!(v < eps))
            since_j = kNaN;
          else if (std::isnan(since_j))
            since_j = t;
          const bool rest = v < eps && t - since_j >= settle[ju] - 1e-9;
          if (!counted[static_cast<std::size_t>(i)]) continue;
          double& mx = rest ? max_rest : max_moving;
          mx = std::max(mx, a);
          const float af = static_cast<float>(a);
          out[at++] = rest ? -af : af;
        }
        since[ju] = since_j;
        res.max_rest[j] = max_rest;
        res.max_moving[j] = max_moving;
      }
    });
  };
  stream_detector_residual(model, friction, log, sink, piece);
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
  for (const Log* l : logs) total += l->n_samples();
  Counted counted;
  counted.logs = logs;
  counted.a.resize(static_cast<std::size_t>(n));
  for (std::vector<float>& a : counted.a) a.reserve(total);
  for (std::size_t l = 0; l < logs.size(); ++l) {
    // Once per log, before add_samples reads it piece by piece.
    friction_steps::check_log_and_friction(model, friction, *logs[l]);
    for (const auto& [k0, k1] : pieces(*logs[l], o.max_step))
      add_samples(model, friction, *logs[l], static_cast<int>(l), SampleRange{k0, k1}, o, counted,
                  res);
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
      const JointSamples s{counted, j};
      const double eps = friction.velocity_deadband[j];
      double v_max = 0.0;
      s.for_each_speed([&](std::size_t, double v) { v_max = std::max(v_max, v); });
      const std::vector<double> edges = v_max >= eps && v_max > 0.0
                                            ? geometric_edges(eps, v_max, o.bin_ratio)
                                            : std::vector<double>{eps, std::max(eps, 1e-300)};
      // The screening and the bins with the classes in the smallest type that holds them (a
      // byte a sample for up to 254 bins).
      auto bins_with = [&](auto type) {
        using C = decltype(type);
        const std::vector<C> cls = classes_of<C>(s, edges);
        std::vector<char> keep(s.size(), 1);
        if (o.screen) {
          const std::size_t N = s.size();
          const std::size_t flagged = screen(s, edges, cls, friction.observer_gain[j], o, keep);
          res.screened[ju] = N - static_cast<std::size_t>(std::count(keep.begin(), keep.end(), 1));
          // screen() keeps everything when its runs exceed the budget; say so.
          if (flagged > res.screened[ju]) {
            joint_note[ju] = fmt::format(
                "joint {}: envelope: residual runs above {} robust sigma cover {:.1f} % of the "
                "samples (more than {:.0f} %): taken as the model's normal behaviour, none left "
                "out",
                j + 1, o.screen_sigma,
                100.0 * static_cast<double>(flagged) / static_cast<double>(N),
                100.0 * o.screen_max_fraction);
          }
        }
        res.joints[ju] = envelope_of(s, keep, edges, cls, o);
      };
      if (edges.size() <= std::numeric_limits<std::uint8_t>::max())
        bins_with(std::uint8_t{});
      else if (edges.size() <= std::numeric_limits<std::uint16_t>::max())
        bins_with(std::uint16_t{});
      else
        bins_with(std::uint32_t{});
    }
  });
  for (std::string& note : joint_note)
    if (!note.empty()) res.notes.push_back(std::move(note));
  return res;
}

}  // namespace ident
