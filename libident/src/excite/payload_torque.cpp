// The payload torque columns of the excitation criterion (payload_torque.hpp).

#include "ident/excite/payload_torque.hpp"

#include "ident/model/payload_regressor.hpp"

namespace ident::excite {

namespace {

// Step of the momentum regressor's central difference along the motion (dP/dt), s: the error
// is O(h^2 |q'|^2) against an O(1e-16 / h) rounding error.
constexpr double kTimeStep = 1e-5;

}  // namespace

struct PayloadTorqueRegressor::Impl {
  explicit Impl(const RobotModel& m)
      : model(m), ws(m), reg(m.dof()), qp(m.dof()), qm(m.dof()), Pp(m.dof(), 10) {}
  RobotModel model;
  DynamicsWorkspace ws;
  PayloadRegressor reg;
  Eigen::VectorXd qp, qm;
  Eigen::MatrixXd Pp;
};

PayloadTorqueRegressor::PayloadTorqueRegressor(const RobotModel& model)
    : impl_(std::make_unique<Impl>(model)) {}
PayloadTorqueRegressor::~PayloadTorqueRegressor() = default;

void PayloadTorqueRegressor::compute(const VectorCRef& q, const VectorCRef& dq,
                                     const VectorCRef& ddq, Eigen::Ref<Eigen::MatrixXd> Y) {
  Impl& s = *impl_;
  s.qp = q + kTimeStep * dq;
  s.qm = q - kTimeStep * dq;
  compute_payload_regressor(s.model, s.ws, s.qp, dq, s.reg);
  s.Pp = s.reg.P;
  compute_payload_regressor(s.model, s.ws, s.qm, dq, s.reg);
  Y = (s.Pp - s.reg.P) / (2.0 * kTimeStep);
  compute_payload_regressor(s.model, s.ws, q, ddq, s.reg);  // P(q, q'') = M_pi q''
  Y += s.reg.P;
  compute_payload_regressor(s.model, s.ws, q, dq, s.reg);
  Y -= s.reg.Ct;
  Y.leftCols<4>() += s.reg.Yg;
}

}  // namespace ident::excite
