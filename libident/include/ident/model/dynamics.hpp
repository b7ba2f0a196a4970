#pragma once
// Rigid-body dynamics of a RobotModel at (q, dq), docs/theory.md §1-§3:
//
//   M(q) q'' + C(q,q') q' + g(q) = tau_m - u          (joint side, armature on M's diagonal)
//   p = M(q) q',   p' = tau_m + C^T(q,q') q' - g(q) - u  (M' = C + C^T)
//
// M, g and C q' come from Orocos KDL (ChainDynParam); the inverse dynamics M q'' + C q' + g from
// KDL's recursive Newton-Euler solver in one O(n) pass. C^T q' and p come from an exact O(n)
// recursion of our own: (C^T q')_k = (dS_k/dt) . H_k, p_k = S_k . H_k, with S_k the joint's
// spatial axis and H_k the spatial momentum of the subtree it carries (docs/theory.md). p is
// thereby independent of KDL's M, which the tests use. A finite-difference route (M' q' - C q')
// is kept for checks.
//
// Every compute_* function writes into the workspace and performs no heap allocation.
// Preconditions: q.size() == dq.size() == model.dof() (checked, std::invalid_argument).

#include <Eigen/Core>
#include <Eigen/Cholesky>
#include <memory>

#include "ident/model/robot_model.hpp"

namespace ident {

class DynamicsWorkspace {
 public:
  explicit DynamicsWorkspace(const RobotModel& model);
  ~DynamicsWorkspace();
  DynamicsWorkspace(DynamicsWorkspace&&) noexcept;
  DynamicsWorkspace& operator=(DynamicsWorkspace&&) noexcept;

  // Results (sizes fixed at construction).
  Eigen::MatrixXd M;         ///< n×n joint-space inertia, kg·m²
  Eigen::VectorXd g;         ///< gravity torque g(q), N·m
  Eigen::VectorXd c;         ///< C(q,q') q', N·m
  Eigen::VectorXd ct;        ///< C^T(q,q') q', N·m
  Eigen::VectorXd p;         ///< generalized momentum M q', N·m·s
  double kinetic = 0.0;      ///< 1/2 q'^T M q', J
  double potential = 0.0;    ///< gravity potential energy (zero at the base origin), J
  Eigen::VectorXd qdd;       ///< forward-dynamics result, rad/s²
  Eigen::VectorXd tau;       ///< inverse-dynamics result M q'' + C q' + g, N·m
  Eigen::MatrixXd jacobian;  ///< 6×n point Jacobian [linear; angular], base frame

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

using VectorCRef = Eigen::Ref<const Eigen::VectorXd>;

/// M(q) into ws.M. No heap allocation.
void compute_mass_matrix(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q);
/// g(q) into ws.g. No heap allocation.
void compute_gravity(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q);
/// C(q,dq) dq into ws.c. No heap allocation.
void compute_coriolis(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q,
                      const VectorCRef& dq);
/// Exact C^T(q,dq) dq into ws.ct, p = M dq into ws.p, kinetic and potential energy.
/// No heap allocation.
void compute_momentum_terms(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q,
                            const VectorCRef& dq);
/// compute_momentum_terms and g(q) into ws.g from the same O(n) recursion (each body's weight as
/// a spatial force, summed over the subtree; no KDL): what the momentum observer needs per sample
/// (p, C^T dq, g, energies) in one pass. compute_gravity (KDL) is its independent check.
/// No heap allocation.
void compute_observer_terms(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q,
                            const VectorCRef& dq);
/// Everything above: M, g, C dq, C^T dq, p, energies. No heap allocation.
void compute_dynamics(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q,
                      const VectorCRef& dq);
/// C^T dq by finite differences, M'(q; dq) dq - C dq (central difference of M along dq), into
/// ws.ct. For checks; ~3x the cost of compute_mass_matrix. No heap allocation.
void compute_coriolis_transpose_fd(const RobotModel& model, DynamicsWorkspace& ws,
                                   const VectorCRef& q, const VectorCRef& dq);
/// Forward dynamics q'' = M^-1 (tau - C dq - g) into ws.qdd (also fills M, g, c). No heap
/// allocation.
void compute_forward_dynamics(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q,
                              const VectorCRef& dq, const VectorCRef& tau);
/// Inverse dynamics tau = M(q) ddq + C(q,dq) dq + g(q) into ws.tau (N·m; q rad, dq rad/s, ddq
/// rad/s²): the drive torque tau_m that gives the acceleration ddq when u = 0 in docs/theory.md's
/// M q'' + C q' + g = tau_m - u, armature included (armature_j ddq_j, as on M's diagonal). One
/// recursive Newton-Euler pass (KDL ChainIdSolver_RNE), O(n); leaves M, g, c untouched.
/// Precondition: ddq.size() == model.dof() too. No heap allocation.
void compute_inverse_dynamics(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q,
                              const VectorCRef& dq, const VectorCRef& ddq);
/// 6×n Jacobian of a point fixed on body `body` (1..n; 0 = base gives zeros) into ws.jacobian:
/// rows 0-2 map dq to the point's linear velocity, rows 3-5 to the body's angular velocity,
/// both in the base frame. `point` is in the body frame, m. No heap allocation.
void compute_point_jacobian(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q,
                            int body, const Eigen::Vector3d& point);
/// Pose of body `body` (0..n) in the base frame at q. No heap allocation.
Eigen::Isometry3d body_pose(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q,
                            int body);

}  // namespace ident
