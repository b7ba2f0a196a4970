#pragma once
// The payload's joint-torque columns used by the excitation criterion for `--for payload`
// (docs/excite.md). The rigid-body columns (`--for dynamics`) are the identification's own
// regressor, ident/dynamics/regressor.hpp.

#include <Eigen/Core>
#include <memory>

#include "ident/model/dynamics.hpp"

namespace ident::excite {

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
