// Inertial regressors of the excitation criterion (inertial_regressor.hpp).

#include "ident/excite/inertial_regressor.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>

#include "ident/model/payload_regressor.hpp"

namespace ident::excite {

namespace {

// Step of the Jacobian's central difference along the motion, s: the error is O(h^2 |q'|^2)
// against an O(1e-16 / h) rounding error.
constexpr double kTimeStep = 1e-5;

class LinkRegressor final : public InertialRegressor {
 public:
  explicit LinkRegressor(const RobotModel& model)
      : model_(model),
        ws_(model),
        n_(model.dof()),
        qp_(n_),
        qm_(n_),
        Jv_(3, n_),
        Jw_(3, n_),
        dJv_(3, n_),
        dJw_(3, n_) {}

  int columns() const override { return 11 * n_; }

  std::vector<std::string> names() const override {
    static const char* kNames[10] = {"m",    "h_x",  "h_y",  "h_z",  "I_xx",
                                     "I_yy", "I_zz", "I_xy", "I_xz", "I_yz"};
    std::vector<std::string> out;
    for (int i = 1; i <= n_; ++i)
      for (const char* s : kNames) out.push_back(fmt::format("link{}.{}", i, s));
    for (int j = 1; j <= n_; ++j) out.push_back(fmt::format("armature{}", j));
    return out;
  }

  Eigen::VectorXd nominal() const override {
    Eigen::VectorXd pi(columns());
    for (int i = 0; i < n_; ++i) {
      const BodyInfo& b = model_.bodies()[static_cast<std::size_t>(i)];
      const Eigen::Vector3d h = b.mass * b.com;
      const Eigen::Matrix3d cx = (Eigen::Matrix3d() << 0, -b.com.z(), b.com.y(), b.com.z(), 0,
                                  -b.com.x(), -b.com.y(), b.com.x(), 0)
                                     .finished();
      const Eigen::Matrix3d I = b.inertia_com + b.mass * cx.transpose() * cx;
      pi.segment<10>(10 * i) << b.mass, h.x(), h.y(), h.z(), I(0, 0), I(1, 1), I(2, 2), I(0, 1),
          I(0, 2), I(1, 2);
    }
    pi.tail(n_) = model_.armature();
    return pi;
  }

  Eigen::VectorXd units() const override {
    Eigen::VectorXd u(columns());
    for (int i = 0; i < n_; ++i) {
      const double m = model_.bodies()[static_cast<std::size_t>(i)].mass;
      const double mu = m > 0.0 ? m : 1.0;
      u.segment<10>(10 * i) << mu, 0.1 * mu, 0.1 * mu, 0.1 * mu, 0.01 * mu, 0.01 * mu, 0.01 * mu,
          0.01 * mu, 0.01 * mu, 0.01 * mu;
    }
    u.tail(n_).setConstant(0.01);
    return u;
  }

  void compute(const VectorCRef& q, const VectorCRef& dq, const VectorCRef& ddq,
               Eigen::Ref<Eigen::MatrixXd> Y) override {
    Y.setZero();
    qp_ = q + kTimeStep * dq;
    qm_ = q - kTimeStep * dq;
    const Eigen::Vector3d gravity = model_.gravity();
    for (int i = 1; i <= n_; ++i) {
      compute_point_jacobian(model_, ws_, qp_, i, Eigen::Vector3d::Zero());
      dJv_ = ws_.jacobian.topRows<3>();
      dJw_ = ws_.jacobian.bottomRows<3>();
      compute_point_jacobian(model_, ws_, qm_, i, Eigen::Vector3d::Zero());
      dJv_ = (dJv_ - ws_.jacobian.topRows<3>()) / (2.0 * kTimeStep);
      dJw_ = (dJw_ - ws_.jacobian.bottomRows<3>()) / (2.0 * kTimeStep);
      compute_point_jacobian(model_, ws_, q, i, Eigen::Vector3d::Zero());
      Jv_ = ws_.jacobian.topRows<3>();
      Jw_ = ws_.jacobian.bottomRows<3>();
      const Eigen::Matrix3d R = body_pose(model_, ws_, q, i).linear();
      const Eigen::Vector3d w = R.transpose() * (Jw_ * dq);
      const Eigen::Vector3d al = R.transpose() * (Jw_ * ddq + dJw_ * dq);
      const Eigen::Vector3d a = R.transpose() * (Jv_ * ddq + dJv_ * dq - gravity);
      // Wrench columns [f; n] (body axes) for the 10 unit parameters.
      Eigen::Matrix<double, 6, 10> W = Eigen::Matrix<double, 6, 10>::Zero();
      W.block<3, 1>(0, 0) = a;
      for (int c = 0; c < 3; ++c) {
        const Eigen::Vector3d e = Eigen::Vector3d::Unit(c);
        W.block<3, 1>(0, 1 + c) = al.cross(e) + w.cross(w.cross(e));
        W.block<3, 1>(3, 1 + c) = e.cross(a);
      }
      const int idx[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
      for (int c = 0; c < 6; ++c) {
        Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
        E(idx[c][0], idx[c][1]) = E(idx[c][1], idx[c][0]) = 1.0;
        W.block<3, 1>(3, 4 + c) = E * al + w.cross(E * w);
      }
      Y.middleCols(10 * (i - 1), 10) =
          Jv_.transpose() * (R * W.topRows<3>()) + Jw_.transpose() * (R * W.bottomRows<3>());
    }
    for (int j = 0; j < n_; ++j) Y(j, 10 * n_ + j) = ddq[j];
  }

 private:
  RobotModel model_;
  DynamicsWorkspace ws_;
  int n_;
  Eigen::VectorXd qp_, qm_;
  Eigen::MatrixXd Jv_, Jw_, dJv_, dJw_;
};

}  // namespace

std::unique_ptr<InertialRegressor> make_link_regressor(const RobotModel& model) {
  return std::make_unique<LinkRegressor>(model);
}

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
