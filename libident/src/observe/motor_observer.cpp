// Motor-side friction observer: the momentum observer's step with beta = tau_m - tau_J and
// p = B dq (see the header). No rigid-body model.

#include "ident/observe/motor_observer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "ident/core/error.hpp"

namespace ident {

MotorFrictionObserver::MotorFrictionObserver(const Eigen::VectorXd& armature, const ObserverOptions& options)
    : disc_(options.discretization), timing_(options.torque_timing), B_(armature), K_(observer_gains(options, static_cast<int>(armature.size()))) {
  for (Eigen::Index j = 0; j < B_.size(); ++j) {
    if (!std::isfinite(B_[j]) || B_[j] < 0.0) {
      throw std::invalid_argument("MotorFrictionObserver: armature must be finite and >= 0, got " + std::to_string(B_[j]));
    }
  }
  const Eigen::Index n = B_.size();
  r_ = beta_ = beta_end_ = tau_ = p_ = p0_ = integral_ = Eigen::VectorXd::Zero(n);
}

void MotorFrictionObserver::reset() {
  r_.setZero();
  integral_.setZero();
  samples_ = 0;
  max_kh_ = 0.0;
}

void MotorFrictionObserver::update(double t, const VectorCRef& dq, const VectorCRef& tau_m, const VectorCRef& tau_j) {
  const auto n = static_cast<std::size_t>(B_.size());
  if (static_cast<std::size_t>(dq.size()) != n) throw_size_mismatch("MotorFrictionObserver::update: dq", n, static_cast<std::size_t>(dq.size()));
  if (static_cast<std::size_t>(tau_m.size()) != n) throw_size_mismatch("MotorFrictionObserver::update: tau_m", n, static_cast<std::size_t>(tau_m.size()));
  if (static_cast<std::size_t>(tau_j.size()) != n) throw_size_mismatch("MotorFrictionObserver::update: tau_j", n, static_cast<std::size_t>(tau_j.size()));
  if (samples_ > 0 && !(t > t_)) {
    throw std::invalid_argument("MotorFrictionObserver::update: time must increase, got t = " + std::to_string(t) + " after " + std::to_string(t_));
  }
  const Eigen::Index m = B_.size();
  if (samples_ == 0) {
    for (Eigen::Index j = 0; j < m; ++j) {
      beta_[j] = beta_end_[j] = tau_m[j] - tau_j[j];
      p_[j] = p0_[j] = B_[j] * dq[j];
    }
    tau_ = tau_m;
    r_.setZero();
    integral_.setZero();
    t_ = t;
    samples_ = 1;
    return;
  }
  const double h = t - t_;
  const bool held = timing_ == TorqueTiming::kHeld;
  for (Eigen::Index j = 0; j < m; ++j) {
    // beta at the end of the step (a held command: the one that acted over it).
    const double beta_next = (held ? tau_[j] : tau_m[j]) - tau_j[j];
    const double p_next = B_[j] * dq[j];
    const double kh = K_[j] * h;
    if (kh > max_kh_) max_kh_ = kh;
    if (disc_ == Discretization::kExact) {
      const FilterStep s = filter_step(K_[j], h, disc_);
      r_[j] = s.a * r_[j] + s.b0 * beta_[j] + s.b1 * beta_next - s.slope * (p_next - p_[j]);
    } else {
      integral_[j] += h * (beta_next - r_[j]);
      r_[j] = K_[j] * (integral_[j] - (p_next - p0_[j]));
    }
    beta_end_[j] = beta_next;
    beta_[j] = tau_m[j] - tau_j[j];  // the next step's start
    p_[j] = p_next;
  }
  tau_ = tau_m;
  t_ = t;
  ++samples_;
}

}  // namespace ident
