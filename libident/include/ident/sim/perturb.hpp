#pragma once
// A "true" model that differs from a URDF: the chain's inertials and armatures perturbed with a
// seed, always physically realizable, for wrong-URDF cases (`ident simulate --perturb-inertials`,
// docs/simulator.md "A true model unlike the URDF").

#include <Eigen/Core>
#include <cstdint>

#include "ident/model/robot_model.hpp"

namespace ident::sim {

/// Ranges of the perturbation: every factor uniform in [lo, hi], every CoM offset uniform in
/// [-com_offset, com_offset] per axis.
struct PerturbRanges {
  double mass_lo = 0.8, mass_hi = 1.25;
  double com_offset = 0.03;                   ///< m, per axis of the body frame
  double inertia_lo = 0.7, inertia_hi = 1.4;  ///< per principal moment about the CoM
  double armature_lo = 0.6, armature_hi = 1.5;
};

/// pi of the perturbed model, 11 n entries in the layout of `ident dynamics`
/// (docs/dynamics.md): body k's [m, m cx, m cy, m cz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz] (about the
/// body frame origin, body axes) at 10 k, then the n armatures. Per body: m x f_m; c + d; the
/// principal moments of the inertia about the CoM each x f_I (principal axes kept), redrawn until
/// they satisfy the triangle inequality; armature x f_a. A body with zero mass keeps zero.
/// Deterministic for a given seed.
[[nodiscard]] Eigen::VectorXd perturb_inertials(const RobotModel& model, std::uint64_t seed,
                                                const PerturbRanges& ranges = {});

}  // namespace ident::sim
