#pragma once
// fit_dynamics(): logs -> corrected rigid-body parameters and friction (docs/dynamics.md §3-§5),
// the core of `ident dynamics`. The pipeline, one named step each:
//
//   1. base_parameters       compute_base_parameters(model): r combinations beta = K pi.
//   2. prepare rows          per log: dq, q'' by zero-phase differences of q (smoothed_velocity
//                            twice, span `velocity_window`), tau despiked; Y_b(q, dq, q'') and the
//                            friction row W_j(dq_j) per sample; then block means over `block`
//                            seconds (a zero-phase low-pass + decimation applied to tau, Y_b and W
//                            alike). A block is a row for joint j when every sample in it slips
//                            (|dq_j| >= eps_j, one direction), lies in no --exclude segment and no
//                            gap: tau_j = Y_b,j beta + W_j phi_j, joint by joint.
//   3. compress              per joint the Gram matrix of [Y_b,j | W_j | tau_j] (r + f + 1)^2:
//                            600k samples become n small matrices; every later step works on them.
//   4. weights, LS           OLS, then rows of joint j weighted by 1 / (its OLS residual rms);
//                            directions of beta whose relative excitation (base_parameters.hpp) is
//                            below `excitation_threshold` are held at the URDF's value; LS on the
//                            rest gives beta_ls, its 1-sigma and the friction phi_ls.
//   5. consistent fit        Ceres on theta (log-Cholesky per link, pseudo_inertia.hpp), armature
//                            >= 0, phi: min |A [K pi(theta); phi] - b|^2_W + w_p sum_k d(J_k, J0_k)
//                            + w_p sum_j ((Ia_j - Ia0_j) / s_a)^2, with d the entropic divergence
//                            to the URDF body and s_a = max(Ia0_j, armature_scale). Every result
//                            is a realizable body.
//   6. nominal friction      phi alone with pi at the URDF (what `ident friction` would absorb),
//                            for the before / after comparison.
//
// Memory: n Gram matrices and one log's smoothed signals at a time; no regressor of the whole log.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ident/dynamics/base_parameters.hpp"
#include "ident/fit/friction_fit.hpp"
#include "ident/io/log.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/friction_model.hpp"

namespace ident {

struct DynamicsFitOptions {
  FrictionModelType friction = FrictionModelType::kOdd;
  bool offset = false;               ///< a constant torque column per joint (not friction)
  double velocity_window = 0.02;     ///< s, span of each zero-phase difference (q -> dq -> q'')
  double block = 0.02;               ///< s, block-mean (decimation) length
  Eigen::VectorXd slip_speed;        ///< rad/s per joint (size n or 1); empty: estimated
  double min_slip_speed = 0.02;      ///< rad/s, lower bound of the estimated slip speed
  std::vector<TimeSegment> exclude;  ///< left out of the fit (log index 0-based or -1)
  bool despike = true;
  double despike_threshold = 8.0;
  double prior_weight = 1.0;           ///< w_p, in units of the weighted data cost (chi^2)
  double armature_scale = 0.1;         ///< kg·m², s_a floor of the armature prior (weak)
  double excitation_threshold = 1e-4;  ///< relative excitation below which a direction is held
  BaseParameterOptions base;
  int max_iterations = 500;
};

/// One joint's prediction statistics over the slip rows of a set of logs (block means).
struct JointPrediction {
  std::size_t rows = 0;
  double rms = 0.0;  ///< N·m, of tau - prediction
  double r2 = 0.0;   ///< 1 - RSS / sum (tau - mean tau)^2
};

/// The parameters of one prediction: pi (11 n) and per joint friction theta in
/// friction_regressor()'s full column order (static friction 0: not fitted on slip rows).
struct DynamicsParameters {
  Eigen::VectorXd pi;
  std::vector<Eigen::VectorXd> friction;
};

struct DynamicsFitResult {
  BaseParameters base;
  Eigen::VectorXd beta_urdf;       ///< r, K pi_urdf
  Eigen::VectorXd beta_ls;         ///< r, LS with held directions at the URDF
  Eigen::VectorXd beta_ls_stderr;  ///< r, 1-sigma (0 for a held combination)
  Eigen::VectorXd beta;            ///< r, K pi of the consistent fit
  Excitation excitation;           ///< of the fit logs relative to random states
  std::vector<int> held;           ///< indices into excitation.lambda held at the prior
  double condition = 0.0;  ///< of the column-scaled, weighted LS (beta + friction, held removed)
  DynamicsParameters nominal;    ///< pi_urdf + friction fitted on it
  DynamicsParameters corrected;  ///< the consistent fit
  Eigen::VectorXd divergence;    ///< per link, d(J_k, J0_k) of the consistent fit
  Eigen::VectorXd sigma;         ///< per joint, the OLS residual rms used as weight, N·m
  std::vector<JointPrediction> fit_nominal, fit_corrected;  ///< on the fit rows
  std::vector<std::size_t> rows;                            ///< per joint, slip rows used
  Eigen::VectorXd slip_speed;                               ///< per joint, rad/s
  std::size_t samples = 0;
  double ls_chi2 = 0.0;          ///< weighted data cost sum (r / sigma_j)^2 of the LS solution
  double consistent_chi2 = 0.0;  ///< the same of the consistent fit (>= ls_chi2)
  int ceres_iterations = 0;
  std::string ceres_report;
  std::vector<std::string> notes;
};

/// Drive gains from logs with a payload of known mass (docs/dynamics.md §5). With currents,
/// tau_log = k0 i (k0 = robot.yaml's gain) and the true torque is s_j tau_log,j; on every slip row
///   s_j tau_log,j = Y_b,j beta + W_j phi_j + [loaded] (Y_L,j,m m_L + Y_L,j,rest pi_L,rest)
/// is linear in (s, beta, phi, pi_L without its mass) once the known m_L term is the right-hand
/// side: one weighted LS over the unloaded and the loaded logs together. pi_L is the payload's
/// [m, m c, I] in the tip frame (its CoM and inertia are estimated on the way, not used).
struct DriveGainResult {
  Eigen::VectorXd scale;         ///< per joint, s_j = true gain / robot.yaml's
  Eigen::VectorXd scale_stderr;  ///< 1-sigma
  Eigen::VectorXd gain;          ///< N·m/A per joint, s_j k0_j
  Eigen::Vector3d payload_com = Eigen::Vector3d::Zero();  ///< tip frame, m
  std::vector<std::size_t> rows;                          ///< per joint, loaded slip rows
  std::vector<std::string> notes;
};
/// @pre every log has currents (tau_from_current) and robot.yaml gives every joint's gain.
/// @throws InputError otherwise, or for payload_mass <= 0.
[[nodiscard]] DriveGainResult calibrate_drive_gains(const RobotModel& model,
                                                    const std::vector<Log>& logs,
                                                    const std::vector<Log>& payload_logs,
                                                    double payload_mass,
                                                    const DynamicsFitOptions& options);

/// @throws InputError when a log does not match the robot or no joint has slip rows.
[[nodiscard]] DynamicsFitResult fit_dynamics(const RobotModel& model, const std::vector<Log>& logs,
                                             const DynamicsFitOptions& options);

/// One joint's rows of a prediction over time (block means of the slip rows), for plots.
struct PredictionSeries {
  std::vector<int> log;           ///< index into the logs predicted
  std::vector<double> t;          ///< s, the block's centre in its log's clock
  std::vector<double> measured;   ///< N·m, the drive torque's block mean
  std::vector<double> predicted;  ///< N·m, Y pi + friction
};

/// Per-joint prediction of `params` on `logs` (the same row preparation as the fit, with
/// `slip_speed`; options.exclude is not used, `exclude` is); with `series`, also every row over
/// time (one per joint).
[[nodiscard]] std::vector<JointPrediction> predict_dynamics(
    const RobotModel& model, const std::vector<Log>& logs, const DynamicsParameters& params,
    const DynamicsFitOptions& options, const Eigen::VectorXd& slip_speed,
    std::vector<PredictionSeries>* series = nullptr, const std::vector<TimeSegment>& exclude = {});

/// The velocity window chosen by 2-fold cross-validation over time: each log is cut at its middle
/// time, the fit made on one half of every log predicts the other half, and the other way round;
/// the score of a candidate is its geometric-mean held-out rms over joints and both folds, and
/// the shortest candidate whose score is within kWindowTolerance of the smallest wins. Each fold's
/// fit stops after at most `fold_iterations` Ceres iterations.
///
/// Why a tolerance: both halves of a log are the same kind of motion (of a designed periodic
/// trajectory, the same motion), so they cannot show the bias a wider window puts on q'' for
/// motions with other frequencies; a gain of a few per cent on them is no evidence that the wider
/// window predicts another motion better (docs/dynamics.md §3).
inline constexpr double kWindowTolerance = 0.03;

/// The shortest of `windows` whose score is finite and at most (1 + tolerance) times the smallest.
/// @pre windows.size() == scores.size(), not empty, the smallest score finite.
[[nodiscard]] double shortest_window_within(const std::vector<double>& windows,
                                            const std::vector<double>& scores, double tolerance);

struct VelocityWindowChoice {
  double window = 0.0;        ///< s, the winner
  std::vector<double> tried;  ///< s, the candidates
  std::vector<double> score;  ///< N·m, geometric-mean rms per candidate (inf: a fold failed)
};
/// @pre candidates not empty, each > 0. @throws InputError when no candidate can be fitted.
[[nodiscard]] VelocityWindowChoice choose_velocity_window(const RobotModel& model,
                                                          const std::vector<Log>& logs,
                                                          const DynamicsFitOptions& options,
                                                          const std::vector<double>& candidates,
                                                          int fold_iterations = 100);

}  // namespace ident
