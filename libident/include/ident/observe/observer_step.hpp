#pragma once
// The one observer step, shared by every observer: the momentum observer's r and energy
// residual sigma (momentum_observer.hpp) and the motor-side r_F (motor_observer.hpp). Per
// channel j with gain K_j > 0, beta known at every sample and p a momentum-like quantity:
//
//   r' = K (u - r),   u = beta - p'
//
// from sample k to k+1 (h = t_{k+1} - t_k), with the coefficients of filter_step(K, h):
//
//   kExact: r_{k+1} = a r_k + b0 beta_k + b1 beta_{k+1} - (1 - a)/h (p_{k+1} - p_k)
//   kEuler: I_{k+1} = I_k + h (beta_{k+1} - r_k),   r_{k+1} = K (I_{k+1} - (p_{k+1} - p_0))
//
// (derivation: docs/identification.md §1). beta_k is the value at the START of the step and
// beta_{k+1} the one at its END; with a held torque (TorqueTiming::kHeld) the end of a step uses
// the torque that acted over it and the start of the next step the new one, so the two differ.
// Every channel starts with r = 0 (and p_0 = its first p). No heap allocation after construction.

#include <Eigen/Core>
#include <vector>

#include "ident/observe/filter.hpp"

namespace ident {

class ObserverChannels {
 public:
  ObserverChannels() = default;
  /// One channel per entry of `gains` (K, 1/s, each > 0: the caller checks).
  ObserverChannels(const Eigen::VectorXd& gains, Discretization d)
      : disc_(d),
        K_(gains),
        r_(Eigen::VectorXd::Zero(gains.size())),
        beta_(r_),
        beta_end_(r_),
        p_(r_),
        p0_(r_),
        integral_(r_),
        cache_(static_cast<std::size_t>(gains.size())) {}

  /// Forgets the past (r = 0, the Euler integral and the largest K h); start() comes next.
  void reset() noexcept {
    r_.setZero();
    integral_.setZero();
    max_kh_ = 0.0;
  }

  /// The first sample of channel j: r = 0, beta and p as given, p_0 = p.
  void start(Eigen::Index j, double beta, double p) noexcept {
    beta_[j] = beta_end_[j] = beta;
    p_[j] = p0_[j] = p;
    r_[j] = 0.0;
    integral_[j] = 0.0;
  }

  /// Channel j over a step of h s: `beta_end` = beta_{k+1} (the end of this step), `beta_next`
  /// = the start of the next step (beta_end unless the torque is held), `p` = p_{k+1}.
  void step(Eigen::Index j, double h, double beta_end, double beta_next, double p) noexcept {
    const double kh = K_[j] * h;
    if (kh > max_kh_) max_kh_ = kh;
    if (disc_ == Discretization::kExact) {
      const FilterStep& s = cache_[static_cast<std::size_t>(j)](K_[j], h, disc_);
      r_[j] = s.apply(r_[j], beta_[j], beta_end) - s.slope * (p - p_[j]);
    } else {
      integral_[j] += h * (beta_end - r_[j]);
      r_[j] = K_[j] * (integral_[j] - (p - p0_[j]));
    }
    beta_end_[j] = beta_end;
    beta_[j] = beta_next;
    p_[j] = p;
  }

  /// r, per channel.
  [[nodiscard]] const Eigen::VectorXd& residual() const { return r_; }
  /// beta at the end of the last step.
  [[nodiscard]] const Eigen::VectorXd& beta() const { return beta_end_; }
  /// p at the last sample; initial_momentum() is p_0.
  [[nodiscard]] const Eigen::VectorXd& momentum() const { return p_; }
  [[nodiscard]] const Eigen::VectorXd& initial_momentum() const { return p0_; }
  [[nodiscard]] const Eigen::VectorXd& gains() const { return K_; }
  [[nodiscard]] Discretization discretization() const { return disc_; }
  /// Largest K_j h since the last reset (Euler is unstable beyond 2, rings beyond 1).
  [[nodiscard]] double max_gain_step() const { return max_kh_; }

 private:
  Discretization disc_ = Discretization::kExact;
  Eigen::VectorXd K_, r_, beta_, beta_end_, p_, p0_, integral_;
  std::vector<FilterStepCache> cache_;  // per channel: the last step's coefficients
  double max_kh_ = 0.0;
};

}  // namespace ident
