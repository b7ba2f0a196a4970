#pragma once
// Joint friction models (docs/theory.md §6-7, Lee & Song 2016 Eq. 17-21) and their regressors.
// Pure functions of their inputs; per joint; SI units (rad/s, N·m). No heap allocation.
//
// Regions (per joint and sample, ident/observe/regions.hpp):
//   kSlip       |dq| >= eps                    tau_f = tau_c sgn(dq) + viscous(dq)
//   kStick      |dq| <  eps, dq_des == 0       tau_f = tau_c sgn(tau_h)
//   kBreakaway  |dq| <  eps, dq_des != 0       tau_f = tau_s sgn(tau_h)
// tau_h is the holding torque; `hold_sign` below is sgn(tau_h) in {-1, 0, +1} (identification:
// the sign of the observer estimate r itself; runtime: the sign kept from the last slip phase,
// sgn(dq_des) at breakaway).
//
// Models (viscous part):
//   kPaper       b1 dq^3 + b2 dq^2   + b3 dq     (Lee & Song Eq. 18; b2 dq^2 is EVEN in dq)
//   kOdd         b1 dq^3 + b2 dq|dq| + b3 dq     (odd: the same law in both directions)
//   kAsymmetric  two parameter sets, `positive` for dq > 0 and `negative` for dq < 0, each with
//                the kOdd law; at stick/breakaway the set is chosen by hold_sign. Every
//                magnitude is stored positive for a dissipative joint: for dq < 0 the friction
//                is -tau_c- + b1- dq^3 + b2- dq|dq| + b3- dq.
//
// Parameter vector theta (the regressor's column order):
//   kPaper, kOdd  [tau_c, tau_s, b1, b2, b3]                                   (5)
//   kAsymmetric   [tau_c+, tau_s+, b1+, b2+, b3+, tau_c-, tau_s-, b1-, b2-, b3-] (10)
//   with_offset   one more, last: a constant torque c0 added in every region (absorbs a constant
//                 model error such as a gravity offset; it is not friction).
// Regressor row W (Eq. 20, with w1, w2, w3 the stick / breakaway / slip indicators):
//   [w1 sgn(tau_h) + w3 sgn(dq),  w2 sgn(tau_h),  w3 dq^3,  w3 dq^2 (or dq|dq|),  w3 dq]
// so that tau_f = W theta (tested: friction_regressor(...) . theta == friction_torque(...)).
// (The printed paper has dq where dq^3 belongs in the third column.)

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "ident/observe/friction_model_type.hpp"

namespace ident {

enum class Region : std::uint8_t { kStick = 0, kBreakaway = 1, kSlip = 2 };

/// One direction's parameters (all N·m-based: coulomb, static in N·m; viscous b1 in N·m·s³/rad³,
/// b2 in N·m·s²/rad², b3 in N·m·s/rad). NaN marks a parameter the data could not identify.
struct FrictionSide {
  double coulomb = 0.0;                          ///< tau_c
  double static_friction = 0.0;                  ///< tau_s (breakaway)
  std::array<double, 3> viscous{0.0, 0.0, 0.0};  ///< [b1, b2, b3]
};

/// One joint's friction. Symmetric models (kPaper, kOdd) use `positive` only.
struct JointFrictionParameters {
  FrictionSide positive;
  FrictionSide negative;
  double offset = 0.0;  ///< c0, N·m (only meaningful with an offset column)
};

/// Number of parameters: 5 (paper, odd) or 10 (asymmetric), plus 1 with the offset column.
[[nodiscard]] int friction_parameter_count(FrictionModelType type, bool with_offset);

/// Names of theta's entries, e.g. {"coulomb", "static", "b1", "b2", "b3"}; asymmetric ones are
/// prefixed "positive." / "negative."; the offset is "offset".
[[nodiscard]] std::vector<std::string> friction_parameter_names(FrictionModelType type,
                                                                bool with_offset);

/// The friction torque tau_f (N·m) of `params` at one sample, evaluated from Eq. 18 directly
/// (not through the regressor). No heap allocation.
[[nodiscard]] double friction_torque(FrictionModelType type, const JointFrictionParameters& params,
                                     bool with_offset, Region region, double dq, double hold_sign);

/// Regressor row W (size friction_parameter_count) at one sample, written into `row`, such that
/// W . theta = friction_torque. No heap allocation.
/// @pre row.size() == friction_parameter_count(type, with_offset) (std::invalid_argument).
void friction_regressor(FrictionModelType type, bool with_offset, Region region, double dq,
                        double hold_sign, Eigen::Ref<Eigen::VectorXd> row);

/// theta (column order above) from parameters, and back.
[[nodiscard]] Eigen::VectorXd friction_theta(FrictionModelType type,
                                             const JointFrictionParameters& params,
                                             bool with_offset);
/// @pre theta.size() == friction_parameter_count(type, with_offset) (std::invalid_argument).
[[nodiscard]] JointFrictionParameters friction_parameters(FrictionModelType type,
                                                          const Eigen::VectorXd& theta,
                                                          bool with_offset);

/// sgn with sgn(0) = 0 (and sgn(NaN) = 0).
[[nodiscard]] inline double sign_of(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

}  // namespace ident
