#pragma once
// Ground-truth joint friction for the simulator (issue: simulator with ground truth).
//
// Sign convention (docs/theory.md, top): tau_f is positive in the direction of motion; the
// simulator applies -tau_f to the joint. In slip (dq != 0), with s = sgn(dq) and the branch b =
// positive (dq > 0) or negative (dq < 0) (the two are equal unless the model is asymmetric):
//
//   tau_f(dq, T, tau_l) = s [tc + (ts - tc) exp(-(|dq| / v_s,b)^delta_b)] + viscous_b(dq, T)
//   tc = tau_c,b(T) + mu_b |tau_l|,   ts = tau_s,b(T),   p(T) = p + p_T (T - T_ref)
//   viscous:  paper       b1 dq^3 + b2 dq^2   + b3 dq
//             odd         b1 dq^3 + b2 dq|dq| + b3 dq
//             asymmetric  b1 dq^3 + b2 dq|dq| + b3 dq with the branch's own b1..b3 (friction.yaml's
//                         asymmetric model: the odd law per direction)
//
// The exponential is the optional Stribeck dip (v_s = 0: none, friction jumps from tau_s to
// tau_c at breakaway; delta = 2 unless set). T is the joint temperature, °C (NaN: T_ref, so the
// coefficients p_T contribute nothing); every parameter p in {tau_c, tau_s, b1, b2, b3} has its
// coefficient p_T per °C. tau_l is the transmitted torque, N·m (the joint torque without
// friction, tau_m - tau_f; the simulator uses the previous physics step's). This is the law of
// ident::friction_torque (observe/friction_model.hpp) with the terms stribeck, temperature and
// load, in its parametrization, so that truth.yaml and a fit's friction.yaml compare key by key.
// In stick (dq = 0) the friction is whatever holds the joint, up to the breakaway torque
// tau_s,b(T) in the direction the joint would move.

#include <array>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "ident/core/enum_text.hpp"
#include "ident/observe/friction_model.hpp"

namespace ident::sim {

/// The viscous law of the true friction (`ident simulate --friction-model`).
enum class FrictionForm { kPaper, kOdd, kAsymmetric };

}  // namespace ident::sim

namespace ident {
template <>
struct EnumNames<sim::FrictionForm> {
  static constexpr std::array<std::pair<sim::FrictionForm, const char*>, 3> kNames{{
      {sim::FrictionForm::kPaper, "paper"},
      {sim::FrictionForm::kOdd, "odd"},
      {sim::FrictionForm::kAsymmetric, "asymmetric"},
  }};
};
}  // namespace ident

namespace ident::sim {

struct FrictionBranch {
  FrictionBranch() = default;
  /// The base parameters and the Stribeck velocity (the terms at their defaults).
  FrictionBranch(double tau_c, double tau_s, const std::array<double, 3>& b, double v_s = 0.0)
      : coulomb(tau_c), static_friction(tau_s), viscous(b), stribeck_velocity(v_s) {}
  double coulomb = 0.0;             ///< tau_c, N·m (magnitude)
  double static_friction = 0.0;     ///< tau_s, N·m (magnitude, >= coulomb)
  std::array<double, 3> viscous{};  ///< b1 (N·m·s³/rad³), b2 (N·m·s²/rad²), b3 (N·m·s/rad)
  double stribeck_velocity = 0.0;   ///< v_s, rad/s; 0 = no Stribeck dip
  double stribeck_exponent = 2.0;   ///< delta of the dip (> 0)
  /// p_T per °C of coulomb, static and b1..b3 (in each one's unit per °C); all 0: no temperature
  /// dependence.
  FrictionCoefficients temperature;
  double load = 0.0;  ///< mu (dimensionless, >= 0): the Coulomb level grows by mu |tau_l|
};

struct JointFriction {
  std::string name;
  FrictionForm form = FrictionForm::kOdd;
  FrictionBranch positive;              ///< dq > 0 (and breakaway towards +)
  FrictionBranch negative;              ///< dq < 0; equal to positive unless form is asymmetric
  double reference_temperature = 25.0;  ///< T_ref, °C, of the temperature coefficients

  /// Slip friction at velocity dq != 0, N·m, positive along dq, at joint temperature T (°C; NaN:
  /// T_ref) and transmitted torque tau_l (N·m). dq == 0 returns 0.
  [[nodiscard]] double slip(double dq, double temperature, double load_torque) const;
  /// As above at T_ref and tau_l = 0.
  [[nodiscard]] double slip(double dq) const {
    return slip(dq, std::numeric_limits<double>::quiet_NaN(), 0.0);
  }
  /// Breakaway torque tau_s(T) for a joint about to move in direction `dir` (+1 or -1), N·m
  /// (magnitude); T in °C, NaN: T_ref.
  [[nodiscard]] double breakaway(
      int dir, double temperature = std::numeric_limits<double>::quiet_NaN()) const;
  /// The branch `dir` (+1 / -1) with its parameters at temperature T (p + p_T (T - T_ref)).
  [[nodiscard]] FrictionBranch at_temperature(int dir, double temperature) const;
  /// The terms this truth has: stribeck (a branch with v_s > 0), temperature (a coefficient !=
  /// 0), load (mu != 0).
  [[nodiscard]] FrictionTerms terms() const;
};

/// The spelling of `f` in files and on the command line (paper, odd, asymmetric).
const char* form_name(FrictionForm f);

/// Friction truth read from a file, to reuse one truth across simulated runs (`ident simulate
/// --friction-truth`): a truth.yaml (ident-truth/1: its `friction:` block: stribeck_velocity, or
/// with `terms:` the keys of friction.yaml's terms: stribeck {velocity, exponent},
/// reference_temperature, temperature {coulomb, static, viscous}, load) or a friction.yaml
/// (ident-friction/1, e.g. a fit's result: coulomb, static, viscous and the terms it has; a
/// parameter written null is an error). Joints are matched by name and returned in the order of
/// `joint_names`.
/// @throws InputError "path:line:column: key '...': ..." for a malformed file, a joint missing or
///         extra, static < coulomb, a negative or non-finite value, a term's key without the term
///         in `terms:` (or the other way round).
std::vector<JointFriction> read_friction_truth(const std::string& path,
                                               const std::vector<std::string>& joint_names);

/// Plausible friction for a joint with rated torque `torque_limit` (N·m): Coulomb ~3 % of the
/// rating, breakaway 1.2-1.6 x Coulomb, viscous ~1.5 % of the rating per rad/s plus a small
/// cubic term, each varied by the seeded generator `u01` (uniform in [0, 1)).
template <typename U01>
JointFriction default_friction(const std::string& name, double torque_limit, FrictionForm form,
                               bool stribeck, U01&& u01) {
  JointFriction f;
  f.name = name;
  f.form = form;
  auto branch = [&] {
    FrictionBranch b;
    b.coulomb = torque_limit * (0.025 + 0.015 * u01());
    b.static_friction = b.coulomb * (1.25 + 0.35 * u01());
    b.viscous = {torque_limit * 0.0008 * (0.5 + u01()),
                 form == FrictionForm::kPaper ? 0.0 : torque_limit * 0.001 * u01(),
                 torque_limit * 0.015 * (0.7 + 0.6 * u01())};
    b.stribeck_velocity = stribeck ? 0.02 + 0.03 * u01() : 0.0;
    return b;
  };
  f.positive = branch();
  f.negative = form == FrictionForm::kAsymmetric ? branch() : f.positive;
  return f;
}

}  // namespace ident::sim
