// Regions, deadband estimate and breakaway events (header: the rules).

#include "ident/observe/regions.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>
#include <vector>

#include <Eigen/QR>

#include "ident/core/error.hpp"
#include "ident/core/parallel.hpp"

namespace ident {
namespace {

/// Standstill flags of joint j: the range of q over the centred time window is <= q_range.
/// Sliding min/max with monotonic deques: O(N).
void mark_standstill(const Log& log, int j, const DeadbandOptions& o, std::vector<char>& still) {
  const std::size_t N = log.n_samples();
  still.assign(N, 0);
  std::deque<std::size_t> mx, mn;
  std::size_t right = 0;  // next sample to enter
  const double half = 0.5 * o.window;
  for (std::size_t k = 0; k < N; ++k) {
    while (right < N && log.t[right] <= log.t[k] + half) {
      const double v = log.q(j, static_cast<Eigen::Index>(right));
      while (!mx.empty() && log.q(j, static_cast<Eigen::Index>(mx.back())) <= v) mx.pop_back();
      while (!mn.empty() && log.q(j, static_cast<Eigen::Index>(mn.back())) >= v) mn.pop_back();
      mx.push_back(right);
      mn.push_back(right);
      ++right;
    }
    while (log.t[mx.front()] < log.t[k] - half) mx.pop_front();
    while (log.t[mn.front()] < log.t[k] - half) mn.pop_front();
    const double range = log.q(j, static_cast<Eigen::Index>(mx.front())) -
                         log.q(j, static_cast<Eigen::Index>(mn.front()));
    still[k] = range <= o.q_range ? 1 : 0;
  }
}

/// A robust polynomial fit of one row of y against time over samples [a, b): Huber weights
/// (c = 1.345), scale from the residuals' MAD, iteratively reweighted. Time is measured from t0
/// (the window's last sample) in units of the window's span so the equations stay well conditioned.
struct RampFit {
  bool ok = false;
  Eigen::VectorXd c;
  double t0 = 0.0, span = 1.0, scale = 0.0;
  [[nodiscard]] double at(double t) const {
    const double x = (t - t0) / span;
    double v = 0.0, p = 1.0;
    for (Eigen::Index d = 0; d < c.size(); ++d, p *= x) v += c[d] * p;
    return v;
  }
};

RampFit robust_poly(const std::vector<double>& t, const double* y, std::size_t offset,
                    std::size_t a, std::size_t b, int degree) {
  RampFit f;
  const Eigen::Index n = static_cast<Eigen::Index>(b - a);
  if (n < degree + 2) return f;
  f.t0 = t[b - 1];
  f.span = std::max(t[b - 1] - t[a], 1e-12);
  Eigen::MatrixXd A(n, degree + 1);
  Eigen::VectorXd z(n), w = Eigen::VectorXd::Ones(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double x = (t[a + static_cast<std::size_t>(i)] - f.t0) / f.span;
    double p = 1.0;
    for (int d = 0; d <= degree; ++d, p *= x) A(i, d) = p;
    z[i] = y[a - offset + static_cast<std::size_t>(i)];
  }
  std::vector<double> abs_res(static_cast<std::size_t>(n));
  for (int iter = 0; iter < 10; ++iter) {
    const Eigen::VectorXd sw = w.cwiseSqrt();
    f.c = (sw.asDiagonal() * A).colPivHouseholderQr().solve(sw.asDiagonal() * z);
    const Eigen::VectorXd res = z - A * f.c;
    for (Eigen::Index i = 0; i < n; ++i) abs_res[static_cast<std::size_t>(i)] = std::abs(res[i]);
    std::nth_element(abs_res.begin(), abs_res.begin() + n / 2, abs_res.end());
    f.scale = 1.4826 * abs_res[static_cast<std::size_t>(n / 2)];
    if (!(f.scale > 1e-12)) break;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double u = std::abs(res[i]) / (1.345 * f.scale);
      w[i] = u <= 1.0 ? 1.0 : 1.0 / u;
    }
  }
  f.ok = true;
  return f;
}

}  // namespace

namespace {

/// The minimum sample count of a ramp fit.
std::size_t ramp_min_samples(const BreakawayOptions& o) {
  return static_cast<std::size_t>(std::max(o.ramp_min_samples, o.ramp_degree + 2));
}

/// The ramp fit's window [first, end) for the window's end `end`: ramp_window s of rest samples,
/// but at least ramp_min_samples, not before rest_start.
std::size_t ramp_first(const std::vector<double>& t, std::size_t rest_start, std::size_t end,
                       const BreakawayOptions& o) {
  const std::size_t min_samples = ramp_min_samples(o);
  std::size_t first = end;
  while (first > rest_start &&
         (t[first - 1] >= t[end - 1] - o.ramp_window || end - first < min_samples))
    --first;
  return first;
}

/// The ramp's first end: the last rest sample at least ramp_lookback before k, but leave enough
/// for a fit; below rest_start + ramp_min_samples when the rest is too short for one.
std::size_t ramp_start_end(const std::vector<double>& t, std::size_t rest_start, std::size_t k,
                           const BreakawayOptions& o) {
  const std::size_t min_samples = ramp_min_samples(o);
  std::size_t end = k;
  while (end > rest_start + min_samples && t[end - 1] > t[k] - o.ramp_lookback) --end;
  return end;
}

}  // namespace

std::size_t holding_ramp_begin(const std::vector<double>& t, std::size_t rest_start, std::size_t k,
                               const BreakawayOptions& o) {
  if (k >= t.size() || rest_start >= k) return k;
  const std::size_t end = ramp_start_end(t, rest_start, k, o);
  if (end < rest_start + ramp_min_samples(o)) return k;
  return ramp_first(t, rest_start, end, o);
}

double holding_ramp_end(const std::vector<double>& t, const double* u, std::size_t offset,
                        std::size_t rest_start, std::size_t k, double direction,
                        const BreakawayOptions& o) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (k >= t.size() || rest_start >= k) return nan;  // t[k] is read
  std::size_t end = ramp_start_end(t, rest_start, k, o);
  if (end < rest_start + ramp_min_samples(o)) return nan;
  // Every sample read lies in [ramp_first(end), k): it must be in u's [offset, k).
  std::size_t first = ramp_first(t, rest_start, end, o);
  if (first < offset) return nan;
  std::vector<double> y(k - offset);  // direction * u, so that "below" means "dropped"
  for (std::size_t i = 0; i < y.size(); ++i) y[i] = direction * u[i];
  RampFit fit = robust_poly(t, y.data(), offset, first, end, o.ramp_degree);
  if (!fit.ok) return nan;
  auto below = [&](std::size_t i) {
    const double predicted = fit.at(t[i]);
    return y[i - offset] < predicted - std::max(3.0 * fit.scale, 0.01 * std::abs(predicted));
  };
  while (end < k) {
    // A drop is two samples in a row below the ramp (one, for the last rest sample): a single
    // low sample inside the ramp is a noise spike (u_direct's spikes go both ways).
    if (below(end) && (end + 1 >= k || below(end + 1))) break;
    ++end;
    // Increasing t keeps the window's start >= offset; a clock that went back must not read
    // before u.
    first = ramp_first(t, rest_start, end, o);
    if (first < offset) return nan;
    fit = robust_poly(t, y.data(), offset, first, end, o.ramp_degree);
  }
  // No drop seen in a long sample period: the joint broke away somewhere between the last rest
  // sample and the first slip sample (it needs only a few ms to leave the deadband); the ramp's
  // expected value there is at the middle of that period.
  if (end == k && t[k] - t[k - 1] >= o.ramp_extrapolate_period)
    return fit.at(0.5 * (t[k - 1] + t[k]));
  return fit.at(t[end - 1]);
}

DeadbandEstimate estimate_deadband(const std::vector<const Log*>& logs,
                                   const DeadbandOptions& options) {
  if (logs.empty()) throw std::invalid_argument("estimate_deadband: no logs");
  const int n = logs.front()->n_joints;
  if (n < 1) throw std::invalid_argument("estimate_deadband: log has no joints");
  DeadbandEstimate est;
  est.eps = Eigen::VectorXd::Constant(n, options.floor);
  est.quantile = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
  est.standstill.assign(static_cast<std::size_t>(n), 0);
  for (const Log* log : logs) {
    if (log->n_joints != n)
      throw_size_mismatch("estimate_deadband: joints of every log", static_cast<std::size_t>(n),
                          static_cast<std::size_t>(log->n_joints));
  }
  // The joints in parallel (each on its own: the same result on any thread count), a chunk of
  // joints per thread.
  parallel_for(
      n,
      [&](std::ptrdiff_t jb, std::ptrdiff_t je) {
        std::vector<char> still;
        std::vector<double> speeds;
        for (auto j = static_cast<int>(jb); j < je; ++j) {
          speeds.clear();
          for (const Log* log : logs) {
            mark_standstill(*log, j, options, still);
            for (std::size_t k = 0; k < still.size(); ++k) {
              if (still[k] != 0)
                speeds.push_back(std::abs(log->dq(j, static_cast<Eigen::Index>(k))));
            }
          }
          est.standstill[static_cast<std::size_t>(j)] = speeds.size();
          if (speeds.empty()) continue;
          const std::size_t at = std::min(
              speeds.size() - 1,
              static_cast<std::size_t>(
                  std::floor(options.quantile * static_cast<double>(speeds.size() - 1) + 0.5)));
          std::nth_element(speeds.begin(), speeds.begin() + static_cast<std::ptrdiff_t>(at),
                           speeds.end());
          est.quantile[j] = speeds[at];
          est.eps[j] = std::max(options.floor, options.factor * speeds[at]);
        }
      },
      chunk_per_thread(n));
  return est;
}

RegionMap classify_regions(const Log& log, const RegionOptions& options,
                           const VelocityColumns& velocity, Eigen::Index block) {
  const int n = log.n_joints;
  if (options.eps.size() != n)
    throw_size_mismatch("classify_regions: eps", static_cast<std::size_t>(n),
                        static_cast<std::size_t>(options.eps.size()));
  const std::size_t N = log.n_samples();
  RegionMap map;
  map.n = n;
  map.samples = N;
  map.data.assign(N * static_cast<std::size_t>(n), Region::kSlip);
  // Pass 1, block by block: kSlip where |dq| >= eps (moving), kStick elsewhere.
  Eigen::MatrixXd dq;
  const auto NN = static_cast<Eigen::Index>(N);
  const Eigen::Index B = std::max<Eigen::Index>(1, block);
  for (Eigen::Index k0 = 0; k0 < NN; k0 += B) {
    const Eigen::Index nb = std::min(B, NN - k0);
    velocity(k0, nb, dq);
    for (Eigen::Index i = 0; i < nb; ++i)
      for (int j = 0; j < n; ++j)
        map.data[static_cast<std::size_t>(k0 + i) * static_cast<std::size_t>(n) +
                 static_cast<std::size_t>(j)] =
            std::abs(dq(j, i)) >= options.eps[j] ? Region::kSlip : Region::kStick;
  }
  // Pass 2, per joint from the end: a resting sample is a breakaway when motion is commanded.
  const bool desired = options.use_dq_des && log.has_dq_des;
  const double inf = std::numeric_limits<double>::infinity();
  for (int j = 0; j < n; ++j) {
    double next_motion = inf;  // time of the next sample (>= k) with |dq| >= eps
    for (std::size_t kk = N; kk-- > 0;) {
      const Eigen::Index k = static_cast<Eigen::Index>(kk);
      Region& reg = map.data[kk * static_cast<std::size_t>(n) + static_cast<std::size_t>(j)];
      if (reg == Region::kSlip) {
        next_motion = log.t[kk];
        continue;
      }
      const bool commanded = desired ? std::abs(log.dq_des(j, k)) > options.desired_zero
                                     : next_motion - log.t[kk] <= options.lookahead;
      reg = commanded ? Region::kBreakaway : Region::kStick;
    }
  }
  return map;
}

RegionMap classify_regions(const Log& log, const RegionOptions& options) {
  constexpr Eigen::Index kBlock = 65536;  // copied a block at a time: 3 MB for 6 joints
  return classify_regions(
      log, options,
      [&log](Eigen::Index k0, Eigen::Index nb, Eigen::MatrixXd& dq) {
        dq = log.dq.middleCols(k0, nb);
      },
      kBlock);
}

std::vector<BreakawayWindow> breakaway_windows(const Log& log, const RegionMap& regions,
                                               const Eigen::VectorXd& gain,
                                               const BreakawayOptions& options) {
  const int n = log.n_joints;
  const std::size_t N = log.n_samples();
  if (regions.n != n || regions.samples != N)
    throw_size_mismatch("find_breakaway_events: regions samples", N, regions.samples);
  if (gain.size() != n)
    throw_size_mismatch("find_breakaway_events: gain", static_cast<std::size_t>(n),
                        static_cast<std::size_t>(gain.size()));
  const std::vector<double>& t = log.t;
  std::vector<BreakawayWindow> out;
  for (int j = 0; j < n; ++j) {
    std::size_t rest_start = 0;
    bool resting = false;
    for (std::size_t k = 0; k < N; ++k) {
      const bool slip = regions.at(j, k) == Region::kSlip;
      if (!slip) {
        if (!resting) rest_start = k;
        resting = true;
        continue;
      }
      if (!resting) continue;
      resting = false;
      const double rest = t[k - (k > 0 ? 1 : 0)] - t[rest_start];
      if (k == 0 || rest < options.min_rest) continue;
      BreakawayWindow w;
      BreakawayEvent& ev = w.event;
      ev.joint = j;
      ev.sample = k;
      ev.t = t[k];
      ev.direction = sign_of(log.dq(j, static_cast<Eigen::Index>(k)));
      ev.rest = rest;
      ev.rest_start = rest_start;
      // peak_direct reads back from k - 1 while t >= t_k - pre_window (k - 1 always).
      std::size_t lo = k - 1;
      while (lo > rest_start && t[lo - 1] >= ev.t - options.pre_window) --lo;
      w.u_begin = std::min(lo, holding_ramp_begin(t, rest_start, k, options));
      // peak_observer: [t_k - pre_window, t_k + lag_periods / K], not before the rest.
      const double t_end = ev.t + options.lag_periods / gain[j];
      const auto from = t.begin() + static_cast<std::ptrdiff_t>(rest_start);
      w.r_end = static_cast<std::size_t>(std::upper_bound(from, t.end(), t_end) - t.begin());
      w.r_begin = std::min(
          w.r_end, static_cast<std::size_t>(
                       std::lower_bound(from, t.end(), ev.t - options.pre_window) - t.begin()));
      out.push_back(w);
    }
  }
  return out;
}

BreakawayEvent finish_breakaway(const BreakawayWindow& w, const std::vector<double>& t,
                                const double* u, const double* r, const BreakawayOptions& options) {
  BreakawayEvent ev = w.event;
  const std::size_t k = ev.sample;
  ev.peak_direct = -std::numeric_limits<double>::infinity();
  // Not below u_begin: the window breakaway_windows gave (the same options stop there).
  for (std::size_t i = k; i-- > std::max(ev.rest_start, w.u_begin);) {
    if (i + 1 < k && t[i] < ev.t - options.pre_window) break;  // the last rest sample always counts
    ev.peak_direct = std::max(ev.peak_direct, ev.direction * u[i - w.u_begin]);
  }
  ev.hold_ramp = holding_ramp_end(t, u, w.u_begin, ev.rest_start, k, ev.direction, options);
  ev.peak_observer = -std::numeric_limits<double>::infinity();
  for (std::size_t i = w.r_begin; i < w.r_end; ++i)
    ev.peak_observer = std::max(ev.peak_observer, ev.direction * r[i - w.r_begin]);
  return ev;
}

std::vector<BreakawayEvent> find_breakaway_events(const Log& log, const RegionMap& regions,
                                                  const Eigen::MatrixXd& u_direct,
                                                  const Eigen::MatrixXd& r,
                                                  const Eigen::VectorXd& gain,
                                                  const BreakawayOptions& options) {
  const int n = log.n_joints;
  const std::size_t N = log.n_samples();
  // The regions and the gains first (breakaway_windows checks them), then u_direct and r.
  const std::vector<BreakawayWindow> windows = breakaway_windows(log, regions, gain, options);
  if (u_direct.cols() != static_cast<Eigen::Index>(N) || r.cols() != static_cast<Eigen::Index>(N) ||
      u_direct.rows() != n || r.rows() != n) {
    throw_size_mismatch("find_breakaway_events: columns of u_direct and r", N,
                        static_cast<std::size_t>(std::min(u_direct.cols(), r.cols())));
  }
  std::vector<BreakawayEvent> events;
  std::vector<double> u, rr;
  for (const BreakawayWindow& w : windows) {
    const auto j = static_cast<Eigen::Index>(w.event.joint);
    u.resize(w.event.sample - w.u_begin);
    for (std::size_t i = 0; i < u.size(); ++i)
      u[i] = u_direct(j, static_cast<Eigen::Index>(w.u_begin + i));
    rr.resize(w.r_end - w.r_begin);
    for (std::size_t i = 0; i < rr.size(); ++i)
      rr[i] = r(j, static_cast<Eigen::Index>(w.r_begin + i));
    events.push_back(finish_breakaway(w, log.t, u.data(), rr.data(), options));
  }
  return events;
}

}  // namespace ident
