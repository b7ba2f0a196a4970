#pragma once
// The simulator behind `ident simulate`: MuJoCo integrates the robot (the same URDF as the model,
// armature set, contacts only against an optional obstacle), with ground-truth friction applied
// every physics step (slip law of friction_truth.hpp; stiction as a real stick state, solved
// jointly for all stuck joints), an industrial-style position controller (PD + model
// feed-forward with a tunable model error) at the log rate, and the sensors of a real drive
// (encoder quantization, filtered-difference velocity, quantized noisy current, timing jitter,
// dropped samples). Deterministic for a given seed.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ident/io/log.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/sim/friction_truth.hpp"
#include "ident/sim/trajectory.hpp"

namespace ident::sim {

/// A rigid payload on the tip link, not in the URDF.
struct Payload {
  double mass = 0.0;                                  ///< kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      ///< m, in the tip link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< kg·m², about the com, tip axes
};

/// An external force on a link: a half-sine pulse of peak `peak_force` N along `direction`
/// (base frame) at `point` (body frame of body `body`, 1..n), from `onset` for `duration` s.
struct ForcePulse {
  int body = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
  double peak_force = 0.0;
  double onset = 0.0;
  double duration = 0.1;
};

/// A fixed sphere in the workspace that the robot runs into (MuJoCo's contact model). Placed at
/// `center` (base frame), or, when `at_time` is set, where the tip link's origin is commanded to be
/// at that time, so that the planned motion drives into it.
struct Obstacle {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.05;           ///< m
  std::optional<double> at_time;  ///< s
};

struct SensorOptions {
  double encoder_counts_per_rev = 1048576.0;  ///< 2^20 at the joint; 0 = no quantization
  double velocity_filter_hz = 200.0;  ///< first-order low-pass on the encoder difference; 0 = none
  double current_noise = 0.002;       ///< Gaussian sigma as a fraction of the rated current
  double current_resolution = 0.001;  ///< A; 0 = none
  double timing_jitter = 0.0;         ///< s, sigma of the control period's variation
  double drop_probability = 0.0;      ///< chance that a sample is missing from the log
  bool log_current = true;            ///< i<j> columns (needs drive gains); else tau<j>
  /// Joint torque sensors after the gear: tau_j<j> columns with tau_J = tau_m - tau_f - B q''
  /// (B = armature: the rotor side; the link side obeys M(q) q'' + C dq + g = tau_J + tau_c with
  /// M WITHOUT armature), averaged over the control period like the truth columns.
  bool torque_sensor = false;
  /// Gaussian sigma of tau_J as a fraction of the joint's torque_limit (drawn from its own
  /// random stream: switching the sensor on leaves every other column bit-identical).
  double torque_sensor_noise = 0.001;
};

struct ControllerOptions {
  double bandwidth_hz =
      10.0;              ///< closed-loop natural frequency of every joint (PD scaled by M(q_des))
  double damping = 0.9;  ///< PD damping ratio
  double model_error =
      0.05;  ///< the controller's model (feed-forward and gain scaling) is off by this factor
  bool friction_feedforward = false;  ///< add the true slip friction of dq_des to the feed-forward
};

/// A controller in the loop (e.g. the runtime detector and a reaction, reaction_loop.hpp), called
/// once per control cycle after the nominal controller: it sees what the controller sees and may
/// replace the drive torque command `tau_m` (N·m, the torque limit is applied after it). Not
/// called with control off.
class ControlHook {
 public:
  virtual ~ControlHook() = default;
  /// t (s); measured q (rad), dq (rad/s); the trajectory's q_d, dq_d, ddq_d; tau_m in/out.
  virtual void control(double t, const Eigen::VectorXd& q_meas, const Eigen::VectorXd& dq_meas,
                       const Eigen::VectorXd& q_d, const Eigen::VectorXd& dq_d,
                       const Eigen::VectorXd& ddq_d, Eigen::VectorXd& tau_m) = 0;
};

/// A warm-up temperature per joint, °C:  T_j(t) = start_j + rise_j (1 - exp(-t / time_constant_j))
/// (t from the start of the run). The friction truth is evaluated at T_j(t) of each control period
/// (friction_truth.hpp) and the log gets temp<j> columns (the exact value, written at 1 m°C).
struct WarmUp {
  Eigen::VectorXd start;          ///< °C, size n
  Eigen::VectorXd rise;           ///< °C, size n (>= 0 warms up, < 0 cools down)
  Eigen::VectorXd time_constant;  ///< s, size n, > 0
  /// T_j(t), °C.
  [[nodiscard]] double at(int j, double t) const {
    return start[j] - rise[j] * std::expm1(-t / time_constant[j]);
  }
};

/// Terms put on every joint's friction truth (drawn by default_friction or read from a file)
/// before the run; a member left unset keeps what the truth has. Sizes: n (one per joint).
struct FrictionTermOverrides {
  /// k per joint, 1/°C: every parameter p of both branches gets the coefficient p_T = k p, so that
  /// p(T) = p (1 + k (T - T_ref)) (friction scaled by the temperature).
  std::optional<Eigen::VectorXd> temperature_coefficient;
  /// T_ref of those coefficients, °C (with temperature_coefficient).
  double reference_temperature = 25.0;
  std::optional<Eigen::VectorXd> load;      ///< mu per joint (>= 0), both branches
  std::optional<double> stribeck_exponent;  ///< delta of the Stribeck dip (> 0), every branch
};

struct SimOptions {
  Excitation excitation = Excitation::kFriction;
  double duration = 60.0;  ///< s, to within one trajectory segment (make_trajectory)
  /// Complete every pattern of the excitation (`duration` is then a minimum): the lengths of the
  /// shipped datasets and of the callers written before `duration` was honoured. `ident
  /// simulate` sets false unless --whole-patterns (make_trajectory).
  bool whole_patterns = true;
  /// The desired trajectory to follow instead of a generated one (excitation, duration and
  /// whole_patterns are then unused), e.g. a designed one read by read_trajectory_csv.
  std::optional<Trajectory> trajectory;
  double rate = 1000.0;  ///< control rate, Hz
  int log_every = 1;     ///< log every n-th control sample (log rate = rate / log_every)
  int substeps = 4;      ///< physics steps per control period
  std::uint64_t seed = 1;
  FrictionForm friction_form = FrictionForm::kOdd;
  bool stribeck = false;
  bool friction_enabled = true;
  bool control_enabled = true;  ///< false: zero drive torque (free motion, for checks)
  std::optional<Eigen::VectorXd> initial_pose;      ///< default: the trajectory's start
  std::optional<Eigen::VectorXd> initial_velocity;  ///< for free-motion checks
  std::optional<Eigen::VectorXd> drive_torque;  ///< with control off: constant tau_m (default 0)
  std::vector<JointFriction> friction;   ///< ground truth; empty: default_friction() per joint
  FrictionTermOverrides friction_terms;  ///< applied to that truth (default: none)
  std::optional<WarmUp> warmup;          ///< joint temperatures (default: none, T = T_ref)
  std::optional<Payload> payload;
  std::vector<ForcePulse> pulses;
  std::optional<Obstacle> obstacle;
  int random_pulses = 0;  ///< add this many pulses at random times/links (collision runs)
  int pulse_body = 0;     ///< random pulses on this body only (1..n); 0: bodies 2..n
  double random_pulse_force = 60.0;  ///< N, peak of the random pulses
  SensorOptions sensors;
  ControllerOptions controller;
  bool truth_columns =
      false;  ///< also log tau_f<j> (true friction) and tau_c<j> (true contact torque)
  ControlHook* control_hook = nullptr;  ///< not owned; must outlive simulate()
  /// The controller's model (feed-forward and gain scaling) when it is not the simulated one: with
  /// a "true" model unlike the URDF, the nominal robot the user has (same joints; not owned, must
  /// outlive simulate()). nullptr: the simulated model. truth.yaml then names both.
  const RobotModel* controller_model = nullptr;
  /// Called with the simulated time and the trajectory's end (s) once per simulated second, for a
  /// progress line; may be empty. Results do not depend on it.
  std::function<void(double t, double t_end)> progress;
};

/// Ground truth of one contact as it happened in the simulation.
struct ContactTruth {
  double onset = 0.0, end = 0.0;  ///< s
  int body = 0;                   ///< 1..n
  std::string link;
  double peak_force = 0.0;  ///< N
  std::string kind;         ///< "pulse" or "obstacle"
};

struct SimResult {
  Log log;                       ///< what the drives report (the CSV contract)
  Eigen::MatrixXd current;       ///< n×N motor current, A (when logged)
  Eigen::MatrixXd tau_f, tau_c;  ///< n×N true friction and contact torque (u = tau_f + tau_c)
  Eigen::MatrixXd tau_j_true;  ///< n×N noise-free joint torque (with SensorOptions::torque_sensor)
  std::optional<Eigen::Vector3d> obstacle_center;  ///< where the obstacle was placed, base frame
  std::vector<JointFriction> friction;             ///< the truth that was applied
  std::optional<Payload> payload;
  std::vector<ContactTruth> contacts;
  std::vector<std::pair<double, double>> holds;  ///< commanded rest intervals
  std::size_t dropped_samples = 0;
  std::size_t stick_events = 0, breakaway_events = 0;
  double wall_seconds = 0.0;
};

/// Runs the simulation. @throws InputError when MuJoCo cannot load the model's URDF or the
/// options cannot work (current logging without drive gains, pulse on a missing body, ...).
SimResult simulate(const RobotModel& model, const SimOptions& options);

/// Writes the log as CSV (docs/formats.md; i<j> or tau<j>, dq_des, q_des, contact, optional truth
/// columns), numbers at the sensors' resolution, atomically.
void write_sim_log(const std::string& path, const SimResult& result, const SimOptions& options,
                   const std::string& command);

/// Writes truth.yaml (format ident-truth/1: friction with the keys of friction.yaml, payload,
/// contacts, the options that made it), atomically.
void write_truth(const std::string& path, const RobotModel& model, const SimResult& result,
                 const SimOptions& options, const std::string& command);

}  // namespace ident::sim
