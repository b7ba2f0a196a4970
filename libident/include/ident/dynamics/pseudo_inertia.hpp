#pragma once
// Physical consistency of one body's inertial parameters (docs/dynamics.md §4).
//
// pi = [m, m cx, m cy, m cz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz] (about the body frame origin) and its
// 4x4 pseudo-inertia (Wensing, Kim & Slotine, RA-L 2018)
//
//   J = [[S, h], [h^T, m]],   S = 1/2 tr(I) 1 - I (the second moment of the mass), h = m c.
//
// A body is realizable (a non-negative mass density exists) iff J is positive semi-definite;
// J positive definite <=> m > 0 and the inertia about the CoM positive definite with strict
// triangle inequalities.
//
// Log-Cholesky coordinates relative to a reference body J0 = U0 U0^T (U0 upper triangular;
// Rucker & Wensing, RA-L 2022, here centred on J0 so that theta = 0 is the reference):
//
//   J(theta) = U0 V V^T U0^T,   V = e^a [[e^d1, s12, s13, t1], [0, e^d2, s23, t2],
//                                        [0, 0, e^d3, t3], [0, 0, 0, 1]],
//   theta = [a, d1, d2, d3, s12, s23, s13, t1, t2, t3].
//
// Every theta in R^10 is a realizable body, and the entropic (log-det Bregman) divergence
// d(J, J0) = -log det(J0^-1 J) + tr(J0^-1 J) - 4 (Lee, Wensing & Park, T-RO 2020) is, exactly,
//
//   d = sum_i (e^{x_i} - x_i - 1) + e^{2a} (s12^2 + s23^2 + s13^2 + t1^2 + t2^2 + t3^2),
//   x = 2 [a + d1, a + d2, a + d3, a],
//
// a sum of 10 squares: divergence_residuals() returns them (r_i = sign(x_i) sqrt(2 (e^x - x - 1))
// ~ x_i near 0, and e^a s..), with d = 1/2 |r|^2.

#include <Eigen/Core>

namespace ident {

using Vector10d = Eigen::Matrix<double, 10, 1>;

[[nodiscard]] Eigen::Matrix4d pseudo_inertia(const Vector10d& pi);
[[nodiscard]] Vector10d parameters_from_pseudo_inertia(const Eigen::Matrix4d& J);

/// Smallest eigenvalue of J divided by its largest (<= 0: not realizable; 0 for J = 0).
[[nodiscard]] double realizability_margin(const Vector10d& pi);

/// The nearest positive definite pseudo-inertia, eigenvalues clamped to >= floor x the largest.
[[nodiscard]] Eigen::Matrix4d make_realizable(const Eigen::Matrix4d& J, double floor = 1e-6);

/// U0 with J0 = U0 U0^T, upper triangular. @pre J0 positive definite (std::invalid_argument).
[[nodiscard]] Eigen::Matrix4d upper_cholesky(const Eigen::Matrix4d& J0);

/// J(theta) = U0 V(theta) V(theta)^T U0^T (templated for automatic differentiation).
template <typename T>
Eigen::Matrix<T, 4, 4> log_cholesky_pseudo_inertia(const Eigen::Matrix4d& U0, const T* theta) {
  using std::exp;
  const T e = exp(theta[0]);
  Eigen::Matrix<T, 4, 4> V = Eigen::Matrix<T, 4, 4>::Zero();
  V(0, 0) = e * exp(theta[1]);
  V(1, 1) = e * exp(theta[2]);
  V(2, 2) = e * exp(theta[3]);
  V(3, 3) = e;
  V(0, 1) = e * theta[4];
  V(1, 2) = e * theta[5];
  V(0, 2) = e * theta[6];
  V(0, 3) = e * theta[7];
  V(1, 3) = e * theta[8];
  V(2, 3) = e * theta[9];
  const Eigen::Matrix<T, 4, 4> UV = U0.cast<T>() * V;
  return UV * UV.transpose();
}

/// pi of J(theta) (templated).
template <typename T>
Eigen::Matrix<T, 10, 1> log_cholesky_parameters(const Eigen::Matrix4d& U0, const T* theta) {
  const Eigen::Matrix<T, 4, 4> J = log_cholesky_pseudo_inertia(U0, theta);
  const T tr = J(0, 0) + J(1, 1) + J(2, 2);
  Eigen::Matrix<T, 10, 1> pi;
  pi << J(3, 3), J(0, 3), J(1, 3), J(2, 3), tr - J(0, 0), -J(0, 1), -J(0, 2), tr - J(1, 1),
      -J(1, 2), tr - J(2, 2);
  return pi;
}

/// The 10 residuals r with d(J(theta), J0) = 1/2 |r|^2 (templated).
template <typename T>
void divergence_residuals(const T* theta, T* r) {
  using std::abs;
  using std::exp;
  using std::sqrt;
  const T x[4] = {T(2.0) * (theta[0] + theta[1]), T(2.0) * (theta[0] + theta[2]),
                  T(2.0) * (theta[0] + theta[3]), T(2.0) * theta[0]};
  for (int i = 0; i < 4; ++i) {
    // sign(x) sqrt(2 (e^x - x - 1)) = x sqrt(1 + x/3 + x^2/12 + ...): the series near 0, where the
    // closed form loses digits and its derivative is 0/0.
    if (abs(x[i]) < T(1e-3)) {
      r[i] = x[i] * (T(1.0) + x[i] / T(6.0) + x[i] * x[i] / T(36.0));
    } else {
      const T v = sqrt(T(2.0) * (exp(x[i]) - x[i] - T(1.0)));
      r[i] = x[i] > T(0.0) ? v : -v;
    }
  }
  const T e = exp(theta[0]) * T(std::sqrt(2.0));
  for (int i = 0; i < 6; ++i) r[4 + i] = e * theta[4 + i];
}

/// d(J, J0) = -log det(J0^-1 J) + tr(J0^-1 J) - 4, directly. @pre both positive definite.
[[nodiscard]] double entropic_divergence(const Eigen::Matrix4d& J, const Eigen::Matrix4d& J0);

}  // namespace ident
