#pragma once
// The rigid-body inertial regressor used by the excitation criterion for `--for dynamics`
// (docs/excite.md), behind a small interface so that the identification's own regressor can
// replace it without touching the design:
//
//   tau = M(q) q'' + C(q,q') q' + g(q) = Y(q, q', q'') pi          (joint side, N·m)
//
// LinkRegressor (the stand-in here) orders pi per body i = 1..n as
//   [m, h_x, h_y, h_z, I_xx, I_yy, I_zz, I_xy, I_xz, I_yz]   (h = m c, I about the body frame's
// origin, body axes), then the n armatures. Column by column it is the Newton-Euler wrench of
// body i about its origin, in body axes, for unit parameters,
//   f = m a + alpha x h + omega x (omega x h),     n = I alpha + omega x (I omega) + h x a,
// with a = (origin acceleration - gravity) and omega, alpha the body's angular velocity and
// acceleration, mapped to the joints by the transposed point Jacobian of the origin
// (tau = J_v^T R f + J_w^T R n). J' q' comes from a central difference of the Jacobian along the
// motion (q -+ h q'); the test checks Y pi_URDF against dynamics.hpp.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "ident/model/dynamics.hpp"

namespace ident::excite {

class InertialRegressor {
 public:
  virtual ~InertialRegressor() = default;
  [[nodiscard]] virtual int columns() const = 0;
  /// Parameter names, e.g. "link3.m", "link3.I_xy", "armature2".
  [[nodiscard]] virtual std::vector<std::string> names() const = 0;
  /// The URDF's (and robot.yaml's armature) values of pi.
  [[nodiscard]] virtual Eigen::VectorXd nominal() const = 0;
  /// A typical magnitude of each parameter (its unit for scaling the columns).
  [[nodiscard]] virtual Eigen::VectorXd units() const = 0;
  /// Y (n×columns()) at one state. @pre sizes n.
  virtual void compute(const VectorCRef& q, const VectorCRef& dq, const VectorCRef& ddq,
                       Eigen::Ref<Eigen::MatrixXd> Y) = 0;
};

/// The stand-in: per-link Newton-Euler columns (above). Units: the link's URDF mass m_i (1 kg if
/// massless) for m, 0.1 m_i kg·m for h, 0.01 m_i kg·m² for I, 0.01 kg·m² for armatures.
[[nodiscard]] std::unique_ptr<InertialRegressor> make_link_regressor(const RobotModel& model);

/// The payload's joint-torque columns (10, order of ident/model/payload_regressor.hpp), from
/// that header's momentum and C^T regressors: Y_pi = P(q, q'') + dP/dt|_{q''=0} - Ct + [Yg 0]
/// (M_pi q'' + C_pi q' + g_pi, using M_pi' = C_pi + C_pi^T).
class PayloadTorqueRegressor {
 public:
  explicit PayloadTorqueRegressor(const RobotModel& model);
  ~PayloadTorqueRegressor();
  /// Y (n×10). @pre sizes n.
  void compute(const VectorCRef& q, const VectorCRef& dq, const VectorCRef& ddq,
               Eigen::Ref<Eigen::MatrixXd> Y);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ident::excite
