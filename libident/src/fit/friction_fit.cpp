// fit_friction: observer -> regions -> regressor (filtered or plain) -> streaming LS -> robust
// -> static friction from breakaway events -> identifiability. Header: the rules.

#include "ident/fit/friction_fit.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <stdexcept>

#include "ident/core/error.hpp"
#include "ident/observe/filter.hpp"
#include "ident/observe/motor_observer.hpp"

namespace ident {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Everything one joint accumulates over the logs.
struct JointAccumulator {
  JointAccumulator(int m, bool keep_rows) : ls(m), support(static_cast<std::size_t>(m), 0), keep(keep_rows) { rows.m = m; }
  StreamingLeastSquares ls;
  RegressionRows rows;
  std::vector<double> row_t, row_v;  // per kept row: the sample's time and |velocity| (with keep)
  std::vector<int> row_log;          // ... and its log
  std::vector<std::size_t> support;  // raw (unfiltered) non-zero entries per column
  bool keep;
  std::size_t slip_pos = 0, slip_neg = 0, stick = 0, breakaway = 0;
  double hold_sum[2] = {0.0, 0.0};  // sum of sgn(r) u_direct over breakaway samples, per side
  std::size_t hold_count[2] = {0, 0};
  std::vector<BreakawayEvent> events;
};

/// Overwrites u (n x N, the observer run's u_direct) with beta - (p_k - p_{k-1}) / h from the
/// logged velocity on the samples a breakaway event may read: before every start from rest in
/// `regions`, back by BreakawayOptions' longest window plus ramp_min_samples + 4 steps.
void logged_direct_input(const RobotModel& model, const Log& log, const Eigen::MatrixXd& tau, const RegionMap& regions, const FrictionFitOptions& opt,
                         Eigen::MatrixXd& u) {
  const std::size_t N = log.n_samples();
  if (N < 2) return;
  const BreakawayOptions& b = opt.breakaway;
  const double h = log.dt_median > 0.0 ? log.dt_median : (log.t.back() - log.t.front()) / static_cast<double>(N - 1);
  const double before = std::max(b.pre_window, b.ramp_window + b.ramp_lookback) + (b.ramp_min_samples + 4) * h;
  std::vector<char> need(N, 0);
  for (int j = 0; j < regions.n; ++j) {
    for (std::size_t k = 1; k < N; ++k) {
      if (regions.at(j, k) != Region::kSlip || regions.at(j, k - 1) == Region::kSlip) continue;
      for (std::size_t i = k + 1; i-- > 0 && log.t[i] >= log.t[k] - before;) need[i] = 1;
      if (k + 1 < N) need[k + 1] = 1;
    }
  }
  auto fill = [&](auto& obs, auto&& feed) {
    for (std::size_t a = 0; a < N;) {
      if (!need[a]) {
        ++a;
        continue;
      }
      std::size_t e = a;
      while (e < N && need[e]) ++e;
      // Segment [a, e): start one sample early for p_{k-1}.
      const std::size_t s0 = a > 0 ? a - 1 : a;
      obs.reset();
      Eigen::VectorXd prev_p;
      for (std::size_t i = s0; i < e; ++i) {
        feed(i);
        if (i > s0) u.col(static_cast<Eigen::Index>(i)) = obs.beta() - (obs.momentum() - prev_p) / (log.t[i] - log.t[i - 1]);
        prev_p = obs.momentum();
      }
      a = e;
    }
  };
  if (opt.source == FrictionSource::kTorqueSensor) {
    MotorFrictionObserver obs(model.armature(), opt.observer);
    fill(obs, [&](std::size_t i) {
      const auto c = static_cast<Eigen::Index>(i);
      obs.update(log.t[i], log.dq.col(c), tau.col(c), log.tau_j.col(c));
    });
  } else {
    MomentumObserver obs(model, opt.observer);
    fill(obs, [&](std::size_t i) {
      const auto c = static_cast<Eigen::Index>(i);
      obs.update(log.t[i], log.q.col(c), log.dq.col(c), tau.col(c));
    });
  }
}

std::string count_text(std::size_t n, const char* what) { return fmt::format("{} {}{}", n, what, n == 1 ? "" : "s"); }

}  // namespace

// Zero-phase difference of q over k-w..k+w (header), w = max(1, floor(window / 2h)) with h the
// median step.
Eigen::MatrixXd smoothed_velocity(const std::vector<double>& t, const Eigen::MatrixXd& q, double window) {
  const std::size_t N = t.size();
  std::vector<double> steps(N - 1);
  for (std::size_t k = 0; k + 1 < N; ++k) steps[k] = t[k + 1] - t[k];
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
  const double h = steps[steps.size() / 2];
  const std::size_t w = std::max<std::size_t>(1, static_cast<std::size_t>(std::floor(window / (2.0 * h) + 1e-9)));
  Eigen::MatrixXd v(q.rows(), q.cols());
  for (std::size_t k = 0; k < N; ++k) {
    const std::size_t a = k >= w ? k - w : 0, b = std::min(N - 1, k + w);
    const auto K = static_cast<Eigen::Index>(k);
    if (a == k || b == k) {  // an end: one-sided
      v.col(K) = (q.col(static_cast<Eigen::Index>(b)) - q.col(static_cast<Eigen::Index>(a))) / (t[b] - t[a]);
      continue;
    }
    // The two one-sided slopes weighted by the other side's span: exact for a parabola on any
    // grid, (q_b - q_a) / (t_b - t_a) on a uniform one.
    const double ha = t[k] - t[a], hb = t[b] - t[k];
    v.col(K) = ((q.col(static_cast<Eigen::Index>(b)) - q.col(K)) * (ha / hb) + (q.col(K) - q.col(static_cast<Eigen::Index>(a))) * (hb / ha)) / (ha + hb);
  }
  return v;
}

Eigen::MatrixXd despike(const Eigen::MatrixXd& x, double threshold, std::size_t* replaced) {
  constexpr Eigen::Index W = 3;
  Eigen::MatrixXd out = x;
  std::size_t count = 0;
  const Eigen::Index N = x.cols();
  if (N < 2 * W + 1) {
    if (replaced) *replaced = 0;
    return out;
  }
  std::vector<double> med(static_cast<std::size_t>(N)), dev(static_cast<std::size_t>(N)), mad(static_cast<std::size_t>(N));
  double window[2 * W + 1], spread[2 * W + 1];
  for (Eigen::Index j = 0; j < x.rows(); ++j) {
    for (Eigen::Index k = 0; k < N; ++k) {
      const Eigen::Index a = std::clamp<Eigen::Index>(k - W, 0, N - (2 * W + 1));
      for (Eigen::Index i = 0; i < 2 * W + 1; ++i) window[i] = x(j, a + i);
      std::nth_element(window, window + W, window + 2 * W + 1);
      const double m = window[W];
      for (Eigen::Index i = 0; i < 2 * W + 1; ++i) spread[i] = std::abs(x(j, a + i) - m);
      std::nth_element(spread, spread + W, spread + 2 * W + 1);
      const auto ks = static_cast<std::size_t>(k);
      med[ks] = m;
      dev[ks] = std::abs(x(j, k) - m);
      mad[ks] = 1.4826 * spread[W];
    }
    // The signal's own high-frequency noise (median over the log) is the floor of the local scale:
    // a flat stretch (MAD 0) must not turn every small step into a spike.
    std::vector<double> d = dev;
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    const double noise = 1.4826 * d[d.size() / 2];
    for (Eigen::Index k = 0; k < N; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      const double scale = std::max(mad[ks], noise);
      if (scale > 0.0 && dev[ks] > threshold * scale) {
        out(j, k) = med[ks];
        ++count;
      }
    }
  }
  if (replaced) *replaced = count;
  return out;
}

Eigen::VectorXd velocity_resolution(const Log& log, double window) {
  const std::size_t N = log.n_samples();
  Eigen::VectorXd floor = Eigen::VectorXd::Zero(log.n_joints);
  if (N < 3) return floor;
  std::vector<double> steps(N - 1);
  for (std::size_t k = 0; k + 1 < N; ++k) steps[k] = log.t[k + 1] - log.t[k];
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
  const double h = steps[steps.size() / 2];
  const double span = 2.0 * std::max(1.0, std::floor(window / (2.0 * h) + 1e-9)) * h;
  for (Eigen::Index j = 0; j < log.q.rows(); ++j) {
    double step = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k + 1 < N; ++k) {
      const double d = std::abs(log.q(j, static_cast<Eigen::Index>(k + 1)) - log.q(j, static_cast<Eigen::Index>(k)));
      if (d > 1e-12) step = std::min(step, d);
    }
    if (std::isfinite(step)) floor[j] = 1.5 * step / span;
  }
  return floor;
}

Log velocity_log(const Log& log, double window) {
  Log vel;
  vel.n_joints = log.n_joints;
  vel.t = log.t;
  vel.has_dq_des = log.has_dq_des;
  vel.dq_des = log.dq_des;
  vel.dq = smoothed_velocity(log.t, log.q, window);
  return vel;
}

Eigen::MatrixXd observer_velocity(const Log& log, ObserverVelocity kind, std::string* note) {
  if (kind == ObserverVelocity::kLogged || log.n_samples() < 3) return log.dq;
  const Eigen::MatrixXd dq_cd = differentiate(log.t, log.q);
  if (kind == ObserverVelocity::kFromPositions) return dq_cd;
  // The logged velocity's lag, measured on the log itself: dq_cd(t) ~ dq(t + lag), so
  // dq_cd - dq ~ lag * q'' (first order); lag per joint by least squares, then dq + lag * q''.
  Eigen::MatrixXd v = log.dq;
  const Eigen::MatrixXd ddq = differentiate(log.t, log.dq);
  std::string lags;
  for (Eigen::Index j = 0; j < ddq.rows(); ++j) {
    const double den = ddq.row(j).squaredNorm();
    const double lag = den > 0.0 ? std::clamp((dq_cd.row(j) - log.dq.row(j)).dot(ddq.row(j)) / den, 0.0, 0.1) : 0.0;
    v.row(j) += lag * ddq.row(j);
    lags += fmt::format("{}{:.3g}", j == 0 ? "" : " ", 1e3 * lag);
  }
  if (note) *note = fmt::format("logged velocity lags the positions by {} ms (per joint); the observer uses it advanced by that", lags);
  return v;
}

const char* to_string(ObserverVelocity v) {
  switch (v) {
    case ObserverVelocity::kLogged: return "logged";
    case ObserverVelocity::kFromPositions: return "from_positions";
    case ObserverVelocity::kLagCorrected: return "lag_corrected";
  }
  return "logged";
}
const char* to_string(RegressorVelocity v) { return v == RegressorVelocity::kFromPositions ? "from_positions" : "logged"; }

namespace {

/// One pass of --auto-exclude for one joint (FrictionFitOptions::auto_exclude): the current fit's
/// residual, its robust scale per speed band (the residual grows with speed without any contact),
/// runs where it exceeds auto_exclude_sigma x that scale for at least 2 / K, widened by 3 / K; the
/// rows inside are dropped (rows and their row_* kept in step) and `refit` called on the rest.
/// Returns the segments (empty: nothing dropped); *fraction gets the share of the rows they hold,
/// and nothing is dropped when it exceeds auto_exclude_max_fraction.
template <typename Refit>
std::vector<TimeSegment> auto_exclude_pass(RegressionRows& rows, std::vector<double>& row_t, std::vector<double>& row_v, std::vector<int>& row_log,
                                           const JointFitDetail& d, double K, const FrictionFitOptions& opt, double* fraction_out, Refit&& refit) {
  // A run touching a segment of an earlier pass (within 3 / K) is that contact's tail: any length.
  const int m = rows.m;
  const std::size_t R = rows.rows();
  const Eigen::VectorXd th = d.theta.unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; });
  std::vector<double> e(R);
  for (std::size_t i = 0; i < R; ++i) {
    double f = 0.0;
    for (int c = 0; c < m; ++c) f += rows.w[i * static_cast<std::size_t>(m) + static_cast<std::size_t>(c)] * th[c];
    e[i] = std::abs(rows.y[i] - f);
  }
  // Speed bands: 8 quantiles of |dq| over the rows; the scale of each is 1.4826 MAD of |e| in it.
  constexpr int kBands = 8;
  std::vector<double> v = row_v;
  std::sort(v.begin(), v.end());
  double edges[kBands + 1];
  for (int b = 0; b <= kBands; ++b) edges[b] = v[std::min(R - 1, R * static_cast<std::size_t>(b) / kBands)];
  auto band_of = [&](double x) {
    int b = 0;
    while (b + 1 < kBands && x > edges[b + 1]) ++b;
    return b;
  };
  std::vector<std::vector<double>> in_band(kBands);
  for (std::size_t i = 0; i < R; ++i) in_band[static_cast<std::size_t>(band_of(row_v[i]))].push_back(e[i]);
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
    while (end < R && row_log[end] == row_log[i] && e[end] > opt.auto_exclude_sigma * scale[band_of(row_v[end])]) ++end;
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
    while (g < segments.size() && (segments[g].log < row_log[i] || (segments[g].log == row_log[i] && segments[g].t1 < row_t[i]))) ++g;
    if (g < segments.size() && segments[g].log == row_log[i] && row_t[i] >= segments[g].t0) {
      out[i] = 1;
      ++excluded;
    }
  }
  *fraction_out = static_cast<double>(excluded) / static_cast<double>(R);
  if (excluded == 0 || *fraction_out > opt.auto_exclude_max_fraction) return excluded == 0 ? std::vector<TimeSegment>{} : segments;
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

const char* to_string(FitMethod method) {
  switch (method) {
    case FitMethod::kLeastSquares: return "ls";
    case FitMethod::kHuber: return "huber";
    case FitMethod::kCauchy: return "cauchy";
  }
  return "ls";
}

const char* to_string(FrictionSource source) { return source == FrictionSource::kTorqueSensor ? "torque_sensor" : "sensorless"; }

const char* to_string(RegressorKind kind) { return kind == RegressorKind::kFiltered ? "filtered" : "plain"; }
const char* to_string(Discretization d) { return d == Discretization::kExact ? "exact" : "euler"; }

TimeSegment parse_time_segment(const std::string& text) {
  auto fail = [&](const std::string& why) -> TimeSegment {
    throw InputError(fmt::format("--exclude '{}': {} (expected t0:t1 or k:t0:t1, seconds in the log's clock, k the 1-based log)", text, why));
  };
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t c = text.find(':', start);
    parts.push_back(text.substr(start, c == std::string::npos ? std::string::npos : c - start));
    if (c == std::string::npos) break;
    start = c + 1;
  }
  if (parts.size() != 2 && parts.size() != 3) return fail("wrong number of fields");
  auto number = [&](const std::string& s, double& v) {
    std::size_t used = 0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      return false;
    }
    return used == s.size() && std::isfinite(v);
  };
  TimeSegment seg;
  std::size_t at = 0;
  if (parts.size() == 3) {
    double k = 0.0;
    if (!number(parts[0], k) || k < 1.0 || k != std::floor(k)) return fail("'" + parts[0] + "' is not a log number >= 1");
    seg.log = static_cast<int>(k) - 1;
    at = 1;
  }
  if (!number(parts[at], seg.t0)) return fail("'" + parts[at] + "' is not a number");
  if (!number(parts[at + 1], seg.t1)) return fail("'" + parts[at + 1] + "' is not a number");
  if (!(seg.t1 > seg.t0)) return fail("t1 must be greater than t0");
  return seg;
}

FrictionFitResult fit_friction(const RobotModel& model, const std::vector<Log>& logs, const FrictionFitOptions& opt) {
  const int n = model.dof();
  if (logs.empty()) throw InputError("fit_friction: no logs given");
  for (std::size_t li = 0; li < logs.size(); ++li) {
    const Log& log = logs[li];
    const std::string name = log.path.empty() ? fmt::format("log {}", li + 1) : log.path;
    if (log.n_joints != n) throw_input_error(name, 0, 0, fmt::format("has {} joints, the robot has {}", log.n_joints, n));
    if (log.n_samples() < 2) throw_input_error(name, 0, 0, "needs at least 2 samples");
    if (opt.source == FrictionSource::kTorqueSensor && !log.has_tau_j) {
      throw_input_error(name, 0, 0, fmt::format("has no joint torque columns tau_j1..tau_j{}: the torque-sensor source needs them", n));
    }
  }
  for (const TimeSegment& s : opt.exclude) {
    if (s.log >= static_cast<int>(logs.size())) {
      throw InputError(fmt::format("--exclude {}:{}:{}: there are only {} logs", s.log + 1, s.t0, s.t1, logs.size()));
    }
  }
  const Eigen::VectorXd K = observer_gains(opt.observer, n);
  const FrictionModelType type = opt.model;
  const bool offset = opt.offset;
  const int m = friction_parameter_count(type, offset);
  const bool robust = opt.method != FitMethod::kLeastSquares;
  const bool filtered = opt.regressor == RegressorKind::kFiltered;
  const Discretization disc = opt.observer.discretization;
  const bool measured = opt.rest == RestSamples::kMeasured;
  const bool asym = type == FrictionModelType::kAsymmetric;

  FrictionFitResult result;
  // Deadband.
  Eigen::VectorXd eps;
  if (opt.deadband.size() == 0) {
    std::vector<const Log*> ptrs;
    for (const Log& l : logs) ptrs.push_back(&l);
    result.deadband = estimate_deadband(ptrs, opt.deadband_estimation);
    result.deadband_estimated = true;
    eps = result.deadband.eps;
    for (int j = 0; j < n; ++j) {
      if (result.deadband.standstill[static_cast<std::size_t>(j)] == 0) {
        result.notes.push_back(fmt::format("joint {}: no standstill segment found; velocity deadband set to the floor {} rad/s", j + 1,
                                           opt.deadband_estimation.floor));
      }
    }
  } else if (opt.deadband.size() == 1) {
    eps = Eigen::VectorXd::Constant(n, opt.deadband[0]);
  } else if (opt.deadband.size() == n) {
    eps = opt.deadband;
  } else {
    throw InputError(fmt::format("--deadband: expected 1 or {} values (one per joint), got {}", n, opt.deadband.size()));
  }
  if (result.deadband_estimated && opt.regressor_velocity == RegressorVelocity::kFromPositions) {
    // A resting joint on an encoder edge flips q by one step: the positions' velocity then reads
    // step / span. The estimated deadband must lie above that (the logged dq may hide it); the
    // coarsest log decides (files written with fewer digits than the encoder resolves).
    for (const Log& l : logs) {
      const Eigen::VectorXd floor = velocity_resolution(l, opt.velocity_window);
      for (int j = 0; j < n; ++j) {
        if (floor[j] > eps[j]) {
          result.notes.push_back(fmt::format("joint {}: velocity deadband raised from {:.3g} to {:.3g} rad/s: 1.5 x the position step of {} over "
                                             "the velocity window", j + 1, eps[j], floor[j], l.path.empty() ? std::string("a log") : l.path));
          eps[j] = floor[j];
        }
      }
    }
  }
  for (int j = 0; j < n; ++j) {
    if (!(eps[j] >= 0.0) || !std::isfinite(eps[j])) throw InputError(fmt::format("--deadband: joint {}: must be finite and >= 0, got {}", j + 1, eps[j]));
  }

  std::vector<JointAccumulator> acc;
  acc.reserve(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) acc.emplace_back(m, robust || opt.auto_exclude);

  RegionOptions ropt;
  ropt.eps = eps;
  ropt.lookahead = opt.lookahead;
  Eigen::VectorXd raw(m), raw_prev(m), filt(m);
  for (std::size_t li = 0; li < logs.size(); ++li) {
    const Log& log = logs[li];
    const std::string name = log.path.empty() ? fmt::format("log {}", li + 1) : log.path;
    const std::size_t N = log.n_samples();
    // The observer's momentum p = M dq is where a lagging (causally filtered) logged velocity
    // does harm: K (p - p(0)) carries M q'' x lag into r. Offline, the velocity can come from the
    // positions with a zero-phase central difference instead (the regions and the regressor get
    // theirs from RegressorVelocity, the breakaway events keep the logged one: below).
    Eigen::MatrixXd v_observer;  // empty: the logged dq
    if (opt.observer_velocity != ObserverVelocity::kLogged && N >= 3) {
      std::string note;
      v_observer = observer_velocity(log, opt.observer_velocity, &note);
      if (!note.empty()) result.notes.push_back(name + ": " + note);
    }
    const Eigen::MatrixXd& dq_observer = v_observer.size() ? v_observer : log.dq;
    Eigen::MatrixXd despiked;  // empty: the logged torque
    if (opt.despike) {
      std::size_t spikes = 0;
      despiked = despike(log.tau, opt.despike_threshold, &spikes);
      if (spikes > 0) {
        result.notes.push_back(fmt::format("{}: --despike replaced {} drive torque {} (single-sample spikes above {} robust sigma of their "
                                           "+-3-sample neighbourhood) by the neighbourhood's median",
                                           name, spikes, spikes == 1 ? "sample" : "samples", opt.despike_threshold));
      } else {
        despiked.resize(0, 0);
      }
    }
    const Eigen::MatrixXd& tau_observer = despiked.size() ? despiked : log.tau;
    const ObserverRun run = opt.source == FrictionSource::kTorqueSensor ? run_motor_observer(model.armature(), log, opt.observer, dq_observer, tau_observer)
                                                                       : run_observer(model, log, opt.observer, dq_observer, tau_observer);
    if (disc == Discretization::kEuler && run.max_gain_step > 1.0) {
      result.notes.push_back(fmt::format("{}: Euler observer with K*dt up to {:.3g} ({}): use the exact discretization", name,
                                         run.max_gain_step, run.max_gain_step >= 2.0 ? "unstable" : "rings"));
    }
    if (!log.gaps.empty()) {
      result.notes.push_back(fmt::format("{}: {} (longest {:.4g} s); the observer uses the real time steps", name,
                                         count_text(log.gaps.size(), "time gap"), log.dt_max));
    }
    // Velocity of the regions and the regressor: the logged one, or a wide central difference of
    // q (zero phase; averaging over 2w steps divides the encoder quantization's step by 2w).
    const Log vel = opt.regressor_velocity == RegressorVelocity::kFromPositions && N >= 3 ? velocity_log(log, opt.velocity_window) : Log();
    const Log& vlog = vel.n_samples() ? vel : log;
    const RegionMap regions = classify_regions(vlog, ropt);
    // Breakaway events (static friction) keep the causal logged velocity: the holding torque's
    // ramp is read up to the first slip sample, and a zero-phase velocity (regions or the
    // observer's momentum) sees the motion, and the drop of the holding torque, before it starts.
    const RegionMap event_regions = &vlog == &log ? RegionMap() : classify_regions(log, ropt);
    const RegionMap& ev_regions = event_regions.n > 0 ? event_regions : regions;
    std::vector<char> excluded(N, 0);
    for (const TimeSegment& s : opt.exclude) {
      if (s.log != -1 && s.log != static_cast<int>(li)) continue;
      for (std::size_t k = 0; k < N; ++k) {
        if (log.t[k] >= s.t0 && log.t[k] <= s.t1) excluded[k] = 1;
      }
    }
    // The events' holding torque u_direct with the logged velocity, computed only where an
    // event can read it (before every start from rest); elsewhere it stays the observer run's.
    Eigen::MatrixXd u_events;
    if (v_observer.size() && !log.dq_differentiated) {
      u_events = run.u_direct;
      logged_direct_input(model, log, tau_observer, ev_regions, opt, u_events);
    }
    const Eigen::MatrixXd& u_ev = u_events.size() ? u_events : run.u_direct;
    for (const BreakawayEvent& ev : find_breakaway_events(log, ev_regions, u_ev, run.r, K, opt.breakaway)) {
      if (excluded[ev.sample] != 0) continue;
      acc[static_cast<std::size_t>(ev.joint)].events.push_back(ev);
    }
    for (int j = 0; j < n; ++j) {
      JointAccumulator& a = acc[static_cast<std::size_t>(j)];
      filt.setZero();
      double z_filt = 0.0, z_prev = 0.0;  // the known rest input and its filtered value
      const double warmup = filtered ? 0.0 : opt.warmup_periods / K[j];
      for (std::size_t k = 0; k < N; ++k) {
        const Eigen::Index kk = static_cast<Eigen::Index>(k);
        const Region region = regions.at(j, k);
        const double dq = vlog.dq(j, kk);
        const double hold = sign_of(run.r(j, kk));
        const bool at_rest = region != Region::kSlip;
        double z = 0.0;
        if (measured && at_rest) {
          raw.setZero();
          z = run.u_direct(j, kk);
        } else {
          friction_regressor(type, offset, region, dq, hold, raw);
        }
        const double* row = raw.data();
        if (filtered) {
          if (k > 0) {
            const FilterStep fs = filter_step(K[j], log.t[k] - log.t[k - 1], disc);
            filt = fs.a * filt + fs.b0 * raw_prev + fs.b1 * raw;
            z_filt = fs.a * z_filt + fs.b0 * z_prev + fs.b1 * z;
          }
          raw_prev = raw;
          z_prev = z;
          row = filt.data();
        } else if (log.t[k] - log.t[0] < warmup || (measured && at_rest)) {
          continue;
        }
        if (excluded[k] != 0) continue;
        switch (region) {
          case Region::kSlip: (dq > 0.0 ? a.slip_pos : a.slip_neg) += 1; break;
          case Region::kStick: ++a.stick; break;
          case Region::kBreakaway: {
            ++a.breakaway;
            const int side = asym && hold < 0.0 ? 1 : 0;
            a.hold_sum[static_cast<std::size_t>(side)] += hold * run.u_direct(j, kk);
            a.hold_count[static_cast<std::size_t>(side)] += 1;
            break;
          }
        }
        for (int i = 0; i < m; ++i) a.support[static_cast<std::size_t>(i)] += raw[i] != 0.0 ? 1 : 0;
        const double y = run.r(j, kk) - z_filt;
        a.ls.add(row, y);
        if (a.keep) {
          a.rows.add(row, y);
          a.row_t.push_back(log.t[k]);
          a.row_v.push_back(std::abs(dq));
          a.row_log.push_back(static_cast<int>(li));
        }
      }
    }
  }

  // Per joint: support, solve, static friction, identifiability.
  FrictionFile& file = result.file;
  file.model = type;
  file.velocity_deadband = eps;
  file.observer_gain = K;
  file.regressor = to_string(opt.regressor);
  file.discretization = to_string(disc);
  file.source = to_string(opt.source);
  file.torque_timing = to_string(opt.observer.torque_timing);
  file.observer_velocity = to_string(opt.observer_velocity);
  file.regressor_velocity = to_string(opt.regressor_velocity);
  if (opt.regressor_velocity == RegressorVelocity::kFromPositions) file.velocity_window = opt.velocity_window;
  for (std::size_t li = 0; li < logs.size(); ++li) {
    file.logs.push_back(logs[li].path.empty() ? fmt::format("log {} (in memory)", li + 1) : logs[li].path);
  }
  const std::vector<std::string> names = friction_parameter_names(type, offset);
  for (int j = 0; j < n; ++j) {
    JointAccumulator& a = acc[static_cast<std::size_t>(j)];
    JointFitDetail d;
    d.slip_positive = a.slip_pos;
    d.slip_negative = a.slip_neg;
    d.stick = a.stick;
    d.breakaway = a.breakaway;
    d.events = a.events;
    std::map<std::string, std::string> reasons;
    std::vector<bool> select(static_cast<std::size_t>(m), true);
    auto drop = [&](int col, const std::string& why) {
      select[static_cast<std::size_t>(col)] = false;
      if (reasons.count(names[static_cast<std::size_t>(col)]) == 0) reasons[names[static_cast<std::size_t>(col)]] = why;
    };
    const std::size_t slip = a.slip_pos + a.slip_neg;
    const std::size_t need = opt.min_support;
    const int sides = asym ? 2 : 1;
    if (slip < need) {
      const std::string why = fmt::format("joint never moved ({} with |dq| >= {:.3g} rad/s; {} needed)",
                                          count_text(slip, "sample"), eps[j], need);
      for (int c = 0; c < 5 * sides; ++c) drop(c, why);
    } else if (!asym && (a.slip_pos < need || a.slip_neg < need)) {
      const std::string why = fmt::format("motion in one direction only ({} with dq > 0, {} with dq < 0): a symmetric "
                                          "model cannot be identified from it; use model asymmetric for the side that moved",
                                          a.slip_pos, a.slip_neg);
      for (int c : {0, 2, 3, 4}) drop(c, why);
    } else if (asym) {
      if (a.slip_pos < need) {
        for (int c = 0; c < 5; ++c) drop(c, fmt::format("no motion with dq > 0 ({}; {} needed)", count_text(a.slip_pos, "sample"), need));
      }
      if (a.slip_neg < need) {
        for (int c = 5; c < 10; ++c) drop(c, fmt::format("no motion with dq < 0 ({}; {} needed)", count_text(a.slip_neg, "sample"), need));
      }
    }
    for (int c = 0; c < m; ++c) {
      if (select[static_cast<std::size_t>(c)] && a.support[static_cast<std::size_t>(c)] == 0) {
        const bool is_static = c % 5 == 1 && c < 5 * sides;
        drop(c, is_static ? "no breakaway samples" : "no samples support this column");
      }
    }
    auto solve = [&](const StreamingLeastSquares& ls) {
      d.ls = ls.solve(select, opt.rank_tolerance);
      for (int c = 0; c < m; ++c) {
        if (d.ls.dropped[static_cast<std::size_t>(c)]) {
          drop(c, "linearly dependent on the other columns on this data (rank-deficient regressor)");
        }
      }
      d.theta = d.ls.theta;
      d.stderr_ = d.ls.stderr_;
      d.rms = d.ls.rms;
      d.r2 = d.ls.r2;
      bool any = false;
      for (bool s : select) any = any || s;
      if (robust && any) {
        RobustOptions ro = opt.robust;
        ro.loss = opt.method == FitMethod::kHuber ? RobustLoss::kHuber : RobustLoss::kCauchy;
        d.robust = fit_robust(a.rows, select, d.ls.theta.unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; }), ro);
        d.robust_used = true;
        d.theta = d.robust.theta;
        d.stderr_ = d.robust.stderr_;
        d.rms = d.robust.rms;
        d.r2 = d.robust.r2;
      }
    };
    solve(a.ls);
    if (opt.auto_exclude && a.rows.rows() > 0) {
      // Up to three passes: the first fit is pulled by the contacts, so its residual's scale is
      // too large; each refit sharpens the next pass.
      const std::size_t rows0 = a.rows.rows();
      for (int pass = 0; pass < 3; ++pass) {
        double fraction = 0.0;
        std::vector<TimeSegment> seg = auto_exclude_pass(a.rows, a.row_t, a.row_v, a.row_log, d, K[j], opt, &fraction, solve);
        if (seg.empty()) break;
        if (fraction > opt.auto_exclude_max_fraction) {
          result.notes.push_back(fmt::format("joint {}: --auto-exclude: the residual jumps on {:.1f} % of the rows (more than {:.0f} %): no more "
                                             "left out (check the model; --exclude for known contacts)", j + 1, 100.0 * fraction,
                                             100.0 * opt.auto_exclude_max_fraction));
          break;
        }
        d.auto_excluded.insert(d.auto_excluded.end(), seg.begin(), seg.end());
      }
      if (!d.auto_excluded.empty()) {
        std::sort(d.auto_excluded.begin(), d.auto_excluded.end(), [](const TimeSegment& x, const TimeSegment& y) {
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
          list += fmt::format("{}{}{:.3f}-{:.3f} s", g ? ", " : "", logs.size() > 1 ? fmt::format("log {} ", sg.log + 1) : "", sg.t0, sg.t1);
        }
        result.notes.push_back(fmt::format("joint {}: --auto-exclude left out {} ({:.1f} % of the rows; residual above {} robust sigma of its "
                                           "speed band for >= 2/K): {}{}", j + 1, count_text(d.auto_excluded.size(), "segment"),
                                           100.0 * static_cast<double>(rows0 - a.rows.rows()) / static_cast<double>(rows0), opt.auto_exclude_sigma,
                                           list, d.auto_excluded.size() > 5 ? ", ..." : ""));
      }
    }
    if (d.robust_used && !d.robust.converged) {
      result.notes.push_back(fmt::format("joint {}: robust fit did not converge: {}", j + 1, d.robust.message));
    }
    // Static friction from the breakaway events (per side for asymmetric).
    d.static_ls = Eigen::VectorXd::Constant(sides, kNaN);
    std::size_t used_events = 0;
    for (int side = 0; side < sides; ++side) {
      const int col = 5 * side + 1;
      d.static_ls[side] = measured ? (a.hold_count[side] > 0 ? a.hold_sum[side] / static_cast<double>(a.hold_count[side]) : kNaN)
                                   : d.theta[col];
      std::vector<double> peaks;
      std::size_t unresolved = 0;
      for (const BreakawayEvent& ev : a.events) {
        if (asym && !(side == 0 ? ev.direction > 0.0 : ev.direction < 0.0)) continue;
        // The holding torque must point along the motion that starts; if it never did before
        // the first slip sample, the breakaway fell between samples: no estimate from it.
        // (hold_ramp, the robust end-of-ramp fit: regions.hpp; NaN when the rest is too short.)
        if (ev.hold_ramp > 0.0) peaks.push_back(ev.hold_ramp);
        else ++unresolved;
      }
      used_events += peaks.size();
      if (unresolved > 0) {
        result.notes.push_back(fmt::format("joint {}: {} of {} breakaway event{} not used for static friction: no holding torque "
                                           "along the motion before it started (the breakaway fell between samples)",
                                           j + 1, unresolved, unresolved + peaks.size(), unresolved + peaks.size() == 1 ? "" : "s"));
      }
      if (peaks.empty()) {
        d.theta[col] = kNaN;
        d.stderr_[col] = kNaN;
        select[static_cast<std::size_t>(col)] = false;
        reasons[names[static_cast<std::size_t>(col)]] =
            unresolved > 0
                ? fmt::format("no usable breakaway event ({} found, none with a holding torque along the motion before it started: "
                              "the breakaway fell between samples)", unresolved)
            : asym ? fmt::format("no breakaway events with dq {} 0 (motion starting after >= {:.3g} s at rest)", side == 0 ? ">" : "<",
                               opt.breakaway.min_rest)
                 : fmt::format("no breakaway events (the joint never started moving after >= {:.3g} s at rest)", opt.breakaway.min_rest);
        continue;
      }
      // Huber location of the events (scale: MAD), so that one event hit by a contact or a
      // current spike cannot move the estimate far; equals the mean when the events agree.
      double mean = 0.0;
      for (double p : peaks) mean += p;
      mean /= static_cast<double>(peaks.size());
      if (peaks.size() >= 3) {
        std::vector<double> dev(peaks.size());
        for (int iter = 0; iter < 20; ++iter) {
          for (std::size_t i = 0; i < peaks.size(); ++i) dev[i] = std::abs(peaks[i] - mean);
          std::nth_element(dev.begin(), dev.begin() + static_cast<std::ptrdiff_t>(dev.size() / 2), dev.end());
          const double scale = 1.4826 * dev[dev.size() / 2];
          if (!(scale > 0.0)) break;
          double sw = 0.0, swx = 0.0;
          for (double p : peaks) {
            const double u = std::abs(p - mean) / (1.345 * scale);
            const double w = u <= 1.0 ? 1.0 : 1.0 / u;
            sw += w;
            swx += w * p;
          }
          const double next = swx / sw;
          const bool done = std::abs(next - mean) <= 1e-9 * (1.0 + std::abs(mean));
          mean = next;
          if (done) break;
        }
      }
      double var = 0.0;
      for (double p : peaks) var += (p - mean) * (p - mean);
      d.theta[col] = mean;
      d.stderr_[col] = peaks.size() > 1 ? std::sqrt(var / static_cast<double>(peaks.size() - 1) / static_cast<double>(peaks.size())) : kNaN;
      reasons.erase(names[static_cast<std::size_t>(col)]);  // events identify it even without LS support
    }
    for (int c = 0; c < m; ++c) {
      if (reasons.count(names[static_cast<std::size_t>(c)]) != 0) {
        d.theta[c] = kNaN;
        d.stderr_[c] = kNaN;
      }
    }

    JointFriction jf;
    jf.name = model.drives()[static_cast<std::size_t>(j)].name;
    jf.params = friction_parameters(type, d.theta, offset);
    jf.stderr_ = friction_parameters(type, d.stderr_, offset);
    jf.has_offset = offset;
    jf.not_identifiable = reasons;
    jf.fit.method = to_string(opt.method);
    jf.fit.samples = d.ls.rows;
    jf.fit.rms = d.rms;
    jf.fit.r2 = d.r2;
    jf.fit.condition = d.ls.condition;
    jf.fit.rank = d.ls.rank;
    jf.fit.identifiable = reasons.empty();
    jf.fit.breakaway_events = used_events;
    file.joints.push_back(std::move(jf));
    result.joints.push_back(std::move(d));
  }
  return result;
}

}  // namespace ident
