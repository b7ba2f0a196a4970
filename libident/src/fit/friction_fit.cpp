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

FrictionFitResult fit_friction(const RobotModel& model, const std::vector<Log>& logs,
                               const FrictionFitOptions& opt) {
  using namespace friction_steps;
  check_fit_inputs(model, logs, opt);
  const int n = model.dof();
  const Eigen::VectorXd K = observer_gains(opt.observer, n);
  const int m = friction_parameter_count(opt.model, opt.offset);
  FrictionFitResult result;
  const Eigen::VectorXd eps = fit_deadband(logs, opt, n, result);

  // Rows: one streaming fit per joint over all logs (rows kept for a robust fit or auto-exclude).
  std::vector<JointAccumulator> acc;
  acc.reserve(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j)
    acc.emplace_back(m, opt.method != FitMethod::kLeastSquares || opt.auto_exclude);
  RegionOptions regions;
  regions.eps = eps;
  regions.lookahead = opt.lookahead;
  for (std::size_t li = 0; li < logs.size(); ++li)
    accumulate_log(model, logs[li], li, opt, K, regions, acc, result.notes);

  // Per joint: support, solve, static friction, identifiability.
  describe_fit(result.file, logs, opt, eps, K);
  for (int j = 0; j < n; ++j)
    fit_joint(model, j, logs.size(), opt, K[j], eps[j], acc[static_cast<std::size_t>(j)], result);
  return result;
}

}  // namespace ident
