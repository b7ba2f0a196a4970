#pragma once
// The detector's friction from a simulator's friction truth (odd model, the positive side for both
// directions, 0.01 rad/s deadband): tests that run the detector on simulated arms share it.

#include <Eigen/Core>
#include <vector>

#include "ident/runtime/detector.hpp"
#include "ident/sim/friction_truth.hpp"

namespace ident::test {

inline runtime::FrictionSet truth_friction(const std::vector<sim::JointFriction>& truth) {
  runtime::FrictionSet f;
  f.model = FrictionModelType::kOdd;
  f.velocity_deadband = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(truth.size()), 0.01);
  for (const auto& j : truth) {
    JointFrictionParameters p;
    p.positive = {j.positive.coulomb, j.positive.static_friction, j.positive.viscous};
    p.negative = p.positive;
    f.joints.push_back(p);
  }
  return f;
}

}  // namespace ident::test
