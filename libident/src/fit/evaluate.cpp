// Prediction of the observer residual by a friction model (header: the rules and metrics).

#include "ident/fit/evaluate.hpp"

#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "ident/core/error.hpp"
#include "ident/fit/friction_fit.hpp"
#include "friction_fit_steps.hpp"
#include "ident/observe/filter.hpp"
#include "ident/observe/friction_model.hpp"
#include "ident/observe/momentum_observer.hpp"
#include "ident/observe/motor_observer.hpp"
#include "ident/observe/regions.hpp"

namespace ident {

namespace {
double zero_if_nan(double v) { return std::isnan(v) ? 0.0 : v; }
FrictionSide finite_side(const FrictionSide& s) {
  FrictionSide o = s;
  o.coulomb = zero_if_nan(s.coulomb);
  o.static_friction = zero_if_nan(s.static_friction);
  for (std::size_t i = 0; i < 3; ++i) o.viscous[i] = zero_if_nan(s.viscous[i]);
  o.stribeck_velocity = zero_if_nan(s.stribeck_velocity);
  o.temperature.coulomb = zero_if_nan(s.temperature.coulomb);
  o.temperature.static_friction = zero_if_nan(s.temperature.static_friction);
  for (double& b : o.temperature.viscous) b = zero_if_nan(b);
  o.load = zero_if_nan(s.load);
  return o;
}
}  // namespace

void friction_steps::check_log_and_friction(const RobotModel& model, const FrictionFile& friction,
                                            const Log& log) {
  const int n = model.dof();
  const std::string name = log.path.empty() ? std::string("log") : log.path;
  if (log.n_joints != n)
    throw_input_error(name, 0, 0, fmt::format("has {} joints, the robot has {}", log.n_joints, n));
  if (friction.joints.size() != static_cast<std::size_t>(n)) {
    throw InputError(
        fmt::format("friction model has {} joints, the robot has {}", friction.joints.size(), n));
  }
}

FrictionEvaluation evaluate_friction(const RobotModel& model, const FrictionFile& friction,
                                     const Log& log, const EvaluateOptions& options) {
  const int n = model.dof();
  friction_steps::check_log_and_friction(model, friction, log);
  ObserverOptions oo;
  oo.gain = friction.observer_gain;
  oo.discretization = friction.discretization.value_or(Discretization::kExact);
  oo.torque_timing = friction.torque_timing.value_or(TorqueTiming::kSampled);
  // The velocities the fit used (friction.yaml's keys; older files: the logged dq everywhere).
  const ObserverVelocity ov = friction.observer_velocity.value_or(ObserverVelocity::kLogged);
  const Eigen::MatrixXd v_observer = ov != ObserverVelocity::kLogged && log.n_samples() >= 3
                                         ? observer_velocity(log, ov)
                                         : Eigen::MatrixXd();
  const Eigen::MatrixXd& dq_observer = v_observer.size() ? v_observer : log.dq;
  // A friction model from the torque sensor is scored against the motor-side observer r_F (the
  // same friction, without the rigid-body model's error); the log then needs tau_j columns.
  const ObserverRun run = friction.from_torque_sensor()
                              ? run_motor_observer(model.armature(), log, oo, dq_observer, log.tau)
                              : run_observer(model, log, oo, dq_observer, log.tau);
  const Log vel =
      friction.regressor_velocity == RegressorVelocity::kFromPositions && log.n_samples() >= 3
          ? velocity_log(log, friction.velocity_window > 0.0 ? friction.velocity_window : 0.005)
          : Log();
  const Log& vlog = vel.n_samples() ? vel : log;
  RegionOptions ro;
  ro.eps = friction.velocity_deadband;
  // The deadband above this log's own position resolution, as the fit did for its logs.
  if (vel.n_samples())
    ro.eps = ro.eps.cwiseMax(velocity_resolution(
        log, friction.velocity_window > 0.0 ? friction.velocity_window : 0.005));
  ro.lookahead = options.lookahead;
  const RegionMap regions = classify_regions(vlog, ro);

  const std::size_t N = log.n_samples();
  FrictionEvaluation ev;
  const FrictionTerms& terms = friction.terms;
  const bool temps = terms.temperature && log.has_temperature && log.temperature.cols() > 0;
  if (terms.temperature && !temps) {
    ev.notes.push_back(
        fmt::format("{}: no temperature columns: the temperature term is "
                    "evaluated at each joint's reference temperature",
                    log.path.empty() ? std::string("log") : log.path));
  }
  // The transmitted torque of the load term, as at the fit (friction_fit.hpp).
  Eigen::MatrixXd tau_l;
  if (terms.load) {
    if (friction.from_torque_sensor() && log.has_tau_j)
      tau_l = log.tau_j;
    else
      tau_l = log.tau - run.r;
  }
  ev.observed = run.r;
  ev.predicted.resize(n, static_cast<Eigen::Index>(N));
  for (int j = 0; j < n; ++j) {
    const JointFriction& jf = friction.joints[static_cast<std::size_t>(j)];
    JointFrictionParameters p;
    p.positive = finite_side(jf.params.positive);
    p.negative = finite_side(jf.params.negative);
    p.offset = jf.has_offset ? zero_if_nan(jf.params.offset) : 0.0;
    p.reference_temperature = jf.params.reference_temperature;
    const double K = friction.observer_gain[j];
    // Sign of the next slip sample's motion, for breakaway without dq_des (scan backwards).
    std::vector<double> next_dir(N, 0.0);
    double dir = 0.0;
    for (std::size_t k = N; k-- > 0;) {
      if (regions.at(j, k) == Region::kSlip)
        dir = sign_of(vlog.dq(j, static_cast<Eigen::Index>(k)));
      next_dir[k] = dir;
    }
    double hold = 0.0, y = 0.0, u_prev = 0.0;
    for (std::size_t k = 0; k < N; ++k) {
      const Eigen::Index kk = static_cast<Eigen::Index>(k);
      const Region region = regions.at(j, k);
      const double dq = vlog.dq(j, kk);
      if (region == Region::kSlip) hold = sign_of(dq);
      double s = hold;
      if (region == Region::kBreakaway)
        s = log.has_dq_des ? sign_of(log.dq_des(j, kk)) : next_dir[k];
      double u = 0.0;
      if (terms.any()) {
        FrictionInput in;
        in.region = region;
        in.dq = dq;
        in.hold_sign = s;
        in.temperature = temps ? log.temperature(j, kk) : std::numeric_limits<double>::quiet_NaN();
        in.load_torque = tau_l.size() ? tau_l(j, kk) : 0.0;
        u = friction_torque(friction.model, terms, p, jf.has_offset, in);
      } else {
        u = friction_torque(friction.model, p, jf.has_offset, region, dq, s);
      }
      if (k > 0) {
        const FilterStep fs = filter_step(K, log.t[k] - log.t[k - 1], oo.discretization);
        y = fs.a * y + fs.b0 * u_prev + fs.b1 * u;
      }
      u_prev = u;
      ev.predicted(j, kk) = y;
    }
  }
  ev.joints.resize(static_cast<std::size_t>(n));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Sums {
    double se = 0.0, sy = 0.0, sy2 = 0.0, mx = 0.0;
    std::size_t count = 0;
    void add(double e, double y) {
      se += e * e;
      sy += y;
      sy2 += y * y;
      mx = std::max(mx, std::abs(e));
      ++count;
    }
    [[nodiscard]] ResidualMetrics metrics(double nan_value) const {
      ResidualMetrics m;
      m.samples = count;
      const double c = static_cast<double>(count);
      m.rms = count > 0 ? std::sqrt(se / c) : nan_value;
      m.nrmse = count > 0 && sy2 > 0.0 ? std::sqrt(se / sy2) : nan_value;
      const double tss = count > 0 ? sy2 - sy * sy / c : 0.0;
      m.r2 = tss > 0.0 ? 1.0 - se / tss : nan_value;
      m.max_error = count > 0 ? mx : nan_value;
      return m;
    }
  };
  for (int j = 0; j < n; ++j) {
    const double warmup = options.warmup_periods / friction.observer_gain[j];
    Sums all, moving, rest;
    for (std::size_t k = 0; k < N; ++k) {
      if (log.t[k] - log.t[0] < warmup) continue;
      const Eigen::Index kk = static_cast<Eigen::Index>(k);
      const double e = ev.predicted(j, kk) - ev.observed(j, kk);
      const double y = ev.observed(j, kk);
      all.add(e, y);
      (regions.at(j, k) == Region::kSlip ? moving : rest).add(e, y);
    }
    JointMetrics& mtr = ev.joints[static_cast<std::size_t>(j)];
    mtr.all = all.metrics(nan);
    mtr.moving = moving.metrics(nan);
    mtr.rest = rest.metrics(nan);
  }
  return ev;
}

}  // namespace ident
