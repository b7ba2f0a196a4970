#pragma once
// The runtime collision detector (docs/theory.md §10): what a robot controller links to flag
// collisions every control cycle from the generalized-momentum residual, without any extra sensor.
//
//   r            momentum observer on the drive torque (MomentumObserver), payload in the model
//   tau_f_model  identified friction at (dq, dq_des, kept stick sign)          (friction.yaml)
//   tau_ext      = r - F[tau_f_model]     estimate of the external (contact) torque, N·m
//
// F is the observer's own filter K/(s+K) (ident/observe/filter.hpp, same discretization and real
// time steps): r = F[u] lags u, and comparing it with the unfiltered model would leave the model's
// steps (the Coulomb jump at every velocity reversal, 2 tau_c) in tau_ext as false torques.
// r - F[tau_f_model] = F[tau_c] + F[tau_f - tau_f_model]: the contact torque, filtered, plus the
// friction model's error, filtered.
//   collision    = any_j |tau_ext_j| > th_j,   th_j = rest_j when not slipping, moving_j + slope_j
//   |dq_j| else isolation    = highest j with |tau_ext_j| > th_j: contact on link j or beyond
//
// While a joint does not slip (|dq| < eps: stick, or breakaway when commanded to move) its friction
// can be anything up to the static friction, and a sensorless detector cannot see what it holds.
// There the friction estimate is r itself clipped to [-tau_s-, tau_s+], so tau_ext is the part of
// r beyond the static friction (a dead zone), and the rest threshold applies. In slip, the model's
// filtered value continues from that estimate.
// Friction compensation keeps the stick sign from the last slip (a position-controlled joint keeps
// +-tau_c after it stops) and uses sgn(dq_des) at breakaway.
//
// Friction terms (FrictionSet::terms, friction.yaml `terms:`; docs/detector.md "Friction that
// changes"): tau_f_model is the term-aware friction_torque (observe/friction_model.hpp) at this
// cycle's FrictionInput: the joint temperature T (°C, the update() overload with a temperature
// vector; none or NaN: T_ref, the temperature term then adds nothing) and the transmitted torque
// tau_l = tau_m - r (the drive torque in N·m, after the current gain, minus this cycle's momentum
// residual; r ~ friction + contact, so tau_m - r ~ the rigid-body torque the gear carries). The
// rest band is [-tau_s-(T), tau_s+(T)]. Joint-torque mode uses no friction model, terms included.
//
// Modes: kMotorTorque (default, the drive torque or current, friction compensated) and
// kJointTorque (a joint torque sensor tau_J: the residual sees no drive friction, so no friction
// model is used). In joint-torque mode the observer runs on the link-side model
// (RobotModel::without_armature): tau_J = tau_m - tau_f - B q'' already excludes the rotor.
//
// update() performs no heap allocation, takes no lock and does not throw. A sample that cannot be
// trusted is flagged in DetectorOutput::faults and never fed to the observer, so it can never
// count as a collision (docs/detector.md "Faults" has the table and the measured recovery):
//   - value faults, judged on the sample alone: a NaN/inf input, a drive input at drive_limit
//     (saturated), |dq_j| > velocity_margin * velocity_limit_j (a differentiator spike);
//   - continuity faults, judged against the REFERENCE, the last sample fed to the observer
//     (t_ref, q_ref): the sample continues from it when 0 < t - t_ref <= max_step and every
//     |q_j - q_ref,j| <= velocity_margin * velocity_limit_j * (t - t_ref) + position_slack.
//     A sample that does not is flagged (time backwards, time jump or position jump) and NOT
//     adopted as the reference: the next sample that continues from the reference is used as
//     usual, so a single glitched time stamp or position costs its own cycle only.
//     A real discontinuity (a gap in the samples, a clock that was set, a re-homed encoder) is
//     told apart by what follows: when kConfirmSamples samples in a row continue from the
//     flagged one (each from the one before) and not from the reference, the last of them
//     restarts the observer (DetectorOutput::restarted, valid again from the next sample).
//   A frozen clock (every step 0) is flagged on every sample: there is no time to integrate over.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ident/model/robot_model.hpp"
#include "ident/observe/friction_model.hpp"
#include "ident/observe/friction_yaml.hpp"
#include "ident/observe/momentum_observer.hpp"

namespace ident::runtime {

enum class DetectorMode { kMotorTorque, kJointTorque };

/// Identified friction of the robot (the content of friction.yaml the detector needs).
struct FrictionSet {
  FrictionModelType model = FrictionModelType::kOdd;
  FrictionTerms terms;  ///< optional terms (their parameters, v_s, delta, T_ref: in `joints`)
  /// size n; NaN parameters count as 0 (a NaN Stribeck velocity: no Stribeck dip; a NaN T_ref:
  /// no temperature term for the joint)
  std::vector<JointFrictionParameters> joints;
  std::vector<bool> has_offset;       ///< size n (empty: none)
  Eigen::VectorXd velocity_deadband;  ///< eps per joint, rad/s
};

/// The detector's friction from a friction.yaml (read_friction_yaml; NaN parameters count as
/// zero in the detector).
[[nodiscard]] FrictionSet friction_set(const FrictionFile& file);

struct Thresholds {
  Eigen::VectorXd rest;    ///< N·m per joint, at rest
  Eigen::VectorXd moving;  ///< N·m per joint, th0 while moving
  Eigen::VectorXd slope;   ///< N·m per rad/s per joint (velocity-dependent part), may be zero
};

struct DetectorConfig {
  DetectorMode mode = DetectorMode::kMotorTorque;
  Eigen::VectorXd observer_gain = Eigen::VectorXd::Constant(1, 25.0);  ///< K, 1/s (size 1 or n)
  Discretization discretization = Discretization::kExact;              ///< of the observer and F
  Thresholds thresholds;                                               ///< sizes n; required
  bool input_is_current = false;  ///< update()'s drive input is motor current (A), times the gain
  Eigen::VectorXd current_gain;   ///< N·m/A per joint (with input_is_current)
  Eigen::VectorXd drive_limit;    ///< |drive input| >= this is saturation (A or N·m); empty: none
  double max_step = 0.05;         ///< s: a longer time step is a gap (see the header comment)
  /// v_max per joint, rad/s, for the plausibility checks; empty: the URDF's velocity limits
  /// (a joint without one, or with v_max <= 0 or inf here, is not checked).
  Eigen::VectorXd velocity_limit;
  /// Velocity/position faults beyond margin x v_max; 0: off. Not tighter: a hard impact drives
  /// joints past their rated limit (3.2 v_max on a wrist in the simulated obstacle hit,
  /// tests/sim/test_reaction_loop.cpp), and those samples must stay usable: they are collisions.
  double velocity_margin = 4.0;
  double position_slack = 0.05;   ///< rad allowed beyond margin v_max h per step (jitter)
  double energy_threshold = 0.0;  ///< W on |sigma|; 0: energy channel not used for `collision`
  /// s a joint must have been inside its velocity deadband before the rest threshold applies;
  /// until then (a velocity reversal, the first moments of a stop) the moving threshold at its
  /// |dq| does. < 0: 3 / K_j, the observer's settling time (e^-3 of a step left). 0: at once.
  double rest_settle = -1.0;
};

enum Fault : std::uint32_t {
  kFaultNone = 0,
  kFaultNonFinite = 1u << 0,      ///< a NaN or inf input
  kFaultTimeBackwards = 1u << 1,  ///< t not after the reference sample (t_ref)
  kFaultTimeJump = 1u << 2,       ///< t - t_ref > max_step
  kFaultSaturated = 1u << 3,      ///< drive input at its limit: the torque is not what was applied
  kFaultSize = 1u << 4,           ///< input of the wrong size
  kFaultVelocity = 1u << 5,       ///< |dq_j| > velocity_margin * v_max_j: a velocity sensor fault
  kFaultPosition = 1u << 6,       ///< q moved further than v_max allows since the reference
};

/// Samples in a row that must continue from a flagged sample (and not from the reference) before
/// the detector takes them as a real discontinuity and restarts the observer.
inline constexpr int kConfirmSamples = 2;

struct DetectorOutput {
  double t = 0.0;
  Eigen::VectorXd r;          ///< momentum residual, N·m
  Eigen::VectorXd tau_f;      ///< friction model value F[tau_f_model], filtered like r, N·m (0 in
                              ///< joint-torque mode)
  Eigen::VectorXd tau_ext;    ///< external torque estimate, N·m
  Eigen::VectorXd threshold;  ///< threshold in force this cycle, N·m
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1> over;  ///< 1 where |tau_ext_j| > th_j
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1>
      at_rest;  ///< 1 where the joint does not slip (|dq| < eps)
  /// 1 where the rest threshold applies: at rest for rest_settle s or more (DetectorConfig).
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1> settled;
  double sigma = 0.0;  ///< energy residual, W
  bool collision = false;
  int isolated = 0;  ///< 1-based highest joint over threshold; 0 when none
  std::uint32_t faults =
      kFaultNone;          ///< Fault bits of this cycle (the sample was not used if != 0)
  bool valid = false;      ///< the observer has been running for this sample
  bool restarted = false;  ///< the observer (re)started at this sample (first, or after a gap)
};

class Detector {
 public:
  /// `model` should include the payload (RobotModel::with_payload) when one is mounted.
  /// @throws std::invalid_argument for inconsistent sizes (expected/got), bad gains, or a
  ///         velocity_margin other than 0 or finite >= 1, a position_slack < 0 or not finite.
  Detector(const RobotModel& model, const FrictionSet& friction, const DetectorConfig& config);

  /// One control cycle: time (s), q (rad), dq (rad/s), drive input (N·m, or A with
  /// input_is_current; the joint torque tau_J in joint-torque mode), dq_des (rad/s; pass dq when
  /// not known). No heap allocation, no locks, no exceptions.
  const DetectorOutput& update(double t, const VectorCRef& q, const VectorCRef& dq,
                               const VectorCRef& drive, const VectorCRef& dq_des) noexcept;
  /// As above, with the joint temperatures (°C, size n; a NaN or inf entry: that joint's T_ref)
  /// for a friction model with the temperature term (ignored without it). A temperature vector
  /// of the wrong size is kFaultSize. No heap allocation, no locks, no exceptions.
  const DetectorOutput& update(double t, const VectorCRef& q, const VectorCRef& dq,
                               const VectorCRef& drive, const VectorCRef& dq_des,
                               const VectorCRef& temperature) noexcept;

  /// Forget the past (next update starts the observer again).
  void reset() noexcept;

  [[nodiscard]] const DetectorOutput& output() const { return out_; }
  [[nodiscard]] const DetectorConfig& config() const { return config_; }
  [[nodiscard]] int dof() const { return n_; }

 private:
  int n_;
  FrictionSet friction_;
  DetectorConfig config_;
  MomentumObserver observer_;
  DetectorOutput out_;
  Eigen::VectorXd tau_m_, hold_sign_, tf_raw_, tf_filtered_;
  Eigen::VectorXd v_max_;       ///< velocity_margin * v_max per joint, rad/s; inf: not checked
  Eigen::VectorXd settle_;      ///< rest_settle per joint, s
  Eigen::VectorXd rest_since_;  ///< t the joint entered its deadband; NaN: not at rest
  Eigen::VectorXd q_ref_, q_cand_;
  double t_ref_ = 0.0;   ///< the reference: the last sample fed to the observer
  double t_cand_ = 0.0;  ///< the last of `chain_` flagged samples that continue from each other
  int chain_ = 0;
  bool started_ = false;

  [[nodiscard]] bool continues(double t0, const Eigen::VectorXd& q0, double t,
                               const VectorCRef& q) const noexcept;
  /// Both update()s; `temperature` null: none.
  const DetectorOutput& step(double t, const VectorCRef& q, const VectorCRef& dq,
                             const VectorCRef& drive, const VectorCRef& dq_des,
                             const VectorCRef* temperature) noexcept;
};

/// The torque a joint at rest holds without slipping, [-down, up]: each side's static friction
/// tau_s, at `temperature` (°C) with the temperature term (NaN, no term or no finite T_ref:
/// tau_s itself), never below 0; unidentified (NaN) parameters count as 0. The detector's
/// estimate of the friction at rest is r clipped to it. No allocation.
struct HoldBand {
  double down = 0.0, up = 0.0;  ///< N·m, both >= 0
};
HoldBand hold_band(const FrictionSet& f, int joint, double temperature) noexcept;

/// Friction model torque for one joint at run time: slip when |dq| >= eps; else breakaway when
/// commanded to move (|dq_des| >= eps), stick otherwise. The kept hold sign is updated in place:
/// sgn(dq) in slip, sgn(dq_des) at breakaway. No allocation.
double runtime_friction(const FrictionSet& f, int joint, double dq, double dq_des,
                        double& hold_sign) noexcept;
/// As above, for a model with terms: at the joint temperature `temperature` (°C; NaN: T_ref) and
/// the transmitted torque `load_torque` (tau_l, N·m: drive torque minus the momentum residual r
/// at the same sample, detector.hpp). No allocation.
double runtime_friction(const FrictionSet& f, int joint, double dq, double dq_des,
                        double& hold_sign, double temperature, double load_torque) noexcept;

}  // namespace ident::runtime
