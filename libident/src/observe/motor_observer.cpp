// Motor-side friction observer: the momentum observer's step with beta = tau_m - tau_J and
// p = B dq (see the header). No rigid-body model.

#include "ident/observe/motor_observer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "ident/core/error.hpp"

namespace ident {

MotorFrictionObserver::MotorFrictionObserver(const Eigen::VectorXd& armature,
                                             const ObserverOptions& options)
    : timing_(options.torque_timing),
      B_(armature),
      channels_(observer_gains(options, static_cast<int>(armature.size())),
                options.discretization) {
  for (Eigen::Index j = 0; j < B_.size(); ++j) {
    if (!std::isfinite(B_[j]) || B_[j] < 0.0) {
      throw std::invalid_argument("MotorFrictionObserver: armature must be finite and >= 0, got " +
                                  std::to_string(B_[j]));
    }
  }
  tau_ = Eigen::VectorXd::Zero(B_.size());
}

void MotorFrictionObserver::reset() {
  channels_.reset();
  samples_ = 0;
}

void MotorFrictionObserver::update(double t, const VectorCRef& dq, const VectorCRef& tau_m,
                                   const VectorCRef& tau_j) {
  const auto n = static_cast<std::size_t>(B_.size());
  if (static_cast<std::size_t>(dq.size()) != n)
    throw_size_mismatch("MotorFrictionObserver::update: dq", n,
                        static_cast<std::size_t>(dq.size()));
  if (static_cast<std::size_t>(tau_m.size()) != n)
    throw_size_mismatch("MotorFrictionObserver::update: tau_m", n,
                        static_cast<std::size_t>(tau_m.size()));
  if (static_cast<std::size_t>(tau_j.size()) != n)
    throw_size_mismatch("MotorFrictionObserver::update: tau_j", n,
                        static_cast<std::size_t>(tau_j.size()));
  if (samples_ > 0 && !(t > t_)) {
    throw std::invalid_argument("MotorFrictionObserver::update: time must increase, got t = " +
                                std::to_string(t) + " after " + std::to_string(t_));
  }
  const Eigen::Index m = B_.size();
  if (samples_ == 0) {
    for (Eigen::Index j = 0; j < m; ++j) channels_.start(j, tau_m[j] - tau_j[j], B_[j] * dq[j]);
  } else {
    const double h = t - t_;
    const bool held = timing_ == TorqueTiming::kHeld;
    for (Eigen::Index j = 0; j < m; ++j) {
      // beta at the end of the step (a held command: the one that acted over it), then at the
      // start of the next.
      const double beta_next = tau_m[j] - tau_j[j];
      channels_.step(j, h, (held ? tau_[j] : tau_m[j]) - tau_j[j], beta_next, B_[j] * dq[j]);
    }
  }
  tau_ = tau_m;
  t_ = t;
  ++samples_;
}

}  // namespace ident
