// The observers over a whole log: one loop records r and u_direct for the motor-side observer;
// the momentum observer's per-sample dynamics are evaluated in parallel (see the header).

#include "ident/observe/observer_run.hpp"

#include <algorithm>
#include <cstddef>
#include <functional>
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

/// MotorFrictionObserver::update over every sample, block by block (no per-sample dynamics to
/// share out: one loop). u_direct = beta - (p_k - p_{k-1}) / h_k, beta at the first sample.
double stream_motor(const Eigen::VectorXd& armature, const Log& log, const ObserverOptions& options,
                    const ObserverInput& input, const ObserverSink& sink, Eigen::Index block) {
  const Eigen::Index n = armature.size();
  const Eigen::Index N = static_cast<Eigen::Index>(log.n_samples());
  MotorFrictionObserver obs(armature, options);
  const Eigen::Index B = std::max<Eigen::Index>(1, std::min(N, block));
  ObserverBlock out;
  out.gain = obs.gains();
  Eigen::VectorXd prev_p(n);
  for (Eigen::Index k0 = 0; k0 < N; k0 += B) {
    const Eigen::Index nb = std::min(B, N - k0);
    out.k0 = k0;
    out.dq.resize(n, nb);
    out.tau.resize(n, nb);
    out.r.resize(n, nb);
    out.u_direct.resize(n, nb);
    out.sigma.clear();
    input(k0, nb, out.dq, out.tau);
    for (Eigen::Index i = 0; i < nb; ++i) {
      const Eigen::Index k = k0 + i;
      const std::size_t ks = static_cast<std::size_t>(k);
      obs.update(log.t[ks], out.dq.col(i), out.tau.col(i), log.tau_j.col(k));
      out.r.col(i) = obs.residual();
      if (k == 0) {
        out.u_direct.col(i) = obs.beta();
      } else {
        // beta_k - (p_k - p_{k-1}) / h_k; p_{k-1} is kept from the previous sample.
        out.u_direct.col(i) = obs.beta() - (obs.momentum() - prev_p) / (log.t[ks] - log.t[ks - 1]);
      }
      prev_p = obs.momentum();
    }
    sink(out);
  }
  return obs.max_gain_step();
}

/// MomentumObserver::update over every sample, in two phases per block of samples. The
/// per-sample dynamics (C^T dq - g, p = M dq, E = T + U_g) do not depend on the observer's state:
/// they are evaluated for the block in parallel (ident/core/parallel.hpp), each sample by the same
/// functions MomentumObserver::update calls; the first-order recursion (ObserverChannels, as in
/// MomentumObserver::update, same operations in the same order) then runs in sample order. The
/// result is bit-identical to feeding MomentumObserver sample by sample, for any thread count.
double stream_momentum_observer(const RobotModel& model, const Log& log,
                                const ObserverOptions& options, const ObserverInput& input,
                                const ObserverSink& sink, Eigen::Index block,
                                SampleRange range = {}) {
  const int n = model.dof();
  const auto n_log = static_cast<Eigen::Index>(log.n_samples());
  const Eigen::Index first = range.begin;
  const Eigen::Index N = range.end < 0 ? n_log : range.end;  // one past the last sample run
  if (first < 0 || first > N || N > n_log) {
    throw std::invalid_argument("stream_observer: samples [" + std::to_string(first) + ", " +
                                std::to_string(N) + ") outside a log of " + std::to_string(n_log));
  }
  ObserverChannels joints(observer_gains(options, n), options.discretization);
  const double k_D = options.energy_gain > 0.0 ? options.energy_gain : joints.gains().mean();
  ObserverChannels energy(Eigen::VectorXd::Constant(1, k_D), options.discretization);
  const bool held_timing = options.torque_timing == TorqueTiming::kHeld;

  const Eigen::Index B = std::max<Eigen::Index>(1, std::min(N - first, block));
  // Two blocks in flight: while the recursion runs over block b, the sink reads block b - 1 (on
  // another thread when there is one); each has its own buffers.
  ObserverBlock buf[2];
  buf[0].gain = buf[1].gain = joints.gains();
  Eigen::MatrixXd known(n, B), p(n, B);  // C^T dq - g and p = M dq per sample of the block
  Eigen::VectorXd E(B);                  // T + U_g
  Eigen::VectorXd prev_p(n), prev_tau(n);
  // The block's inputs and its per-sample dynamics (in parallel).
  auto prepare = [&](Eigen::Index k0, Eigen::Index nb, ObserverBlock& out) {
    out.k0 = k0;
    out.dq.resize(n, nb);
    out.tau.resize(n, nb);
    out.r.resize(n, nb);
    out.u_direct.resize(n, nb);
    out.sigma.resize(static_cast<std::size_t>(nb));
    input(k0, nb, out.dq, out.tau);
    const Eigen::MatrixXd& dq = out.dq;
    parallel_for(
        nb,
        [&](std::ptrdiff_t b, std::ptrdiff_t e) {
          DynamicsWorkspace ws(model);
          for (Eigen::Index i = b; i < e; ++i) {
            compute_observer_terms(model, ws, log.q.col(k0 + i), dq.col(i));
            for (int j = 0; j < n; ++j) known(j, i) = ws.ct[j] - ws.g[j];
            p.col(i) = ws.p;
            E[i] = ws.kinetic + ws.potential;
          }
        },
        64);
  };
  // The first-order recursion over the block, in sample order.
  auto recurse = [&](ObserverBlock& out) {
    const Eigen::Index k0 = out.k0, nb = out.r.cols();
    const Eigen::MatrixXd& dq = out.dq;
    const Eigen::MatrixXd& tau = out.tau;
    for (Eigen::Index i = 0; i < nb; ++i) {
      const Eigen::Index k = k0 + i;
      const std::size_t ks = static_cast<std::size_t>(k);
      const VectorCRef dq_k = dq.col(i);
      const VectorCRef tau_k = tau.col(i);
      const bool held = held_timing && k > first;
      const double beta_e = held ? dq_k.dot(prev_tau) : dq_k.dot(tau_k);
      if (k == first) {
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
          const double beta_end = (held ? prev_tau[j] : tau_k[j]) + known(j, i);
          joints.step(j, h, beta_end, tau_k[j] + known(j, i), p(j, i));
        }
        energy.step(0, h, beta_e, dq_k.dot(tau_k), E[i]);
      }
      out.r.col(i) = joints.residual();
      out.sigma[static_cast<std::size_t>(i)] = energy.residual()[0];
      if (k == first) {
        out.u_direct.col(i) = joints.beta();
      } else {
        out.u_direct.col(i) =
            joints.beta() - (joints.momentum() - prev_p) / (log.t[ks] - log.t[ks - 1]);
      }
      prev_p = joints.momentum();
      prev_tau = tau_k;
    }
  };
  int cur = 0;
  bool pending = false;  // buf[1 - cur] holds a block the sink has not had
  for (Eigen::Index k0 = first; k0 < N; k0 += B) {
    ObserverBlock& out = buf[cur];
    prepare(k0, std::min(B, N - k0), out);
    if (!pending) {
      recurse(out);
    } else {
      // The sink first (index 0): its exception wins, as it would have come first serially.
      ObserverBlock& prev = buf[1 - cur];
      parallel_for(2, [&](std::ptrdiff_t b, std::ptrdiff_t e) {
        for (std::ptrdiff_t c = b; c < e; ++c) {
          if (c == 0)
            sink(prev);
          else
            recurse(out);
        }
      });
    }
    pending = true;
    cur = 1 - cur;
  }
  if (pending) sink(buf[1 - cur]);
  return joints.max_gain_step();
}

/// The whole-log run from its stream: each block's r, u_direct and sigma copied into place.
ObserverRun collect_run(Eigen::Index n, Eigen::Index N, bool sigma, const Eigen::VectorXd& gain,
                        const std::function<double(const ObserverSink&)>& stream) {
  ObserverRun run;
  run.gain = gain;
  run.r.resize(n, N);
  run.u_direct.resize(n, N);
  if (sigma) run.sigma.resize(static_cast<std::size_t>(N));
  run.max_gain_step = stream([&](const ObserverBlock& b) {
    const Eigen::Index nb = b.r.cols();
    run.r.middleCols(b.k0, nb) = b.r;
    run.u_direct.middleCols(b.k0, nb) = b.u_direct;
    if (sigma) std::copy(b.sigma.begin(), b.sigma.end(), run.sigma.begin() + b.k0);
  });
  return run;
}

/// The input of a whole-log run: the columns of `dq` and `tau`.
ObserverInput columns_of(const Eigen::MatrixXd& dq, const Eigen::MatrixXd& tau) {
  return
      [&dq, &tau](Eigen::Index k0, Eigen::Index nb, Eigen::MatrixXd& dq_b, Eigen::MatrixXd& tau_b) {
        dq_b = dq.middleCols(k0, nb);
        tau_b = tau.middleCols(k0, nb);
      };
}

void check_observer_log(const Log& log, int n, const char* what) {
  if (log.n_joints != n)
    throw_size_mismatch(std::string(what) + ": log joints", static_cast<std::size_t>(n),
                        static_cast<std::size_t>(log.n_joints));
  const Eigen::Index N = static_cast<Eigen::Index>(log.n_samples());
  if (log.q.cols() != N || log.q.rows() != n)
    throw_size_mismatch(std::string(what) + ": samples in q", static_cast<std::size_t>(N),
                        static_cast<std::size_t>(log.q.cols()));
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
  return collect_run(n, N, true, observer_gains(options, n), [&](const ObserverSink& sink) {
    return stream_momentum_observer(model, log, options, columns_of(dq, tau), sink, kObserverBlock);
  });
}

double stream_observer(const RobotModel& model, const Log& log, const ObserverOptions& options,
                       const ObserverInput& input, const ObserverSink& sink, Eigen::Index block,
                       SampleRange range) {
  check_observer_log(log, model.dof(), "stream_observer");
  return stream_momentum_observer(model, log, options, input, sink, block, range);
}

ObserverRun run_motor_observer(const Eigen::VectorXd& armature, const Log& log,
                               const ObserverOptions& options) {
  return run_motor_observer(armature, log, options, log.dq, log.tau);
}

namespace {

/// run_motor_observer's and stream_motor_observer's checks.
void check_motor_log(const Eigen::VectorXd& armature, const Log& log) {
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
  if (log.tau_j.cols() != N || log.tau_j.rows() != n)
    throw_size_mismatch("run_motor_observer: samples in tau_j", static_cast<std::size_t>(N),
                        static_cast<std::size_t>(log.tau_j.cols()));
}

}  // namespace

ObserverRun run_motor_observer(const Eigen::VectorXd& armature, const Log& log,
                               const ObserverOptions& options, const Eigen::MatrixXd& dq,
                               const Eigen::MatrixXd& tau_m) {
  check_motor_log(armature, log);
  const int n = static_cast<int>(armature.size());
  const Eigen::Index N = static_cast<Eigen::Index>(log.n_samples());
  if (dq.cols() != N || dq.rows() != n || tau_m.cols() != N || tau_m.rows() != n) {
    throw_size_mismatch("run_motor_observer: samples in dq/tau/tau_j", static_cast<std::size_t>(N),
                        static_cast<std::size_t>(std::min(dq.cols(), tau_m.cols())));
  }
  return collect_run(n, N, false, observer_gains(options, n), [&](const ObserverSink& sink) {
    return stream_motor(armature, log, options, columns_of(dq, tau_m), sink, kObserverBlock);
  });
}

double stream_motor_observer(const Eigen::VectorXd& armature, const Log& log,
                             const ObserverOptions& options, const ObserverInput& input,
                             const ObserverSink& sink, Eigen::Index block) {
  check_motor_log(armature, log);
  return stream_motor(armature, log, options, input, sink, block);
}

}  // namespace ident
