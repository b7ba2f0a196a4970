#pragma once
// The motor-side friction observer for robots with joint torque sensors (docs/theory.md §11),
// streaming.
//
// With the joint torque tau_J measured after the gear, the drive side (reflected to the joint,
// rigid transmission) obeys
//
//   B q'' = tau_m - tau_J - tau_f            (B = the joint-side armature of robot.yaml)
//
// and, per joint j with K_j > 0,
//
//   r_F(t) = K [ integral_0^t (tau_m - tau_J - r_F) ds - B (dq(t) - dq(0)) ]
//   =>  r_F' = K (tau_f - r_F),   r_F(s) / tau_f(s) = K / (s + K)
//
// estimates the drive friction tau_f (positive in the direction of motion, the project's sign
// convention) with no rigid-body model at all: no URDF mass, no gravity, no Coriolis term.
// The momentum of the rotor should be B q'_m / rho with the MOTOR velocity; logs carry no motor
// positions, so the joint-side velocity dq stands in for q'_m / rho (rigid gear: the gear's
// torsion, a few mrad in a strain-wave gear, is neglected).
//
// Discretised exactly like MomentumObserver, by the same step (observer_step.hpp), with
// beta = tau_m - tau_J and p = B dq:
//
//   kExact: r_{k+1} = a r_k + b0 beta_k + b1 beta_{k+1} - (1 - a)/h B (dq_{k+1} - dq_k)
//   kEuler: I_{k+1} = I_k + h (beta_{k+1} - r_k),  r_{k+1} = K (I_{k+1} - B (dq_{k+1} - dq_0))
//
// Starts with r_F(t_0) = 0. update() performs no heap allocation. The observer over a whole
// recorded log (run_motor_observer) is in observer_run.hpp.

#include <Eigen/Core>
#include <cstddef>

#include "ident/model/dynamics.hpp"
#include "ident/observe/filter.hpp"
#include "ident/observe/momentum_observer.hpp"
#include "ident/observe/observer_step.hpp"

namespace ident {

class MotorFrictionObserver {
 public:
  /// `armature`: B per joint, kg·m² (joint side, >= 0; size n). Gains as ObserverOptions::gain.
  /// @throws std::invalid_argument for a negative or non-finite armature or bad gains.
  MotorFrictionObserver(const Eigen::VectorXd& armature, const ObserverOptions& options);

  /// Forgets the past: the next update() is a first sample again (r_F = 0).
  void reset();

  /// Feeds one sample: time t (s), dq (rad/s), drive torque tau_m and joint torque tau_J (N·m),
  /// all size n. After the call residual() is r_F(t). No heap allocation.
  /// @pre t > the previous sample's t; sizes n (std::invalid_argument "expected n, got m").
  void update(double t, const VectorCRef& dq, const VectorCRef& tau_m, const VectorCRef& tau_j);

  /// r_F, N·m.
  [[nodiscard]] const Eigen::VectorXd& residual() const { return channels_.residual(); }
  /// tau_m - tau_J at the last sample (the held tau_m with TorqueTiming::kHeld), N·m.
  [[nodiscard]] const Eigen::VectorXd& beta() const { return channels_.beta(); }
  /// B dq at the last sample, N·m·s.
  [[nodiscard]] const Eigen::VectorXd& momentum() const { return channels_.momentum(); }
  [[nodiscard]] const Eigen::VectorXd& gains() const { return channels_.gains(); }
  [[nodiscard]] std::size_t samples() const { return samples_; }
  [[nodiscard]] double max_gain_step() const { return channels_.max_gain_step(); }

 private:
  TorqueTiming timing_;
  Eigen::VectorXd B_;
  ObserverChannels channels_;  ///< one per joint: beta = tau_m - tau_J, p = B dq
  Eigen::VectorXd tau_;        ///< tau_m of the last sample (the held torque)
  double t_ = 0.0;
  std::size_t samples_ = 0;
};

}  // namespace ident
