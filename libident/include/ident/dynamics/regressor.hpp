#pragma once
// The inertial-parameter regressor of a RobotModel (docs/dynamics.md §1):
//
//   tau = M(q) q'' + C(q,q') q' + g(q) = Y(q, q', q'') pi        (joint side, N·m or N)
//
// pi (size 11 n) is RobotModel::inertial_parameters()'s layout:
//   columns 10 k .. 10 k + 9  body k+1: [m, m cx, m cy, m cz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz]
//                             (first moment and inertia about the body frame's ORIGIN, body axes)
//   column  10 n + j          armature of joint j+1 (Y = q''_j on row j, zero elsewhere)
// Gravity is included (the base accelerates at -gravity), so Y has no constant term.
//
// Algorithm: the body-regressor recursion of Atkeson, An & Hollerbach (1986). A forward pass gives
// each body's angular velocity w_k, angular acceleration w'_k and origin acceleration a_k in its
// own axes; the wrench [n; f] about body k's origin that its own parameters need is A_k pi_k with
//   f = m a + ([w'] + [w]^2) (m c),    n = (m c) x a + I w' + w x (I w),
// both linear in pi_k. The 6x10 block A_k is carried back to every joint j <= k (the transform of
// a wrench to body j-1) and projected on joint j's axis: O(n^2) 6x10 block transforms per sample,
// no RNE per column. Uses only the kinematics in RobotModel::bodies() (no KDL).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ident/model/robot_model.hpp"

namespace ident {

/// Number of inertial parameters of `model`: 11 n (10 per body, one armature per joint).
[[nodiscard]] int inertial_parameter_count(const RobotModel& model);

/// Names of pi's entries, 1-based body / joint numbers: "m3", "m3 cx3", "m3 cy3", "m3 cz3",
/// "Ixx3", "Ixy3", "Ixz3", "Iyy3", "Iyz3", "Izz3", ..., "Ia1", ... (kg, kg·m, kg·m²).
[[nodiscard]] std::vector<std::string> inertial_parameter_names(const RobotModel& model);

/// Buffers of compute_regressor, sized for one model at construction (Model / Data).
class RegressorWorkspace {
 public:
  explicit RegressorWorkspace(const RobotModel& model);

  Eigen::MatrixXd Y;  ///< n x 11 n regressor, the result

  // Per-body buffers (body k = index k, body frame quantities), internal.
  struct Body {
    Eigen::Matrix3d R;         ///< body k axes in body k-1 axes
    Eigen::Vector3d p;         ///< body k origin in body k-1 frame, m
    Eigen::Vector3d z;         ///< joint axis in body k axes (unit)
    Eigen::Vector3d w, dw, a;  ///< angular velocity, acceleration, origin acceleration (- gravity)
    bool prismatic = false;
  };
  std::vector<Body> bodies;
  Eigen::Matrix<double, 6, 10> block;  ///< the wrench block being carried back

  [[nodiscard]] int dof() const { return static_cast<int>(bodies.size()); }
};

/// Y(q, dq, ddq) into ws.Y, such that ws.Y * model.inertial_parameters() == M ddq + C dq + g.
/// @pre q, dq, ddq have size model.dof() and ws was built for a model of the same kinematics
///      (std::invalid_argument, "expected N, got M"). Performs no heap allocation.
void compute_regressor(const RobotModel& model, RegressorWorkspace& ws,
                       const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& dq,
                       const Eigen::Ref<const Eigen::VectorXd>& ddq);

}  // namespace ident
