#pragma once
// Random physically realizable inertial parameters for the dynamics tests (fixed seeds).

#include <Eigen/Geometry>
#include <random>

#include "ident/model/robot_model.hpp"

namespace ident::test {

/// A realizable body: mass in [0.5, 5] kg, CoM within 0.2 m of the origin, inertia about the CoM
/// m (tr(S) 1 - S) rotated, S = diag of second moments in [1e-3, 4e-2] m² (so the triangle
/// inequality holds by construction).
inline Eigen::Matrix<double, 10, 1> random_body(std::mt19937& rng) {
  std::uniform_real_distribution<double> mass(0.5, 5.0), com(-0.2, 0.2), second(1e-3, 4e-2),
      unit(-1.0, 1.0);
  const double m = mass(rng);
  const Eigen::Vector3d c(com(rng), com(rng), com(rng));
  const Eigen::Vector3d s(second(rng), second(rng), second(rng));
  const Eigen::Matrix3d r =
      Eigen::Quaterniond(Eigen::Vector4d(unit(rng), unit(rng), unit(rng), unit(rng)).normalized())
          .toRotationMatrix();
  const Eigen::Matrix3d ic =
      m * r * (s.sum() * Eigen::Matrix3d::Identity() - Eigen::Matrix3d(s.asDiagonal())) *
      r.transpose();
  return body_inertial_parameters(m, c, ic);
}

/// Random realizable pi for every body, armature in [0, 0.5] kg·m².
inline Eigen::VectorXd random_parameters(const RobotModel& model, std::mt19937& rng) {
  const int n = model.dof();
  Eigen::VectorXd pi(11 * n);
  std::uniform_real_distribution<double> arm(0.0, 0.5);
  for (int k = 0; k < n; ++k) pi.segment<10>(10 * k) = random_body(rng);
  for (int k = 0; k < n; ++k) pi[10 * n + k] = arm(rng);
  return pi;
}

}  // namespace ident::test
