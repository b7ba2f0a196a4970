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

const char* to_string(TorqueTiming timing) { return timing == TorqueTiming::kHeld ? "held" : "sampled"; }

Eigen::VectorXd observer_gains(const ObserverOptions& options, int n) {
  const Eigen::Index size = options.gain.size();
  if (size != 1 && size != n) throw_size_mismatch("ObserverOptions::gain (one K, or one per joint)", static_cast<std::size_t>(n), static_cast<std::size_t>(size));
  Eigen::VectorXd K = size == 1 ? Eigen::VectorXd::Constant(n, options.gain[0]) : options.gain;
  for (Eigen::Index j = 0; j < K.size(); ++j) {
    if (!std::isfinite(K[j]) || K[j] <= 0.0) {
      throw std::invalid_argument("ObserverOptions::gain: K must be finite and > 0, got " + std::to_string(K[j]));
    }
  }
  return K;
}

MomentumObserver::MomentumObserver(const RobotModel& model, const ObserverOptions& options)
    : model_(model),
      disc_(options.discretization),
      timing_(options.torque_timing),
      K_(observer_gains(options, model.dof())),
      k_d_(options.energy_gain > 0.0 ? options.energy_gain : K_.mean()),
      ws_(model),
      r_(Eigen::VectorXd::Zero(model.dof())),
      beta_(Eigen::VectorXd::Zero(model.dof())),
      beta_end_(Eigen::VectorXd::Zero(model.dof())),
      tau_(Eigen::VectorXd::Zero(model.dof())),
      p_(Eigen::VectorXd::Zero(model.dof())),
      p0_(Eigen::VectorXd::Zero(model.dof())),
      integral_(Eigen::VectorXd::Zero(model.dof())) {}

void MomentumObserver::reset() {
  r_.setZero();
  integral_.setZero();
  sigma_ = 0.0;
  integral_e_ = 0.0;
  samples_ = 0;
  max_kh_ = 0.0;
}

void MomentumObserver::update(double t, const VectorCRef& q, const VectorCRef& dq, const VectorCRef& tau_m) {
  const int n = model_.dof();
  if (tau_m.size() != n) throw_size_mismatch("MomentumObserver::update: tau_m", static_cast<std::size_t>(n), static_cast<std::size_t>(tau_m.size()));
  if (samples_ > 0 && !(t > t_)) {
    throw std::invalid_argument("MomentumObserver::update: time must increase, got t = " + std::to_string(t) +
                                " after " + std::to_string(t_));
  }
  compute_gravity(model_, ws_, q);              // checks q's size
  compute_momentum_terms(model_, ws_, q, dq);   // checks dq's size
  const double energy = ws_.kinetic + ws_.potential;
  const bool held = timing_ == TorqueTiming::kHeld && samples_ > 0;
  // The power input at the end of the step: with a held torque, the previous sample's torque.
  const double beta_e = held ? dq.dot(tau_) : dq.dot(tau_m);
  const double beta_e_next_start = dq.dot(tau_m);

  if (samples_ == 0) {
    for (int j = 0; j < n; ++j) beta_[j] = beta_end_[j] = tau_m[j] + ws_.ct[j] - ws_.g[j];
    tau_ = tau_m;
    p_ = ws_.p;
    p0_ = ws_.p;
    r_.setZero();
    integral_.setZero();
    energy_ = energy0_ = energy;
    beta_e_ = beta_e;
    sigma_ = 0.0;
    integral_e_ = 0.0;
    t_ = t;
    samples_ = 1;
    return;
  }

  const double h = t - t_;
  for (int j = 0; j < n; ++j) {
    const double known = ws_.ct[j] - ws_.g[j];
    // beta at the end of the step: with a held torque the one that acted over it.
    const double beta_end = (held ? tau_[j] : tau_m[j]) + known;
    const double p_next = ws_.p[j];
    const double kh = K_[j] * h;
    if (kh > max_kh_) max_kh_ = kh;
    if (disc_ == Discretization::kExact) {
      const FilterStep s = filter_step(K_[j], h, disc_);
      r_[j] = s.a * r_[j] + s.b0 * beta_[j] + s.b1 * beta_end - s.slope * (p_next - p_[j]);
    } else {
      integral_[j] += h * (beta_end - r_[j]);
      r_[j] = K_[j] * (integral_[j] - (p_next - p0_[j]));
    }
    beta_end_[j] = beta_end;
    beta_[j] = tau_m[j] + known;  // the next step's start
    p_[j] = p_next;
  }
  tau_ = tau_m;
  if (disc_ == Discretization::kExact) {
    const FilterStep s = filter_step(k_d_, h, disc_);
    sigma_ = s.a * sigma_ + s.b0 * beta_e_ + s.b1 * beta_e - s.slope * (energy - energy_);
  } else {
    integral_e_ += h * (beta_e - sigma_);
    sigma_ = k_d_ * (integral_e_ - (energy - energy0_));
  }
  beta_e_ = beta_e_next_start;
  energy_ = energy;
  t_ = t;
  ++samples_;
}

}  // namespace ident
