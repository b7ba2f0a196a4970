#pragma once
// The dynamics of a rigid payload on the tip link, linear in its parameters (docs/theory.md §9):
//
//   pi = [m, m c_x, m c_y, m c_z, I_xx, I_yy, I_zz, I_xy, I_xz, I_yz]     (10)
//
// with c the centre of mass in the tip link's frame (m) and I the inertia about the tip frame's
// ORIGIN in tip axes (kg·m²); about the centre of mass, I_c = I - m ([c]^T [c]) (see
// payload_inertia_about_com). The payload's share of every dynamic term is a matrix times pi:
//
//   g_pi(q)          = Yg(q) pi[0:4]                 gravity torque (n×4)
//   p_pi(q, dq)      = P(q, dq) pi                   generalized momentum M_pi dq (n×10)
//   (C_pi^T dq)      = Ct(q, dq) pi                  (n×10)
//
// so that the observer's identity p' = tau + C^T dq - g - u gives, for the payload's share of u,
// u_pi = d/dt(P pi) + (Yg pi_4 - Ct pi) (the acceleration-free form of docs/theory.md §9).
// Computed from the tip body's spatial velocity and the joint axes (the same recursion as
// compute_momentum_terms); no heap allocation.

#include <Eigen/Core>

#include "ident/model/dynamics.hpp"

namespace ident {

struct PayloadRegressor {
  explicit PayloadRegressor(int dof) : Yg(dof, 4), P(dof, 10), Ct(dof, 10) {}
  Eigen::MatrixXd Yg;  ///< n×4 gravity regressor, N·m per [kg, kg·m]
  Eigen::MatrixXd P;   ///< n×10 momentum regressor
  Eigen::MatrixXd Ct;  ///< n×10 C^T dq regressor
};

/// Fills `out` at (q, dq). Uses the workspace's kinematics buffers. No heap allocation.
void compute_payload_regressor(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q,
                               const VectorCRef& dq, PayloadRegressor& out);

/// Gravity regressor only (n×4) into out.Yg; cheaper. No heap allocation.
void compute_payload_gravity_regressor(const RobotModel& model, DynamicsWorkspace& ws,
                                       const VectorCRef& q, PayloadRegressor& out);

/// pi from mass (kg), centre of mass (tip frame, m) and inertia about the centre of mass (tip
/// axes).
Eigen::Matrix<double, 10, 1> payload_parameters(double mass, const Eigen::Vector3d& com,
                                                const Eigen::Matrix3d& inertia_com);
/// Inertia about the centre of mass (tip axes) from pi. @pre pi[0] > 0.
Eigen::Matrix3d payload_inertia_about_com(const Eigen::Matrix<double, 10, 1>& pi);

}  // namespace ident
