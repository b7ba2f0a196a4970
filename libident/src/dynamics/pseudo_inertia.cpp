// Pseudo-inertia, realizability and the log-Cholesky map (see the header).

#include "ident/dynamics/pseudo_inertia.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>

namespace ident {

Eigen::Matrix4d pseudo_inertia(const Vector10d& pi) {
  Eigen::Matrix3d I;
  I << pi[4], pi[5], pi[6], pi[5], pi[7], pi[8], pi[6], pi[8], pi[9];
  Eigen::Matrix4d J;
  J.topLeftCorner<3, 3>() = 0.5 * I.trace() * Eigen::Matrix3d::Identity() - I;
  J.topRightCorner<3, 1>() = pi.segment<3>(1);
  J.bottomLeftCorner<1, 3>() = pi.segment<3>(1).transpose();
  J(3, 3) = pi[0];
  return J;
}

Vector10d parameters_from_pseudo_inertia(const Eigen::Matrix4d& J) {
  const double tr = J.topLeftCorner<3, 3>().trace();
  Vector10d pi;
  pi << J(3, 3), J(0, 3), J(1, 3), J(2, 3), tr - J(0, 0), -J(0, 1), -J(0, 2), tr - J(1, 1),
      -J(1, 2), tr - J(2, 2);
  return pi;
}

double realizability_margin(const Vector10d& pi) {
  const Eigen::Vector4d ev =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(pseudo_inertia(pi)).eigenvalues();
  const double top = ev.cwiseAbs().maxCoeff();
  return top > 0.0 ? ev[0] / top : 0.0;
}

Eigen::Matrix4d make_realizable(const Eigen::Matrix4d& J, double floor) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(0.5 * (J + J.transpose()));
  const double top = std::max(es.eigenvalues().cwiseAbs().maxCoeff(), 1e-12);
  const Eigen::Vector4d ev = es.eigenvalues().cwiseMax(floor * top);
  return es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
}

Eigen::Matrix4d upper_cholesky(const Eigen::Matrix4d& J0) {
  // Reverse the order: P J0 P = L L^T (lower), U = P L P is upper and U U^T = J0.
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  for (int i = 0; i < 4; ++i) P(i, 3 - i) = 1.0;
  const Eigen::LLT<Eigen::Matrix4d> llt(P * J0 * P);
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("upper_cholesky: pseudo-inertia is not positive definite");
  const Eigen::Matrix4d L = llt.matrixL();
  return P * L * P;
}

double entropic_divergence(const Eigen::Matrix4d& J, const Eigen::Matrix4d& J0) {
  const Eigen::LLT<Eigen::Matrix4d> llt(J0);
  const Eigen::Matrix4d A = llt.solve(J);
  return -std::log(A.determinant()) + A.trace() - 4.0;
}

}  // namespace ident
