#pragma once
// The observers over a whole recorded log (offline analysis, part of ident_offline): the
// momentum observer (momentum_observer.hpp) and the motor-side observer (motor_observer.hpp) fed
// every sample of a Log, with their residuals recorded. The per-cycle observers themselves do
// not depend on the log types, so that the runtime detector links without them.

#include <Eigen/Core>
#include <vector>

#include "ident/io/log.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/momentum_observer.hpp"
#include "ident/observe/motor_observer.hpp"

namespace ident {

/// An observer over a whole log.
struct ObserverRun {
  Eigen::MatrixXd r;          ///< n×N momentum residual, N·m (column k = sample k)
  std::vector<double> sigma;  ///< N energy residual, W
  /// n×N unfiltered estimate of u = beta - p', p' by the backward difference
  /// (p_k - p_{k-1}) / (t_k - t_{k-1}) (0 at the first sample): the K -> infinity limit of r, with
  /// no filter lag and all the noise. At rest (p = 0) it is beta = tau_m - g: the holding torque,
  /// used for breakaway peaks (static friction), where the lag of r would bias the estimate.
  Eigen::MatrixXd u_direct;
  Eigen::VectorXd gain;  ///< K per joint used, 1/s
  double max_gain_step = 0.0;
};

/// Runs MomentumObserver over every sample of `log` (q, dq, tau): the same numbers, bit for bit, as
/// feeding MomentumObserver::update sample by sample, with the per-sample dynamics evaluated in
/// parallel (ident/core/parallel.hpp; the result does not depend on the thread count).
/// @throws std::invalid_argument when the log's joint count is not the model's, or its time does
///         not increase (MomentumObserver::update's message).
[[nodiscard]] ObserverRun run_observer(const RobotModel& model, const Log& log,
                                       const ObserverOptions& options);
/// The same with `dq` and `tau` (n x N) in place of log.dq and log.tau (signals computed from the
/// log: a velocity from q, a torque with its spikes removed).
[[nodiscard]] ObserverRun run_observer(const RobotModel& model, const Log& log,
                                       const ObserverOptions& options, const Eigen::MatrixXd& dq,
                                       const Eigen::MatrixXd& tau);

/// MotorFrictionObserver over a whole log (q unused; dq, tau, tau_j). The result has the layout of
/// run_observer's: r = r_F; u_direct = tau_m - tau_J - B (dq_k - dq_{k-1}) / h_k (the K -> infinity
/// limit, no lag; tau_m - tau_J at the first sample and at rest: the holding friction, used for
/// breakaway peaks); sigma empty (there is no energy channel on the motor side).
/// @throws InputError "<log>: ..." naming the log when it has no tau_j<j> columns;
///         std::invalid_argument for size mismatches.
[[nodiscard]] ObserverRun run_motor_observer(const Eigen::VectorXd& armature, const Log& log,
                                             const ObserverOptions& options);
/// The same with `dq` and `tau_m` (n x N) in place of log.dq and log.tau.
[[nodiscard]] ObserverRun run_motor_observer(const Eigen::VectorXd& armature, const Log& log,
                                             const ObserverOptions& options,
                                             const Eigen::MatrixXd& dq,
                                             const Eigen::MatrixXd& tau_m);

}  // namespace ident
