#pragma once
// Internal: the loop that runs an observer over a log and records r and u_direct (ObserverRun),
// shared by run_observer (momentum observer) and run_motor_observer (motor side).

#include <Eigen/Core>
#include <cstddef>

#include "ident/io/log.hpp"
#include "ident/observe/momentum_observer.hpp"

namespace ident::detail {

/// `step(k)` feeds sample k to `obs` (and may record more, e.g. the energy residual). The observer provides
/// gains(), residual(), beta(), momentum() and max_gain_step(); n joints, N = log.n_samples().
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

}  // namespace ident::detail
