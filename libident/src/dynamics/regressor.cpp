// Inertial-parameter regressor: the body-regressor recursion (Atkeson, An & Hollerbach 1986).
// Frames and formulas: ident/dynamics/regressor.hpp and docs/dynamics.md §1.

#include "ident/dynamics/regressor.hpp"

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "ident/core/error.hpp"

namespace ident {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

/// L(w) with L(w) [Ixx, Ixy, Ixz, Iyy, Iyz, Izz]^T = I w.
Eigen::Matrix<double, 3, 6> inertia_map(const Eigen::Vector3d& w) {
  Eigen::Matrix<double, 3, 6> l;
  l << w.x(), w.y(), w.z(), 0.0, 0.0, 0.0, 0.0, w.x(), 0.0, w.y(), w.z(), 0.0, 0.0, 0.0, w.x(), 0.0,
      w.y(), w.z();
  return l;
}

}  // namespace

int inertial_parameter_count(const RobotModel& model) { return 11 * model.dof(); }

std::vector<std::string> inertial_parameter_names(const RobotModel& model) {
  std::vector<std::string> out;
  const int n = model.dof();
  for (int k = 1; k <= n; ++k) {
    out.push_back(fmt::format("m{}", k));
    for (const char* c : {"cx", "cy", "cz"}) out.push_back(fmt::format("m{} {}{}", k, c, k));
    for (const char* c : {"Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz"})
      out.push_back(fmt::format("{}{}", c, k));
  }
  for (int k = 1; k <= n; ++k) out.push_back(fmt::format("Ia{}", k));
  return out;
}

RegressorWorkspace::RegressorWorkspace(const RobotModel& model)
    : Y(Eigen::MatrixXd::Zero(model.dof(), 11 * model.dof())),
      bodies(static_cast<std::size_t>(model.dof())),
      block(Eigen::Matrix<double, 6, 10>::Zero()) {
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    const BodyInfo& b = model.bodies()[k];
    Body& w = bodies[k];
    w.prismatic = b.type == JointType::kPrismatic;
    // The URDF axis in the joint frame; the body frame is the joint frame moved along / about it,
    // so it is also the axis in body axes.
    w.z = (b.parent_to_joint.linear().transpose() * b.axis_in_parent).normalized();
    w.R = b.parent_to_joint.linear();
    w.p = b.parent_to_joint.translation();
    w.w.setZero();
    w.dw.setZero();
    w.a.setZero();
  }
}

void compute_regressor(const RobotModel& model, RegressorWorkspace& ws,
                       const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& dq,
                       const Eigen::Ref<const Eigen::VectorXd>& ddq) {
  const int n = model.dof();
  const auto un = static_cast<std::size_t>(n);
  if (ws.dof() != n)
    throw_size_mismatch("compute_regressor: workspace dof", un, static_cast<std::size_t>(ws.dof()));
  if (q.size() != n)
    throw_size_mismatch("compute_regressor: q", un, static_cast<std::size_t>(q.size()));
  if (dq.size() != n)
    throw_size_mismatch("compute_regressor: dq", un, static_cast<std::size_t>(dq.size()));
  if (ddq.size() != n)
    throw_size_mismatch("compute_regressor: ddq", un, static_cast<std::size_t>(ddq.size()));

  // Forward pass: kinematics of every body in its own axes.
  Eigen::Vector3d w_p = Eigen::Vector3d::Zero();
  Eigen::Vector3d dw_p = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_p = -model.gravity();
  for (int k = 0; k < n; ++k) {
    const BodyInfo& info = model.bodies()[static_cast<std::size_t>(k)];
    RegressorWorkspace::Body& b = ws.bodies[static_cast<std::size_t>(k)];
    const Eigen::Matrix3d& r0 = info.parent_to_joint.linear();
    if (b.prismatic) {
      b.R = r0;
      b.p = info.parent_to_joint.translation() + r0 * (q[k] * b.z);
    } else {
      b.R = r0 * Eigen::AngleAxisd(q[k], b.z).toRotationMatrix();
      b.p = info.parent_to_joint.translation();
    }
    const Eigen::Vector3d a_origin = a_p + dw_p.cross(b.p) + w_p.cross(w_p.cross(b.p));
    const Eigen::Vector3d w_in = b.R.transpose() * w_p;
    if (b.prismatic) {
      b.w = w_in;
      b.dw = b.R.transpose() * dw_p;
      b.a = b.R.transpose() * a_origin + 2.0 * b.w.cross(b.z * dq[k]) + b.z * ddq[k];
    } else {
      b.w = w_in + b.z * dq[k];
      b.dw = b.R.transpose() * dw_p + b.z * ddq[k] + w_in.cross(b.z * dq[k]);
      b.a = b.R.transpose() * a_origin;
    }
    w_p = b.w;
    dw_p = b.dw;
    a_p = b.a;
  }

  // Backward: body k's own wrench block, carried to every joint j <= k. Rows [n; f].
  ws.Y.setZero();
  for (int k = 0; k < n; ++k) {
    const RegressorWorkspace::Body& b = ws.bodies[static_cast<std::size_t>(k)];
    auto& A = ws.block;
    A.setZero();
    const Eigen::Matrix3d sw = skew(b.w);
    A.block<3, 1>(3, 0) = b.a;                                        // f: m a
    A.block<3, 3>(3, 1) = skew(b.dw) + sw * sw;                       // f: (w' x + w x w x) m c
    A.block<3, 3>(0, 1) = -skew(b.a);                                 // n: (m c) x a
    A.block<3, 6>(0, 4) = inertia_map(b.dw) + sw * inertia_map(b.w);  // n: I w' + w x I w
    for (int j = k; j >= 0; --j) {
      const RegressorWorkspace::Body& bj = ws.bodies[static_cast<std::size_t>(j)];
      if (bj.prismatic) {
        ws.Y.block<1, 10>(j, 10 * k).noalias() = bj.z.transpose() * A.bottomRows<3>();
      } else {
        ws.Y.block<1, 10>(j, 10 * k).noalias() = bj.z.transpose() * A.topRows<3>();
      }
      if (j == 0) break;
      // To body j-1: f' = R f, n' = R n + p x f'.
      A.bottomRows<3>() = (bj.R * A.bottomRows<3>()).eval();
      A.topRows<3>() = (bj.R * A.topRows<3>()).eval();
      A.topRows<3>().noalias() += skew(bj.p) * A.bottomRows<3>();
    }
  }
  for (int j = 0; j < n; ++j) ws.Y(j, 10 * n + j) = ddq[j];
}

}  // namespace ident
