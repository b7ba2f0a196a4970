// The observers over a whole log: one loop records r and u_direct for the motor-side observer;
// the momentum observer's per-sample dynamics are evaluated in parallel (see the header).

#include "ident/observe/observer_run.hpp"

#include <algorithm>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "ident/core/error.hpp"
#include "ident/core/parallel.hpp"
#include "ident/model/dynamics.hpp"
#include "ident/observe/observer_step.hpp"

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

/// Samples per block of run_momentum_observer: the per-sample dynamics of a block are evaluated
/// in parallel, then the recursion runs over it in order while the other threads wait. Few, long
/// blocks keep that waiting (OpenMP's threads spin a while before they sleep) short against the
/// work: 65536 samples are ~10 blocks per 10 min at 1 kHz, ~7 MB of buffers for 6 joints.
constexpr Eigen::Index kObserverBlock = 65536;

/// MomentumObserver::update over every sample, in two phases per block of samples. The
/// per-sample dynamics (C^T dq - g, p = M dq, E = T + U_g) do not depend on the observer's state:
/// they are evaluated for the block in parallel (ident/core/parallel.hpp), each sample by the same
/// functions MomentumObserver::update calls; the first-order recursion (ObserverChannels, as in
/// MomentumObserver::update, same operations in the same order) then runs in sample order. The
/// result is bit-identical to feeding MomentumObserver sample by sample, for any thread count.
ObserverRun run_momentum_observer(const RobotModel& model, const Log& log,
                                  const ObserverOptions& options, const Eigen::MatrixXd& dq,
                                  const Eigen::MatrixXd& tau) {
  const int n = model.dof();
  const Eigen::Index N = static_cast<Eigen::Index>(log.n_samples());
  ObserverChannels joints(observer_gains(options, n), options.discretization);
  const double k_D = options.energy_gain > 0.0 ? options.energy_gain : joints.gains().mean();
  ObserverChannels energy(Eigen::VectorXd::Constant(1, k_D), options.discretization);
  const bool held_timing = options.torque_timing == TorqueTiming::kHeld;

  ObserverRun run;
  run.gain = joints.gains();
  run.r.resize(n, N);
  run.u_direct.resize(n, N);
  run.sigma.resize(static_cast<std::size_t>(N));
  const Eigen::Index B = std::min(N, kObserverBlock);
  Eigen::MatrixXd known(n, B), p(n, B);  // C^T dq - g and p = M dq per sample of the block
  Eigen::VectorXd E(B);                  // T + U_g
  Eigen::VectorXd prev_p(n);
  for (Eigen::Index k0 = 0; k0 < N; k0 += B) {
    const Eigen::Index nb = std::min(B, N - k0);
    parallel_for(
        nb,
        [&](std::ptrdiff_t b, std::ptrdiff_t e) {
          DynamicsWorkspace ws(model);
          for (Eigen::Index i = b; i < e; ++i) {
            const Eigen::Index k = k0 + i;
            compute_observer_terms(model, ws, log.q.col(k), dq.col(k));
            for (int j = 0; j < n; ++j) known(j, i) = ws.ct[j] - ws.g[j];
            p.col(i) = ws.p;
            E[i] = ws.kinetic + ws.potential;
          }
        },
        64);
    for (Eigen::Index i = 0; i < nb; ++i) {
      const Eigen::Index k = k0 + i;
      const std::size_t ks = static_cast<std::size_t>(k);
      const VectorCRef dq_k = dq.col(k);
      const VectorCRef tau_k = tau.col(k);
      const bool held = held_timing && k > 0;
      const double beta_e = held ? dq_k.dot(tau.col(k - 1)) : dq_k.dot(tau_k);
      if (k == 0) {
        for (int j = 0; j < n; ++j) joints.start(j, tau_k[j] + known(j, i), p(j, i));
        energy.start(0, beta_e, E[i]);
      } else {
        const double t = log.t[ks], t_prev = log.t[ks - 1];
        if (!(t > t_prev)) {
          throw std::invalid_argument("MomentumObserver::update: time must increase, got t = " +
                                      std::to_string(t) + " after " + std::to_string(t_prev));
        }
        const double h = t - t_prev;
        for (int j = 0; j < n; ++j) {
          const double beta_end = (held ? tau(j, k - 1) : tau_k[j]) + known(j, i);
          joints.step(j, h, beta_end, tau_k[j] + known(j, i), p(j, i));
        }
        energy.step(0, h, beta_e, dq_k.dot(tau_k), E[i]);
      }
      run.r.col(k) = joints.residual();
      run.sigma[ks] = energy.residual()[0];
      if (k == 0) {
        run.u_direct.col(k) = joints.beta();
      } else {
        run.u_direct.col(k) =
            joints.beta() - (joints.momentum() - prev_p) / (log.t[ks] - log.t[ks - 1]);
      }
      prev_p = joints.momentum();
    }
  }
  run.max_gain_step = joints.max_gain_step();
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
  return run_momentum_observer(model, log, options, dq, tau);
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
