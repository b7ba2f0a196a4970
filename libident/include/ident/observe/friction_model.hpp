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
//
// Optional terms (`ident friction --terms stribeck,temperature,load`, FrictionTerms; docs/
// identification.md "Friction that changes"), on top of any model, per side:
//   stribeck     in slip, the Coulomb step becomes a Stribeck curve that starts at tau_s:
//                  sgn(dq) [tau_c + (tau_s - tau_c) e],  e = exp(-(|dq| / v_s)^delta)
//                (v_s, delta: FrictionSide::stribeck_velocity / stribeck_exponent, the two
//                nonlinear parameters; for fixed v_s, delta still linear in theta)
//   temperature  every parameter p of the side varies linearly with the joint temperature T (°C):
//                  p(T) = p + p_T (T - T_ref),  T_ref = JointFrictionParameters::
//                reference_temperature; p_T in p's unit per °C (FrictionSide::temperature)
//   load         the Coulomb friction grows with the transmitted torque tau_l (N·m, the joint
//                torque without friction; harmonic-drive friction): tau_c + mu |tau_l|,
//                mu = FrictionSide::load (dimensionless); in stick and slip, where tau_c acts
// With terms, each side's block of theta is [base 5][temperature 5][load 1] (the blocks present),
// the sides follow each other (asymmetric), the offset is last. The regressor columns of the
// terms are the base columns (with the Stribeck weights) times (T - T_ref), and the Coulomb
// column times |tau_l|. A sample without a temperature (NaN) is taken at T_ref.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "ident/observe/friction_model_type.hpp"

namespace ident {

enum class Region : std::uint8_t { kStick = 0, kBreakaway = 1, kSlip = 2 };

/// One direction's parameters (all N·m-based: coulomb, static in N·m; viscous b1 in N·m·s³/rad³,
/// b2 in N·m·s²/rad², b3 in N·m·s/rad). NaN marks a parameter the data could not identify.
/// Which optional terms a friction model has (header comment). Default: none (the base model).
struct FrictionTerms {
  bool stribeck = false;
  bool temperature = false;
  bool load = false;
  [[nodiscard]] bool any() const { return stribeck || temperature || load; }
  [[nodiscard]] bool operator==(const FrictionTerms& o) const {
    return stribeck == o.stribeck && temperature == o.temperature && load == o.load;
  }
  [[nodiscard]] bool operator!=(const FrictionTerms& o) const { return !(*this == o); }
};

/// "stribeck,temperature,load" (any subset, any order, no repeats; "" or "none": no term).
/// @throws InputError "--terms 'text': ..." naming the unknown word (with a suggestion).
[[nodiscard]] FrictionTerms parse_friction_terms(std::string_view text);
/// The names of the terms present, in the order stribeck, temperature, load ({} when none).
[[nodiscard]] std::vector<std::string> friction_term_names(const FrictionTerms& terms);

/// A parameter set of one side: [coulomb, static, b1, b2, b3] (temperature coefficients).
struct FrictionCoefficients {
  double coulomb = 0.0;
  double static_friction = 0.0;
  std::array<double, 3> viscous{0.0, 0.0, 0.0};
};

/// One direction's parameters (all N·m-based: coulomb, static in N·m; viscous b1 in N·m·s³/rad³,
/// b2 in N·m·s²/rad², b3 in N·m·s/rad). NaN marks a parameter the data could not identify.
/// The term members are used only when the model has the term (FrictionTerms).
struct FrictionSide {
  FrictionSide() = default;
  /// The base parameters (terms at their defaults).
  FrictionSide(double tau_c, double tau_s, const std::array<double, 3>& b)
      : coulomb(tau_c), static_friction(tau_s), viscous(b) {}
  double coulomb = 0.0;                          ///< tau_c
  double static_friction = 0.0;                  ///< tau_s (breakaway)
  std::array<double, 3> viscous{0.0, 0.0, 0.0};  ///< [b1, b2, b3]
  double stribeck_velocity = 0.0;                ///< v_s, rad/s (stribeck; > 0 when used)
  double stribeck_exponent = 2.0;                ///< delta (stribeck)
  FrictionCoefficients temperature;              ///< p_T per °C (temperature)
  double load = 0.0;                             ///< mu, Coulomb per N·m of |tau_l| (load)
};

/// One joint's friction. Symmetric models (kPaper, kOdd) use `positive` only.
struct JointFrictionParameters {
  FrictionSide positive;
  FrictionSide negative;
  double offset = 0.0;                  ///< c0, N·m (only meaningful with an offset column)
  double reference_temperature = 25.0;  ///< T_ref, °C (temperature term)
};

/// What one sample of friction depends on besides the parameters.
struct FrictionInput {
  Region region = Region::kSlip;
  double dq = 0.0;                                                ///< rad/s
  double hold_sign = 0.0;                                         ///< sgn(tau_h), see above
  double temperature = std::numeric_limits<double>::quiet_NaN();  ///< °C; NaN: T_ref
  double load_torque = 0.0;                                       ///< tau_l, N·m (load term)
};

/// Number of parameters: 5 (paper, odd) or 10 (asymmetric), plus 1 with the offset column.
[[nodiscard]] int friction_parameter_count(FrictionModelType type, bool with_offset);
/// With terms: per side 5, +5 with temperature, +1 with load; x2 for asymmetric; +1 offset.
[[nodiscard]] int friction_parameter_count(FrictionModelType type, const FrictionTerms& terms,
                                           bool with_offset);

/// Names of theta's entries, e.g. {"coulomb", "static", "b1", "b2", "b3"}; asymmetric ones are
/// prefixed "positive." / "negative."; the offset is "offset". Term entries are
/// "temperature.coulomb", ..., "temperature.b3" and "load" (after the side's prefix).
[[nodiscard]] std::vector<std::string> friction_parameter_names(FrictionModelType type,
                                                                bool with_offset);
[[nodiscard]] std::vector<std::string> friction_parameter_names(FrictionModelType type,
                                                                const FrictionTerms& terms,
                                                                bool with_offset);

/// The Stribeck weight e = exp(-(|dq| / v_s)^delta) of a side (0 when v_s <= 0 or not finite).
[[nodiscard]] double stribeck_weight(double dq, double v_s, double delta);

/// The friction torque tau_f (N·m) of `params` at one sample, evaluated from Eq. 18 directly
/// (not through the regressor). No heap allocation.
[[nodiscard]] double friction_torque(FrictionModelType type, const JointFrictionParameters& params,
                                     bool with_offset, Region region, double dq, double hold_sign);

/// Regressor row W (size friction_parameter_count) at one sample, written into `row`, such that
/// W . theta = friction_torque. No heap allocation.
/// @pre row.size() == friction_parameter_count(type, with_offset) (std::invalid_argument).
void friction_regressor(FrictionModelType type, bool with_offset, Region region, double dq,
                        double hold_sign, Eigen::Ref<Eigen::VectorXd> row);

/// With terms: tau_f of `params` at one sample (direct formula of the header, not the regressor).
/// No heap allocation. The Stribeck shape (v_s, delta) comes from `params`.
[[nodiscard]] double friction_torque(FrictionModelType type, const FrictionTerms& terms,
                                     const JointFrictionParameters& params, bool with_offset,
                                     const FrictionInput& in);

/// With terms: regressor row W such that W . friction_theta(type, terms, params, with_offset) ==
/// friction_torque(type, terms, params, with_offset, in). The Stribeck shape (v_s, delta per
/// side) and T_ref come from `shape` (its linear parameters are not used). No heap allocation.
/// @pre row.size() == friction_parameter_count(type, terms, with_offset) (std::invalid_argument).
void friction_regressor(FrictionModelType type, const FrictionTerms& terms, bool with_offset,
                        const JointFrictionParameters& shape, const FrictionInput& in,
                        Eigen::Ref<Eigen::VectorXd> row);

/// theta (column order above) from parameters, and back.
[[nodiscard]] Eigen::VectorXd friction_theta(FrictionModelType type,
                                             const JointFrictionParameters& params,
                                             bool with_offset);
/// @pre theta.size() == friction_parameter_count(type, with_offset) (std::invalid_argument).
[[nodiscard]] JointFrictionParameters friction_parameters(FrictionModelType type,
                                                          const Eigen::VectorXd& theta,
                                                          bool with_offset);
[[nodiscard]] Eigen::VectorXd friction_theta(FrictionModelType type, const FrictionTerms& terms,
                                             const JointFrictionParameters& params,
                                             bool with_offset);
/// The linear parameters from theta; the Stribeck shape and T_ref are copied from `shape`.
/// @pre theta.size() == friction_parameter_count(type, terms, with_offset).
[[nodiscard]] JointFrictionParameters friction_parameters(FrictionModelType type,
                                                          const FrictionTerms& terms,
                                                          const Eigen::VectorXd& theta,
                                                          bool with_offset,
                                                          const JointFrictionParameters& shape);

/// sgn with sgn(0) = 0 (and sgn(NaN) = 0).
[[nodiscard]] inline double sign_of(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

}  // namespace ident
