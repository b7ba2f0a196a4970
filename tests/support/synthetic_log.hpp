#pragma once
// Synthetic logs through the model's inverse dynamics, the one generator that the tests and the
// benches share (it links ident_model and ident_io only):
//
//   tau_m(t_k) = M(q) q'' + C(q,q') q' + g(q) + u(t_k)      (docs/theory.md's sign convention)
//
// with q, q', q'' of a prescribed motion at the sample times t_k, the rigid-body part from
// compute_inverse_dynamics (armature included) and u = tau_f + tau_c whatever the caller adds:
// friction, holding torques at rest, contacts, noise. Exact at the samples (no integration).
// Callers that draw random numbers own the generator, so their fixed seeds keep their meaning.

#include <Eigen/Core>
#include <functional>
#include <random>
#include <vector>

#include "ident/io/log.hpp"
#include "ident/model/robot_model.hpp"

namespace ident::test {

/// A prescribed motion: fills q (rad), dq (rad/s), ddq (rad/s²), each sized dof, at time t (s).
using MotionFn =
    std::function<void(double t, Eigen::VectorXd& q, Eigen::VectorXd& dq, Eigen::VectorXd& ddq)>;
/// Adds u (N·m) to tau, which holds M ddq + C dq + g on entry, at time t and state (q, dq).
/// Called once per sample, in time order (so that a random generator it draws from stays in step).
using TorqueFn = std::function<void(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                                    Eigen::VectorXd& tau)>;

/// q_j(t) = q0_j + sum_i a_ij sin(w_ij t + phi_ij): per joint j any number of harmonics i.
struct SineMotion {
  std::vector<double> q0;
  std::vector<std::vector<double>> a, w, phi;
  void eval(double t, Eigen::VectorXd& q, Eigen::VectorXd& dq, Eigen::VectorXd& ddq) const;
  void operator()(double t, Eigen::VectorXd& q, Eigen::VectorXd& dq, Eigen::VectorXd& ddq) const {
    eval(t, q, dq, ddq);
  }
};

/// Rest at q: q, dq = 0, ddq = 0 at every t (the log's tau is then g(q) + u).
MotionFn at_rest(Eigen::VectorXd q);

/// t_k = k h, k = 0..n-1.
std::vector<double> regular_times(Eigen::Index n, double h);
/// t_0 = 0, t_{k+1} = t_k + h U(1 - jitter, 1 + jitter) until t >= T (one draw from rng per step,
/// also at jitter 0).
std::vector<double> jittered_times(double T, double h, double jitter, std::mt19937& rng);

/// The log at times t (n_joints, t, q, dq, tau, time-step statistics): see the file comment.
/// No u when `add_u` is empty.
Log inverse_dynamics_log(const RobotModel& model, std::vector<double> t, const MotionFn& motion,
                         const TorqueFn& add_u = {});

}  // namespace ident::test
