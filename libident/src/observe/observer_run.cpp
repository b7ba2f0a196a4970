// The observers over a whole log: one loop records r and u_direct for both (see the header).

#include "ident/observe/observer_run.hpp"

#include <algorithm>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "ident/core/error.hpp"

namespace ident {
namespace {

/// `step(k)` feeds sample k to `obs` (and may record more, e.g. the energy residual). The observer
/// provides gains(), residual(), beta(), momentum() and max_gain_step(); n joints, N =
/// log.n_samples().
template <typename Observer, typename Step>
ObserverRun record_observer_run(Observer& obs, const Log& log, Eigen::Index n, Step&& step) {
  const Eigen::Index N = static_cast<Eigen::Index>(log.n_samples());
  ObserverRun run;
  run.gain = obs.gains();
  run.r.resize(n, N);
  run.u_direct.resize(n, N);
  Eigen::VectorXd prev_p(n);
  for (Eigen::Index k = 0; k < N; ++k) {
    const std::size_t ks = static_cast<std::size_t>(k);
    step(k);
    run.r.col(k) = obs.residual();
    if (k == 0) {
      run.u_direct.col(k) = obs.beta();
    } else {
      // beta_k - (p_k - p_{k-1}) / h_k; p_{k-1} is kept from the previous sample.
      run.u_direct.col(k) = obs.beta() - (obs.momentum() - prev_p) / (log.t[ks] - log.t[ks - 1]);
    }
    prev_p = obs.momentum();
  }
  run.max_gain_step = obs.max_gain_step();
  return run;
}

}  // namespace

ObserverRun run_observer(const RobotModel& model, const Log& log, const ObserverOptions& options) {
  return run_observer(model, log, options, log.dq, log.tau);
}

ObserverRun run_observer(const RobotModel& model, const Log& log, const ObserverOptions& options,
                         const Eigen::MatrixXd& dq, const Eigen::MatrixXd& tau) {
  const int n = model.dof();
  if (log.n_joints != n)
    throw_size_mismatch("run_observer: log joints", static_cast<std::size_t>(n),
                        static_cast<std::size_t>(log.n_joints));
  const Eigen::Index N = static_cast<Eigen::Index>(log.n_samples());
  if (log.q.cols() != N || dq.cols() != N || dq.rows() != n || tau.cols() != N || tau.rows() != n) {
    throw_size_mismatch("run_observer: samples in q/dq/tau", static_cast<std::size_t>(N),
                        static_cast<std::size_t>(std::min({log.q.cols(), dq.cols(), tau.cols()})));
  }
  MomentumObserver obs(model, options);
  std::vector<double> sigma(static_cast<std::size_t>(N));
  ObserverRun run = record_observer_run(obs, log, n, [&](Eigen::Index k) {
    const std::size_t ks = static_cast<std::size_t>(k);
    obs.update(log.t[ks], log.q.col(k), dq.col(k), tau.col(k));
    sigma[ks] = obs.energy_residual();
  });
  run.sigma = std::move(sigma);
  return run;
}

ObserverRun run_motor_observer(const Eigen::VectorXd& armature, const Log& log,
                               const ObserverOptions& options) {
  return run_motor_observer(armature, log, options, log.dq, log.tau);
}

ObserverRun run_motor_observer(const Eigen::VectorXd& armature, const Log& log,
                               const ObserverOptions& options, const Eigen::MatrixXd& dq,
                               const Eigen::MatrixXd& tau_m) {
  const int n = static_cast<int>(armature.size());
  const std::string name = log.path.empty() ? std::string("log (in memory)") : log.path;
  if (!log.has_tau_j) {
    throw_input_error(name, 0, 0,
                      "has no joint torque columns tau_j1..tau_j" + std::to_string(log.n_joints) +
                          ": the torque-sensor source needs them (or use the sensorless source)");
  }
  if (log.n_joints != n)
    throw_size_mismatch("run_motor_observer: log joints", static_cast<std::size_t>(n),
                        static_cast<std::size_t>(log.n_joints));
  const Eigen::Index N = static_cast<Eigen::Index>(log.n_samples());
  if (dq.cols() != N || dq.rows() != n || tau_m.cols() != N || tau_m.rows() != n ||
      log.tau_j.cols() != N) {
    throw_size_mismatch(
        "run_motor_observer: samples in dq/tau/tau_j", static_cast<std::size_t>(N),
        static_cast<std::size_t>(std::min({dq.cols(), tau_m.cols(), log.tau_j.cols()})));
  }
  MotorFrictionObserver obs(armature, options);
  return record_observer_run(obs, log, n, [&](Eigen::Index k) {
    obs.update(log.t[static_cast<std::size_t>(k)], dq.col(k), tau_m.col(k), log.tau_j.col(k));
  });
}

}  // namespace ident
