// fit_payload: a list of named steps (payload_fit_steps.hpp says where each lives): inputs ->
// setup (observer, friction law and weight per joint) -> per log, observer -> rest poses -> slip
// segments with restarted filters -> weighted streaming LS rows -> identifiability -> solve (robust
// optional) -> mass, com, inertia with standard errors -> consistency -> rest-pose check.
// Header: the rules and why.

#include "ident/payload/payload_fit.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

#include "ident/core/error.hpp"
#include "payload_fit_steps.hpp"

namespace ident {
namespace payload_steps {

void check_payload_inputs(const RobotModel& model, const std::vector<Log>& logs,
                          const FrictionFile& friction, const PayloadFitOptions& opt) {
  const int n = model.dof();
  if (logs.empty()) throw InputError("fit_payload: no logs given");
  for (std::size_t li = 0; li < logs.size(); ++li) {
    const Log& log = logs[li];
    const std::string name = log.path.empty() ? fmt::format("log {}", li + 1) : log.path;
    if (log.n_joints != n)
      throw_input_error(name, 0, 0,
                        fmt::format("has {} joints, the robot has {}", log.n_joints, n));
    if (log.n_samples() < 2) throw_input_error(name, 0, 0, "needs at least 2 samples");
  }
  if (static_cast<int>(friction.joints.size()) != n) {
    throw InputError(
        fmt::format("friction file: {} joints, the robot has {}", friction.joints.size(), n));
  }
  for (int j = 0; j < n; ++j) {
    const std::string& fname = friction.joints[static_cast<std::size_t>(j)].name;
    const std::string& rname = model.drives()[static_cast<std::size_t>(j)].name;
    if (fname != rname)
      throw InputError(
          fmt::format("friction file: key 'joints[{}].name': '{}' is not the robot's joint {} '{}'",
                      j, fname, j + 1, rname));
  }
  for (const TimeSegment& s : opt.exclude) {
    if (s.log >= static_cast<int>(logs.size()))
      throw InputError(fmt::format("exclude {}:{}:{}: there are only {} logs", s.log + 1, s.t0,
                                   s.t1, logs.size()));
  }
  if (!(opt.max_condition > 1.0))
    throw InputError(fmt::format("max_condition: must be > 1, got {}", opt.max_condition));
  if (!(opt.max_condition_inertia > 1.0))
    throw InputError(
        fmt::format("max_condition_inertia: must be > 1, got {}", opt.max_condition_inertia));
}

PayloadSetup payload_setup(const RobotModel& model, const FrictionFile& friction,
                           const PayloadFitOptions& opt, PayloadFitResult& res) {
  const int n = model.dof();
  const PayloadMethod method = opt.method;
  const bool dynamic = method == PayloadMethod::kDynamic;
  const bool with_inertia = dynamic && opt.inertia;
  const int m = with_inertia ? 10 : 4;
  const bool robust = opt.solver != FitMethod::kLeastSquares;
  res.method = method;
  res.solver = opt.solver;
  res.inertia = with_inertia;
  if (opt.inertia && !dynamic)
    res.notes.push_back(
        "inertia needs the dynamic method (the static one sees gravity only): not fitted");

  // Observer settings from the friction file unless overridden.
  ObserverOptions obs;
  obs.gain = opt.gain.size() > 0 ? opt.gain : friction.observer_gain;
  obs.discretization =
      opt.discretization.value_or(friction.discretization.value_or(Discretization::kExact));
  Eigen::VectorXd K;
  try {
    K = observer_gains(obs, n);
  } catch (const std::invalid_argument& e) {
    throw InputError(fmt::format("gain: {}", e.what()));
  }
  res.gain = K;
  const Eigen::VectorXd& eps = friction.velocity_deadband;
  if (eps.size() != n)
    throw InputError(fmt::format(
        "friction file: velocity_deadband has {} entries, the robot has {} joints", eps.size(), n));
  if (!(opt.min_speed >= 0.0))
    throw InputError(fmt::format("min_speed: must be >= 0 rad/s, got {}", opt.min_speed));
  const Eigen::VectorXd vmin = eps.cwiseMax(opt.min_speed);

  // Friction law and weight per joint.
  std::vector<JointLaw> law(static_cast<std::size_t>(n));
  res.joints.resize(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const JointFriction& jf = friction.joints[static_cast<std::size_t>(j)];
    JointLaw& L = law[static_cast<std::size_t>(j)];
    L.params = jf.params;
    const bool asym = friction.model == FrictionModelType::kAsymmetric;
    auto side_known = [&](const FrictionSide& s) {
      return std::isfinite(s.coulomb) && std::isfinite(s.viscous[0]) &&
             std::isfinite(s.viscous[1]) && std::isfinite(s.viscous[2]);
    };
    L.known = side_known(jf.params.positive) && (!asym || side_known(jf.params.negative)) &&
              (!jf.has_offset || std::isfinite(jf.params.offset));
    if (!L.known) {
      L.missing = "its slip friction is not identified in the friction file";
      res.notes.push_back(fmt::format("joint {}: {}; its samples are not used", j + 1, L.missing));
    }
    L.band_pos = jf.params.positive.static_friction;
    L.band_neg = asym ? jf.params.negative.static_friction : jf.params.positive.static_friction;
    double w = 1.0;
    if (opt.weights) {
      const double sigma = jf.has_fit ? jf.fit.rms : kNaN;
      if (std::isfinite(sigma) && sigma > 0.0) {
        w = 1.0 / sigma;
      } else {
        w = 1.0 / default_torque_sigma(model)[j];
        res.notes.push_back(
            fmt::format("joint {}: no fit rms in the friction file; weighted by 1 % of its rated "
                        "torque instead",
                        j + 1));
      }
    }
    res.joints[static_cast<std::size_t>(j)].weight = w;
  }
  PayloadSetup setup;
  setup.n = n;
  setup.m = m;
  setup.method = method;
  setup.dynamic = dynamic;
  setup.with_inertia = with_inertia;
  setup.robust = robust;
  setup.obs = obs;
  setup.K = K;
  setup.eps = eps;
  setup.vmin = vmin;
  setup.law = std::move(law);
  return setup;
}

namespace {

/// After the last log: a note per joint with a law but no rows; res.rows, res.stderr_inflation.
void finish_rows(const PayloadSetup& setup, const PayloadRows& acc, PayloadFitResult& res) {
  const int n = setup.n;
  const bool dynamic = setup.dynamic;
  const std::vector<JointLaw>& law = setup.law;
  const Eigen::VectorXd& vmin = setup.vmin;
  const StreamingLeastSquares& ls = acc.ls;
  const double inflation_sum = acc.inflation_sum;
  for (int j = 0; j < n; ++j) {
    if (law[static_cast<std::size_t>(j)].known &&
        res.joints[static_cast<std::size_t>(j)].rows == 0) {
      res.notes.push_back(
          fmt::format("joint {}: no slip samples{} (|dq| >= {:.3g} rad/s): it contributes no rows",
                      j + 1, dynamic ? "" : " while the arm moved slowly", vmin[j]));
    }
  }
  res.rows = ls.rows();
  res.stderr_inflation =
      res.rows > 0 ? std::sqrt(inflation_sum / static_cast<double>(res.rows)) : 1.0;
}

/// LS over the selected parameters, the robust fit from it when asked; theta NaN and covariance
/// rows NaN where a parameter has a reason; covariance and standard errors with the inflation.
void solve_payload(const PayloadSetup& setup, const PayloadFitOptions& opt, const PayloadRows& acc,
                   const std::vector<bool>& select, std::vector<std::string>& reason,
                   PayloadFitResult& res) {
  const int m = setup.m;
  const bool robust = setup.robust;
  const StreamingLeastSquares& ls = acc.ls;
  const RegressionRows& rows = acc.rows;
  res.ls = ls.solve(select, opt.rank_tolerance);
  for (int i = 0; i < m; ++i) {
    if (res.ls.dropped[static_cast<std::size_t>(i)] &&
        reason[static_cast<std::size_t>(i)].empty()) {
      reason[static_cast<std::size_t>(i)] =
          "linearly dependent on the other parameters on this data (rank-deficient regressor)";
    }
  }
  res.theta = res.ls.theta;
  Eigen::MatrixXd cov = res.ls.covariance;
  res.r2 = res.ls.r2;
  res.rank = res.ls.rank;
  res.condition = res.ls.condition;
  if (robust && res.ls.rank > 0) {
    RobustOptions ro = opt.robust;
    ro.loss = opt.solver == FitMethod::kHuber ? RobustLoss::kHuber : RobustLoss::kCauchy;
    std::vector<bool> sel = select;
    for (int i = 0; i < m; ++i)
      sel[static_cast<std::size_t>(i)] =
          sel[static_cast<std::size_t>(i)] && std::isfinite(res.ls.theta[i]);
    res.robust = fit_robust(
        rows, sel, res.ls.theta.unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; }), ro);
    res.robust_used = true;
    res.theta = res.robust.theta;
    res.r2 = res.robust.r2;
    cov = Eigen::MatrixXd::Constant(m, m, kNaN);
    for (int i = 0; i < m; ++i) {
      if (sel[static_cast<std::size_t>(i)]) {
        for (int c = 0; c < m; ++c) cov(i, c) = sel[static_cast<std::size_t>(c)] ? 0.0 : kNaN;
        cov(i, i) = res.robust.standard_error[i] * res.robust.standard_error[i];
      }
    }
    if (!res.robust.converged)
      res.notes.push_back("robust fit did not converge: " + res.robust.message);
  }
  for (int i = 0; i < m; ++i) {
    if (!reason[static_cast<std::size_t>(i)].empty()) res.theta[i] = kNaN;
  }
  for (int i = 0; i < m; ++i) {
    if (!reason[static_cast<std::size_t>(i)].empty()) {
      cov.row(i).setConstant(kNaN);
      cov.col(i).setConstant(kNaN);
    }
  }
  res.covariance = cov * (res.stderr_inflation * res.stderr_inflation);
  res.theta_stderr = res.covariance.diagonal().cwiseSqrt();
}

}  // namespace
}  // namespace payload_steps

PayloadFitResult fit_payload(const RobotModel& model, const std::vector<Log>& logs,
                             const FrictionFile& friction, const PayloadFitOptions& opt) {
  using namespace payload_steps;
  check_payload_inputs(model, logs, friction, opt);
  PayloadFitResult res;
  const PayloadSetup setup = payload_setup(model, friction, opt, res);
  PayloadRows rows(setup.n, setup.m);
  PayloadWorkspace work(model, setup.m, setup.method);
  for (std::size_t li = 0; li < logs.size(); ++li)
    accumulate_payload_log(model, logs[li], li, friction, setup, opt, work, rows, res);
  finish_rows(setup, rows, res);
  std::vector<bool> select(static_cast<std::size_t>(setup.m), true);
  std::vector<std::string> reason(static_cast<std::size_t>(setup.m));
  diagnose_identifiability(model, setup, opt, rows, res, select, reason);
  solve_payload(setup, opt, rows, select, reason, res);
  residual_rms(setup, rows, res);
  payload_values(setup, res);
  unknown_values(setup, reason, res);
  // Physical consistency.
  Eigen::Matrix3d Ic;
  const Eigen::Matrix<double, 6, 1>& iv = res.value.inertia;
  Ic << iv[0], iv[3], iv[4], iv[3], iv[1], iv[5], iv[4], iv[5], iv[2];
  res.physical = check_payload_consistency(res.value.mass, res.value.com,
                                           setup.with_inertia ? &Ic : nullptr, opt.max_com_radius);
  check_rest_poses(model, setup, opt, work, std::move(rows.rest_poses), res);
  return res;
}

PayloadFile payload_file(const RobotModel& model, const PayloadFitResult& r,
                         const PayloadFitResult* cross) {
  auto fit_info = [](const PayloadFitResult& x) {
    PayloadFitInfo f;
    f.method = x.method;
    f.samples = x.rows;
    f.rms = x.rms;
    f.solver = x.solver;
    f.condition = x.condition;
    f.rank = x.rank;
    f.r2 = x.r2;
    f.identifiable = x.identifiable;
    return f;
  };
  PayloadFile f;
  f.frame = model.tip_link();
  f.value = r.value;
  f.has_inertia = r.inertia;
  f.has_stderr = true;
  f.standard_error = r.standard_error;
  f.has_fit = true;
  f.fit = fit_info(r);
  f.not_identifiable = r.not_identifiable;
  f.has_physical = true;
  f.physical_consistent = r.physical.consistent;
  f.physical_checked = r.physical.checked;
  f.physical_violations = r.physical.violations;
  if (cross != nullptr) {
    PayloadCrossCheck c;
    c.value = cross->value;
    c.has_inertia = cross->inertia;
    c.standard_error = cross->standard_error;
    c.fit = fit_info(*cross);
    f.cross_check = c;
  }
  return f;
}

}  // namespace ident
