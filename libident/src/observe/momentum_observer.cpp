// Momentum observer and energy residual: see the header for the equations and
// docs/identification.md §1 for the derivation of the exact step.

#include "ident/observe/momentum_observer.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "ident/core/error.hpp"

namespace ident {

Eigen::VectorXd observer_gains(const ObserverOptions& options, int n) {
  const Eigen::Index size = options.gain.size();
  if (size != 1 && size != n)
    throw_size_mismatch("ObserverOptions::gain (one K, or one per joint)",
                        static_cast<std::size_t>(n), static_cast<std::size_t>(size));
  Eigen::VectorXd K = size == 1 ? Eigen::VectorXd::Constant(n, options.gain[0]) : options.gain;
  for (Eigen::Index j = 0; j < K.size(); ++j) {
    if (!std::isfinite(K[j]) || K[j] <= 0.0) {
      throw std::invalid_argument("ObserverOptions::gain: K must be finite and > 0, got " +
                                  std::to_string(K[j]));
    }
  }
  return K;
}

MomentumObserver::MomentumObserver(const RobotModel& model, const ObserverOptions& options)
    : model_(model),
      timing_(options.torque_timing),
      joints_(observer_gains(options, model.dof()), options.discretization),
      energy_(Eigen::VectorXd::Constant(
                  1, options.energy_gain > 0.0 ? options.energy_gain : joints_.gains().mean()),
              options.discretization),
      ws_(model),
      tau_(Eigen::VectorXd::Zero(model.dof())) {}

void MomentumObserver::reset() {
  joints_.reset();
  energy_.reset();
  samples_ = 0;
}

void MomentumObserver::update(double t, const VectorCRef& q, const VectorCRef& dq,
                              const VectorCRef& tau_m) {
  const int n = model_.dof();
  if (tau_m.size() != n)
    throw_size_mismatch("MomentumObserver::update: tau_m", static_cast<std::size_t>(n),
                        static_cast<std::size_t>(tau_m.size()));
  if (samples_ > 0 && !(t > t_)) {
    throw std::invalid_argument("MomentumObserver::update: time must increase, got t = " +
                                std::to_string(t) + " after " + std::to_string(t_));
  }
  compute_observer_terms(model_, ws_, q, dq);  // checks q's and dq's sizes
  const double energy = ws_.kinetic + ws_.potential;
  const bool held = timing_ == TorqueTiming::kHeld && samples_ > 0;
  // The power input at the end of the step: with a held torque, the previous sample's torque.
  const double beta_e = held ? dq.dot(tau_) : dq.dot(tau_m);

  if (samples_ == 0) {
    // tau + (C^T dq - g), grouped as in the steps (and in run_observer's blocks).
    for (int j = 0; j < n; ++j) joints_.start(j, tau_m[j] + (ws_.ct[j] - ws_.g[j]), ws_.p[j]);
    energy_.start(0, beta_e, energy);
  } else {
    const double h = t - t_;
    for (int j = 0; j < n; ++j) {
      const double known = ws_.ct[j] - ws_.g[j];
      // beta at the end of the step (with a held torque the one that acted over it), then at
      // the start of the next.
      joints_.step(j, h, (held ? tau_[j] : tau_m[j]) + known, tau_m[j] + known, ws_.p[j]);
    }
    energy_.step(0, h, beta_e, dq.dot(tau_m), energy);
  }
  tau_ = tau_m;
  t_ = t;
  ++samples_;
}

}  // namespace ident
