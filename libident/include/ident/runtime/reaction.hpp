#pragma once
// Collision reaction reference generators (docs/theory.md §12): what the controller does once the
// detector has fired. Pure discrete-time laws driven by the residual and the state latched at
// detection; they know nothing of the robot model (the caller passes g(q) and, optionally, a
// friction compensation torque).
//
// Sign convention (docs/theory.md, top): `r` is the residual in the toolkit's convention, r ≈ u =
// tau_f + tau_c, positive when it opposes positive motion; the external torque acting ON the arm is
// −r. De Luca et al. 2006 write their laws with r_DL ≈ tau_K = −r, so their "+K_R r" is "−K_R r"
// here. Pass the detector's friction-compensated estimate (DetectorOutput::tau_ext) as r, or the
// raw residual when no friction model is used.
//
// Modes and the law implemented, per joint j, at cycle k (t_d: detection time; q_d: q at t_d;
// h_k = t_k − t_{k−1}; f: friction compensation input, used when friction_compensation is set):
//
//   none           no reaction: kind kNone, the nominal controller continues.
//   stop           reference q_ref = q_d, dq_ref = ddq_ref = 0; the position controller holds the
//                  detection pose with its gains × stop_gain_scale (De Luca 2006 strategy 1).
//   withdraw       reference q_ref = q_d + s(τ) L w, dq_ref = s'(τ) L w, τ = t − t_d, with
//                  w = −r(t_d) / max_j |r_j(t_d)| (the direction the contact pushes, largest joint
//                  1), L = withdraw_distance, s(τ) = (1 − cos(π τ/T))/2 for τ < T = withdraw_time,
//                  1 after (a smooth retreat, then hold).
//   reflex         torque tau = g + f − K_R r  (De Luca 2006 strategy 3, tau = g + K_R r_DL): the
//   arm
//                  is pushed away by (1 + K_R) times the contact torque (apparent inertia M/(1+K_R)
//                  with respect to the contact).
//   float          torque tau = g + f  (zero gravity / torque-free, De Luca 2006 strategy 2;
//                  Cho 2012 "zero gravity", r = M q'' + D q' with D the joint's own friction).
//   damper         torque tau = g + f − D dq  (forced stop, Cho 2012 r = D q'): with no contact
//                  the velocity decays as exp(−D t / M).
//   spring-damper  torque tau = g + f + K (q_d − q) − D dq  (Cho 2012 "oscillation",
//                  r = M q'' + D q' + K (q − q_d)): the arm yields and springs back to q_d.
//   admittance     reference dq_ref,k = sat(−K_a r_k, max_velocity), q_ref,k = q_ref,k−1 + h_k
//   dq_ref,k−1,
//                  q_ref(t_d) = q_d (De Luca 2006 strategy 4, q'_r = K_R r_DL): the arm moves in
//                  the direction of the external torque, at a speed proportional to it.
//
// update() performs no heap allocation, takes no lock and does not throw. Non-finite r entries
// count as zero for that cycle (kReactionFaultResidual); non-finite q, dq or g hold the last
// command (kReactionFaultState).

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace ident::runtime {

enum class ReactionMode {
  kNone,
  kStop,
  kWithdraw,
  kReflex,
  kFloat,
  kDamper,
  kSpringDamper,
  kAdmittance
};

/// "none", "stop", "withdraw", "reflex", "float", "damper", "spring-damper", "admittance".
[[nodiscard]] const char* reaction_mode_name(ReactionMode mode);
/// The mode of a name as reaction_mode_name() spells it; nullopt for any other.
[[nodiscard]] std::optional<ReactionMode> parse_reaction_mode(std::string_view name);
/// The accepted names, "none|stop|..." (for usage messages).
[[nodiscard]] std::string reaction_mode_names();

/// Parameters of one reaction. Per-joint vectors have size 1 (every joint) or n. Only the ones a
/// mode uses are required; the others may stay empty.
struct ReactionParams {
  ReactionMode mode = ReactionMode::kNone;
  Eigen::VectorXd stiffness;  ///< K, N·m/rad (spring-damper), > 0
  Eigen::VectorXd damping;  ///< D, N·m·s/rad (damper, spring-damper), > 0 (>= 0 for spring-damper)
  Eigen::VectorXd reflex_gain;      ///< K_R, dimensionless (reflex), > 0
  Eigen::VectorXd admittance_gain;  ///< K_a, rad/s per N·m (admittance), > 0
  Eigen::VectorXd max_velocity;     ///< rad/s, |dq_ref| limit (admittance; empty: none), > 0
  double withdraw_distance =
      0.1;  ///< L, rad: retreat of the joint with the largest |r| (withdraw), > 0
  double withdraw_time = 0.3;  ///< T, s (withdraw), > 0
  double stop_gain_scale =
      1.0;  ///< the position controller's gains × this while holding (stop), >= 1
  /// Torque modes add the friction input f. Off by default: an over-estimated friction model
  /// (viscous or Coulomb) compensated in full is negative damping, and the uncompensated joint
  /// friction is what brings a floating arm to rest (Cho 2012's D in r = M q'' + D q').
  bool friction_compensation = false;
};

/// Default parameters of `mode` for a robot whose joint-space inertia has diagonal `inertia`
/// (M_jj at a typical pose, armature included, kg·m²): damper and admittance with a 50 ms time
/// constant (D = M_jj / 0.05, K_a = 0.05 / M_jj), spring-damper at 2 Hz with damping ratio 0.3,
/// reflex K_R = 1, admittance |dq_ref| <= 1 rad/s, withdraw 0.1 rad in 0.3 s, stop gains × 1.
/// @throws std::invalid_argument when an entry of `inertia` is not finite and positive.
[[nodiscard]] ReactionParams default_reaction_params(ReactionMode mode,
                                                     const Eigen::VectorXd& inertia);

/// What the controller should do this cycle.
enum class ReactionKind {
  kNone,       ///< nothing: the nominal controller continues
  kReference,  ///< track q_ref, dq_ref, ddq_ref with the position controller, gains × gain_scale
  kTorque,     ///< apply tau (the whole joint torque command, gravity included)
};

enum ReactionFault : std::uint32_t {
  kReactionFaultNone = 0,
  kReactionFaultResidual = 1u << 0,  ///< a non-finite r entry was taken as zero
  kReactionFaultState = 1u << 1,  ///< non-finite q, dq, g or f (or a bad time): last command held
  kReactionFaultSize = 1u << 2,   ///< an input of the wrong size: last command held
};

struct ReactionOutput {
  ReactionKind kind = ReactionKind::kNone;
  bool active = false;                     ///< triggered (stays so until reset())
  double t_trigger = 0.0;                  ///< s, the cycle that triggered it
  Eigen::VectorXd q_detect;                ///< q at the trigger, rad
  Eigen::VectorXd tau;                     ///< N·m (kTorque)
  Eigen::VectorXd q_ref, dq_ref, ddq_ref;  ///< rad, rad/s, rad/s² (kReference)
  double gain_scale = 1.0;                 ///< (kReference)
  std::uint32_t faults = kReactionFaultNone;
};

class Reaction {
 public:
  /// @throws std::invalid_argument "reaction <mode>: <parameter>: ..." for n < 1, a vector of
  /// size other than 1 or n, or a value that is not finite and in range, for the parameters the
  /// mode uses.
  Reaction(int n, const ReactionParams& params);

  /// One control cycle. `collision` (the detector's verdict this cycle) latches the reaction on
  /// its first true; before that the output is kNone. t (s, increasing), q (rad), dq (rad/s),
  /// r (N·m, sign above), g = g(q) (N·m), f = friction compensation (N·m; zeros if none), all size
  /// n. No heap allocation, no locks, no exceptions.
  const ReactionOutput& update(double t, bool collision, const Eigen::Ref<const Eigen::VectorXd>& q,
                               const Eigen::Ref<const Eigen::VectorXd>& dq,
                               const Eigen::Ref<const Eigen::VectorXd>& r,
                               const Eigen::Ref<const Eigen::VectorXd>& g,
                               const Eigen::Ref<const Eigen::VectorXd>& f) noexcept;

  /// Back to the untriggered state (the operator acknowledged the collision).
  void reset() noexcept;

  [[nodiscard]] const ReactionOutput& output() const { return out_; }
  [[nodiscard]] const ReactionParams& params() const { return params_; }
  [[nodiscard]] int dof() const { return n_; }

 private:
  void trigger(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
               const Eigen::Ref<const Eigen::VectorXd>& r) noexcept;

  int n_;
  ReactionParams params_;  ///< per-joint vectors expanded to size n
  ReactionOutput out_;
  Eigen::VectorXd r_, direction_;
  double t_prev_ = 0.0;
};

}  // namespace ident::runtime
