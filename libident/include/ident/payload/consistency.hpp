#pragma once
// Physical consistency of an identified payload (docs/theory.md §9): a least-squares estimate is
// not constrained to be a rigid body, so it is checked and every violation is reported in words.
//
//   mass        m > 0 (finite)
//   com         |c| <= max_com_radius (m, from the tip frame's origin; default 0.5 m: a payload
//               whose centre of mass lies farther from the flange is implausible and usually means
//               the mass is tiny and m c / m is noise)
//   inertia     about the centre of mass, symmetric positive definite, and its principal moments
//               I1, I2, I3 satisfy the triangle inequalities I1 + I2 >= I3 (and permutations),
//               which every real mass distribution does
//
// Unknown (NaN) values are not checked; `checked` lists what was.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace ident {

struct PhysicalCheck {
  bool consistent = true;               ///< no violation found
  std::vector<std::string> violations;  ///< one sentence each, with the numbers
  std::vector<std::string> checked;     ///< "mass", "com", "inertia" as far as they were known
};

/// Checks mass (kg), com (m, tip frame) and, when `inertia_com` is non-null, the inertia about
/// the com (kg·m², tip axes). `tolerance` (kg·m²) allows principal moments and triangle sums
/// that miss by rounding or noise (default 1e-9). Pure function.
[[nodiscard]] PhysicalCheck check_payload_consistency(double mass, const Eigen::Vector3d& com,
                                                      const Eigen::Matrix3d* inertia_com,
                                                      double max_com_radius = 0.5,
                                                      double tolerance = 1e-9);

}  // namespace ident
