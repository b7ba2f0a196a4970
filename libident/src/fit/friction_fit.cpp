// fit_friction: a list of named steps (friction_fit_steps.hpp says where each lives): inputs ->
// deadband -> per log, observer -> regions -> events -> regressor rows -> per joint, support ->
// streaming LS -> robust -> auto-exclude -> static friction from breakaway events ->
// identifiability. Header: the rules.

#include "ident/fit/friction_fit.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <stdexcept>

#include "friction_fit_steps.hpp"
#include "ident/core/error.hpp"

namespace ident {

Eigen::MatrixXd observer_velocity(const Log& log, ObserverVelocity kind, std::string* note) {
  if (kind == ObserverVelocity::kLogged || log.n_samples() < 3) return log.dq;
  if (kind == ObserverVelocity::kFromPositions) return differentiate(log.t, log.q);
  return lag_corrected_velocity(log, note);
}

TimeSegment parse_time_segment(const std::string& text) {
  auto fail = [&](const std::string& why) -> TimeSegment {
    throw InputError(
        fmt::format("exclude '{}': {} (expected t0:t1 or k:t0:t1, seconds in the log's clock, k "
                    "the 1-based log)",
                    text, why));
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
    if (!number(parts[0], k) || k < 1.0 || k != std::floor(k))
      return fail("'" + parts[0] + "' is not a log number >= 1");
    seg.log = static_cast<int>(k) - 1;
    at = 1;
  }
  if (!number(parts[at], seg.t0)) return fail("'" + parts[at] + "' is not a number");
  if (!number(parts[at + 1], seg.t1)) return fail("'" + parts[at + 1] + "' is not a number");
  if (!(seg.t1 > seg.t0)) return fail("t1 must be greater than t0");
  return seg;
}

namespace friction_steps {

std::string count_text(std::size_t n, const char* what) {
  return fmt::format("{} {}{}", n, what, n == 1 ? "" : "s");
}

void ColumnSelection::drop(int col, const std::string& why) {
  select[static_cast<std::size_t>(col)] = false;
  if (reasons.count(names[static_cast<std::size_t>(col)]) == 0)
    reasons[names[static_cast<std::size_t>(col)]] = why;
}

void check_fit_inputs(const RobotModel& model, const std::vector<Log>& logs,
                      const FrictionFitOptions& opt) {
  const int n = model.dof();
  if (logs.empty()) throw InputError("fit_friction: no logs given");
  for (std::size_t li = 0; li < logs.size(); ++li) {
    const Log& log = logs[li];
    const std::string name = log.path.empty() ? fmt::format("log {}", li + 1) : log.path;
    if (log.n_joints != n)
      throw_input_error(name, 0, 0,
                        fmt::format("has {} joints, the robot has {}", log.n_joints, n));
    if (log.n_samples() < 2) throw_input_error(name, 0, 0, "needs at least 2 samples");
    if (opt.terms.temperature && !log.has_temperature) {
      throw_input_error(name, 0, 0,
                        fmt::format("has no temperature columns temp1..temp{}: --terms "
                                    "temperature needs them (map them with --columns)",
                                    n));
    }
    if (opt.source == FrictionSource::kTorqueSensor && !log.has_tau_j) {
      throw_input_error(
          name, 0, 0,
          fmt::format(
              "has no joint torque columns tau_j1..tau_j{}: the torque-sensor source needs them",
              n));
    }
  }
  for (const TimeSegment& s : opt.exclude) {
    if (s.log >= static_cast<int>(logs.size())) {
      throw InputError(fmt::format("exclude {}:{}:{}: there are only {} logs", s.log + 1, s.t0,
                                   s.t1, logs.size()));
    }
  }
}

Eigen::VectorXd fit_deadband(const std::vector<Log>& logs, const FrictionFitOptions& opt, int n,
                             FrictionFitResult& result) {
  Eigen::VectorXd eps;
  if (opt.deadband.size() == 0) {
    std::vector<const Log*> ptrs;
    for (const Log& l : logs) ptrs.push_back(&l);
    result.deadband = estimate_deadband(ptrs, opt.deadband_estimation);
    result.deadband_estimated = true;
    eps = result.deadband.eps;
    for (int j = 0; j < n; ++j) {
      if (result.deadband.standstill[static_cast<std::size_t>(j)] == 0) {
        result.notes.push_back(fmt::format(
            "joint {}: no standstill segment found; velocity deadband set to the floor {} rad/s",
            j + 1, opt.deadband_estimation.floor));
      }
    }
  } else if (opt.deadband.size() == 1) {
    eps = Eigen::VectorXd::Constant(n, opt.deadband[0]);
  } else if (opt.deadband.size() == n) {
    eps = opt.deadband;
  } else {
    throw InputError(fmt::format("deadband: expected 1 or {} values (one per joint), got {}", n,
                                 opt.deadband.size()));
  }
  if (result.deadband_estimated && opt.regressor_velocity == RegressorVelocity::kFromPositions) {
    // A resting joint on an encoder edge flips q by one step: the positions' velocity then reads
    // step / span. The estimated deadband must lie above that (the logged dq may hide it); the
    // coarsest log decides (files written with fewer digits than the encoder resolves).
    for (const Log& l : logs) {
      const Eigen::VectorXd floor = velocity_resolution(l, opt.velocity_window);
      for (int j = 0; j < n; ++j) {
        if (floor[j] > eps[j]) {
          result.notes.push_back(
              fmt::format("joint {}: velocity deadband raised from {:.3g} to {:.3g} rad/s: 1.5 x "
                          "the position step of {} over "
                          "the velocity window",
                          j + 1, eps[j], floor[j], l.path.empty() ? std::string("a log") : l.path));
          eps[j] = floor[j];
        }
      }
    }
  }
  for (int j = 0; j < n; ++j) {
    if (!(eps[j] >= 0.0) || !std::isfinite(eps[j]))
      throw InputError(
          fmt::format("deadband: joint {}: must be finite and >= 0, got {}", j + 1, eps[j]));
  }
  return eps;
}

/// The friction file's description of the fit: model, deadband, observer, velocity choices, logs.
void describe_fit(FrictionFile& file, const std::vector<Log>& logs, const FrictionFitOptions& opt,
                  const Eigen::VectorXd& eps, const Eigen::VectorXd& K) {
  file.model = opt.model;
  file.terms = opt.terms;
  file.velocity_deadband = eps;
  file.observer_gain = K;
  file.regressor = opt.regressor;
  file.discretization = opt.observer.discretization;
  file.source = opt.source;
  file.torque_timing = opt.observer.torque_timing;
  file.observer_velocity = opt.observer_velocity;
  file.regressor_velocity = opt.regressor_velocity;
  if (opt.regressor_velocity == RegressorVelocity::kFromPositions)
    file.velocity_window = opt.velocity_window;
  for (std::size_t li = 0; li < logs.size(); ++li) {
    file.logs.push_back(logs[li].path.empty() ? fmt::format("log {} (in memory)", li + 1)
                                              : logs[li].path);
  }
}

}  // namespace friction_steps

namespace {

using friction_steps::ColumnLayout;
using friction_steps::ColumnSelection;
using friction_steps::JointAccumulator;
using friction_steps::kNaN;

/// Per joint T_ref: the option's value, or the mean of the finite temperatures of the fit
/// samples (outside --exclude) rounded to 0.1 °C; 25 °C when a joint has none.
Eigen::VectorXd reference_temperatures(const std::vector<Log>& logs, const FrictionFitOptions& opt,
                                       int n) {
  if (std::isfinite(opt.reference_temperature))
    return Eigen::VectorXd::Constant(n, opt.reference_temperature);
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(n), count = Eigen::VectorXd::Zero(n);
  for (std::size_t li = 0; li < logs.size(); ++li) {
    const Log& log = logs[li];
    if (!log.has_temperature || log.temperature.cols() == 0) continue;
    for (std::size_t k = 0; k < log.n_samples(); ++k) {
      bool out = false;
      for (const TimeSegment& s : opt.exclude)
        out = out || ((s.log < 0 || s.log == static_cast<int>(li)) && log.t[k] >= s.t0 &&
                      log.t[k] <= s.t1);
      if (out) continue;
      for (int j = 0; j < n; ++j) {
        const double T = log.temperature(j, static_cast<Eigen::Index>(k));
        if (!std::isfinite(T)) continue;
        sum[j] += T;
        count[j] += 1.0;
      }
    }
  }
  Eigen::VectorXd t_ref(n);
  for (int j = 0; j < n; ++j)
    t_ref[j] = count[j] > 0.0 ? std::round(10.0 * sum[j] / count[j]) / 10.0 : 25.0;
  return t_ref;
}

/// Log-spaced candidate v_s (rad/s) of joint j's Stribeck profile. Not below the deadband eps:
/// a dip narrower than it lies where there are no slip rows, and tau_s would be an extrapolation
/// (on the real UR10e at eps 0.005 a v_s of 0.003 gave tau_s = -147 N·m).
std::vector<double> stribeck_grid(const FrictionFitOptions& opt, double eps) {
  const double lo = std::max(opt.stribeck_min_velocity, eps);
  const double hi = std::max(opt.stribeck_max_velocity, 2.0 * lo);
  const int G = std::max(opt.stribeck_grid, 3);
  std::vector<double> v;
  for (int g = 0; g < G; ++g) v.push_back(lo * std::pow(hi / lo, static_cast<double>(g) / (G - 1)));
  return v;
}

/// The Stribeck velocity of joint j from its profile accumulator (header of friction_fit.hpp):
/// per candidate v_g the LS residual of the model with the slip columns [sgn(dq), sgn(dq) e_g]
/// (the static columns out), the least one refined by a parabola in ln v_s through it and its
/// neighbours; the stderr of v_s from the parabola's curvature. Writes a.shape (both sides the
/// same v_s), a.stribeck_velocity_se, a.stribeck_profile, or a.shape_reasons.
void stribeck_from_profile(int j, const FrictionFitOptions& opt, double eps, JointAccumulator& a,
                           std::vector<std::string>& notes) {
  const int m = a.model_m;
  const int G = static_cast<int>(a.profile_vs.size());
  const ColumnLayout lay(opt.model, opt.terms, opt.offset);
  ColumnSelection cols;
  cols.names = friction_parameter_names(opt.model, opt.terms, opt.offset);
  cols.select.assign(static_cast<std::size_t>(m), true);
  friction_steps::drop_unsupported(opt, a, eps, cols);
  std::vector<bool> base(static_cast<std::size_t>(a.ls.size()), false);
  for (int c = 0; c < m; ++c)
    base[static_cast<std::size_t>(c)] = cols.select[static_cast<std::size_t>(c)];
  for (int side = 0; side < lay.sides; ++side)
    for (int c : lay.family(side, 1)) base[static_cast<std::size_t>(c)] = false;
  bool coulomb = false;
  for (int side = 0; side < lay.sides; ++side)
    coulomb = coulomb || cols.select[static_cast<std::size_t>(lay.base(side, 0))];
  auto fail = [&](const std::string& why) {
    a.shape_reasons["stribeck.velocity"] = why;
    for (FrictionSide* s : {&a.shape.positive, &a.shape.negative}) s->stribeck_velocity = kNaN;
  };
  if (!coulomb)
    return fail("no Coulomb friction to shape (the joint's slip law is not identified)");
  std::vector<double> rss(static_cast<std::size_t>(G), kNaN);
  std::size_t rows = 0;
  for (int g = 0; g < G; ++g) {
    std::vector<bool> sel = base;
    for (int side = 0; side < lay.sides; ++side)
      if (cols.select[static_cast<std::size_t>(lay.base(side, 0))])
        sel[static_cast<std::size_t>(m + side * G + g)] = true;
    const LeastSquaresSolution sol = a.ls.solve(sel, opt.rank_tolerance);
    bool ok = true;
    for (int side = 0; side < lay.sides; ++side)
      ok = ok && !sol.dropped[static_cast<std::size_t>(m + side * G + g)];
    if (ok) rss[static_cast<std::size_t>(g)] = sol.rss;
    rows = sol.rows;
    a.stribeck_profile.emplace_back(a.profile_vs[static_cast<std::size_t>(g)],
                                    ok ? std::sqrt(sol.rss / static_cast<double>(sol.rows)) : kNaN);
  }
  int best = -1;
  for (int g = 0; g < G; ++g)
    if (std::isfinite(rss[static_cast<std::size_t>(g)]) &&
        (best < 0 || rss[static_cast<std::size_t>(g)] < rss[static_cast<std::size_t>(best)]))
      best = g;
  if (best < 0) return fail("every candidate v_s is linearly dependent on the other columns");
  const double x_step = std::log(a.profile_vs[1] / a.profile_vs[0]);
  double x = std::log(a.profile_vs[static_cast<std::size_t>(best)]);
  double se = kNaN;
  if (best > 0 && best + 1 < G && std::isfinite(rss[static_cast<std::size_t>(best - 1)]) &&
      std::isfinite(rss[static_cast<std::size_t>(best + 1)])) {
    const double r0 = rss[static_cast<std::size_t>(best - 1)],
                 r1 = rss[static_cast<std::size_t>(best)],
                 r2 = rss[static_cast<std::size_t>(best + 1)];
    const double curv = (r0 - 2.0 * r1 + r2) / (x_step * x_step);  // d2 RSS / d(ln v)^2
    if (curv > 0.0) {
      x += std::clamp(-0.5 * (r2 - r0) / x_step / curv, -x_step, x_step);
      // RSS(x) ~ RSS_min + (x - x^)^2 / var(x) * sigma^2: var(ln v_s) = 2 sigma^2 / curvature.
      const double p = static_cast<double>(std::count(base.begin(), base.end(), true) + lay.sides);
      const double sigma2 = r1 / std::max(1.0, static_cast<double>(rows) - p - 1.0);
      se = std::exp(x) * std::sqrt(2.0 * sigma2 / curv);
    }
  } else {
    notes.push_back(fmt::format(
        "joint {}: Stribeck velocity at the edge of the searched range {:.3g} .. {:.3g} rad/s",
        j + 1, a.profile_vs.front(), a.profile_vs.back()));
  }
  for (FrictionSide* s : {&a.shape.positive, &a.shape.negative}) s->stribeck_velocity = std::exp(x);
  a.stribeck_velocity_se = se;
}

}  // namespace

FrictionFitResult fit_friction(const RobotModel& model, const std::vector<Log>& logs,
                               const FrictionFitOptions& opt) {
  using namespace friction_steps;
  check_fit_inputs(model, logs, opt);
  const int n = model.dof();
  const Eigen::VectorXd K = observer_gains(opt.observer, n);
  const int m = friction_parameter_count(opt.model, opt.terms, opt.offset);
  const int sides = opt.model == FrictionModelType::kAsymmetric ? 2 : 1;
  FrictionFitResult result;
  const Eigen::VectorXd eps = fit_deadband(logs, opt, n, result);
  const Eigen::VectorXd t_ref = reference_temperatures(logs, opt, n);
  RegionOptions regions;
  regions.eps = eps;
  regions.lookahead = opt.lookahead;
  auto shape_of = [&](int j) {
    JointFrictionParameters shape;
    shape.reference_temperature = t_ref[j];
    return shape;
  };

  // Stribeck: a profile pass first (the candidate columns of every v_s in one pass), v_s per
  // joint from it; the model's rows below use it.
  std::vector<JointFrictionParameters> shapes;
  for (int j = 0; j < n; ++j) shapes.push_back(shape_of(j));
  std::vector<JointAccumulator> profile;
  if (opt.terms.stribeck) {
    std::vector<std::string> profile_notes;  // the same notes come again from the model's pass
    for (int j = 0; j < n; ++j) {
      profile.emplace_back(m, false, stribeck_grid(opt, eps[j]), sides);
      profile.back().shape = shapes[static_cast<std::size_t>(j)];
      for (FrictionSide* s : {&profile.back().shape.positive, &profile.back().shape.negative})
        s->stribeck_velocity = 0.0;  // e = 0 in the model's columns: [sgn(dq), 0]
    }
    for (std::size_t li = 0; li < logs.size(); ++li)
      accumulate_log(model, logs[li], li, opt, K, regions, profile, profile_notes);
    for (int j = 0; j < n; ++j) {
      JointAccumulator& p = profile[static_cast<std::size_t>(j)];
      stribeck_from_profile(j, opt, eps[j], p, result.notes);
      shapes[static_cast<std::size_t>(j)] = p.shape;
    }
  }

  // Rows: one streaming fit per joint over all logs (rows kept for a robust fit or auto-exclude).
  std::vector<JointAccumulator> acc;
  acc.reserve(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    acc.emplace_back(m, opt.method != FitMethod::kLeastSquares || opt.auto_exclude);
    JointAccumulator& a = acc.back();
    a.shape = shapes[static_cast<std::size_t>(j)];
    for (FrictionSide* s : {&a.shape.positive, &a.shape.negative})
      if (!std::isfinite(s->stribeck_velocity)) s->stribeck_velocity = 0.0;
    if (opt.terms.stribeck) {
      const JointAccumulator& p = profile[static_cast<std::size_t>(j)];
      a.stribeck_velocity_se = p.stribeck_velocity_se;
      a.stribeck_profile = p.stribeck_profile;
      a.shape_reasons = p.shape_reasons;
    }
  }
  for (std::size_t li = 0; li < logs.size(); ++li)
    accumulate_log(model, logs[li], li, opt, K, regions, acc, result.notes);

  // Per joint: support, solve, static friction, identifiability.
  describe_fit(result.file, logs, opt, eps, K);
  for (int j = 0; j < n; ++j)
    fit_joint(model, j, logs.size(), opt, K[j], eps[j], acc[static_cast<std::size_t>(j)], result);
  return result;
}

}  // namespace ident
