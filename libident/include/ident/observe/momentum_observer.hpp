#pragma once
// The generalized-momentum observer and the energy residual (docs/theory.md §5, Lee & Song 2016 Eq.
// 16, De Luca), streaming, one sample at a time.
//
// Continuous (per joint j, K_j > 0):
//
//   r(t) = K [ integral_0^t (tau_m + C^T(q,dq) dq - g(q) - r) ds - (p(t) - p(0)) ],  p = M(q) dq
//   =>  r' = K (u - r),   u = tau_m - [M q'' + C dq + g] = tau_f + tau_c   (friction + contact)
//
// Write beta = tau_m + C^T dq - g (known at every sample), so u = beta - p'. One step from
// sample k to k+1 (h = t_{k+1} - t_k, the real step of every sample) with filter_step(K, h), the
// step every observer shares (observer_step.hpp):
//
//   kExact: r_{k+1} = a r_k + b0 beta_k + b1 beta_{k+1} - (1 - a)/h (p_{k+1} - p_k)
//
//     the exact solution of r' = K (u - r) over the step when beta and p are LINEAR between
//     samples (then u = beta - p' is linear over the step): a first-order hold of the input.
//     (Derivation in docs/identification.md §1.) Non-oscillating for every K h.
//
//   kEuler:  I_{k+1} = I_k + h (beta_{k+1} - r_k),  r_{k+1} = K (I_{k+1} - (p_{k+1} - p(0)))
//
//     Lee & Song's Eq. 16 with p(0) kept (the paper's form assumes p(0) = 0, which puts a
//     -K p(0) error on r when a log starts in motion). Stable only for K h < 2, rings for K h > 1.
//
// Both start with r(t_0) = 0 (the integral is empty and p(t_0) - p(0) = 0).
//
// Torque timing (ObserverOptions::torque_timing): kSampled takes tau_m as a sample of a
// continuous signal (a measured current), linear between samples like the rest of beta. kHeld
// takes each logged tau_m as the command applied from its sample until the next one (a
// zero-order hold: command logs, the simulator's): the step then uses tau_m,k for both ends,
// beta_k and beta_{k+1} = tau_m,k + (C^T dq - g)_{k+1}. Reading a held command as sampled shifts
// the torque by half a sample against the kinematics, which the fit sees as viscous friction
// (docs/identification.md "Time alignment").
//
// Energy residual (scalar), with the SAME sign convention as r (positive = power taken out of
// the robot by friction and contacts):
//
//   sigma(t) = k_D [ integral_0^t (dq^T tau_m - sigma) ds - (E(t) - E(0)) ],  E = T + U_g
//   =>  sigma' = k_D (dq^T u - sigma)
//
// (De Luca's sigma, as printed in De Luca's lecture (docs/theory.md §5), is this with the opposite
// sign.) Discretised like r with dq^T tau_m for beta and E for p. Direction-blind and blind at
// standstill (dq = 0).
//
// Costs per sample: g(q) (KDL) and C^T dq, p, T, U (our O(n) recursion); M(q) is not needed.
// update() performs no heap allocation. The observer over a whole recorded log (run_observer) is
// in observer_run.hpp.

#include <Eigen/Core>
#include <cstddef>

#include "ident/model/dynamics.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/filter.hpp"
#include "ident/observe/observer_step.hpp"
#include "ident/observe/torque_timing.hpp"

namespace ident {

/// How a logged drive torque relates to the torque between samples (see the header comment).
struct ObserverOptions {
  /// K per joint, 1/s: size n, or size 1 (the same K for every joint). Each > 0.
  Eigen::VectorXd gain = Eigen::VectorXd::Constant(1, 25.0);
  /// k_D of the energy residual, 1/s; <= 0 takes the mean of `gain`.
  double energy_gain = 0.0;
  Discretization discretization = Discretization::kExact;
  TorqueTiming torque_timing = TorqueTiming::kSampled;
};

/// K per joint (size n) from ObserverOptions::gain.
/// @throws std::invalid_argument when gain has a size other than 1 or n ("expected n, got m") or
///         an entry that is not finite and > 0.
[[nodiscard]] Eigen::VectorXd observer_gains(const ObserverOptions& options, int n);

/// Streaming observer: construct once, feed every sample in time order with update().
/// Holds its own DynamicsWorkspace; the RobotModel is shared (cheap copy).
class MomentumObserver {
 public:
  /// @throws std::invalid_argument for bad gains (see observer_gains).
  MomentumObserver(const RobotModel& model, const ObserverOptions& options);

  /// Forgets the past: the next update() is a first sample again (r = 0, sigma = 0, p(0) taken).
  void reset();

  /// Feeds one sample: time t (s), q (rad), dq (rad/s), drive torque tau_m (N·m), all size n.
  /// After the call residual() is r(t). No heap allocation.
  /// @pre t > the previous sample's t (std::invalid_argument otherwise); sizes n
  ///      (std::invalid_argument "expected n, got m").
  void update(double t, const VectorCRef& q, const VectorCRef& dq, const VectorCRef& tau_m);

  /// r, N·m.
  [[nodiscard]] const Eigen::VectorXd& residual() const { return joints_.residual(); }
  [[nodiscard]] double energy_residual() const { return energy_.residual()[0]; }  ///< sigma, W
  /// beta = tau_m + C^T dq - g at the last sample, N·m; with TorqueTiming::kHeld tau_m is the
  /// previous sample's (the torque that acted up to this sample).
  [[nodiscard]] const Eigen::VectorXd& beta() const { return joints_.beta(); }
  /// p = M dq at the last sample, N·m·s; initial_momentum() is p(0).
  [[nodiscard]] const Eigen::VectorXd& momentum() const { return joints_.momentum(); }
  [[nodiscard]] const Eigen::VectorXd& initial_momentum() const {
    return joints_.initial_momentum();
  }
  /// E = T + U_g at the last sample, J.
  [[nodiscard]] double energy() const { return energy_.momentum()[0]; }
  [[nodiscard]] const Eigen::VectorXd& gains() const { return joints_.gains(); }
  [[nodiscard]] double energy_gain() const { return energy_.gains()[0]; }
  [[nodiscard]] std::size_t samples() const { return samples_; }
  /// Largest K_j h seen so far (Euler is unstable beyond 2, rings beyond 1).
  [[nodiscard]] double max_gain_step() const { return joints_.max_gain_step(); }

 private:
  RobotModel model_;
  TorqueTiming timing_;
  ObserverChannels joints_;  ///< r: one channel per joint, beta = tau_m + C^T dq - g, p = M dq
  ObserverChannels energy_;  ///< sigma: one channel, beta = dq^T tau_m, p = E
  DynamicsWorkspace ws_;
  Eigen::VectorXd tau_;  ///< tau_m of the last sample (the held torque)
  double t_ = 0.0;
  std::size_t samples_ = 0;
};

}  // namespace ident
