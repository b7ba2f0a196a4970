#pragma once
// The observers over a whole recorded log (offline analysis, part of ident_offline): the
// momentum observer (momentum_observer.hpp) and the motor-side observer (motor_observer.hpp) fed
// every sample of a Log, with their residuals recorded. The per-cycle observers themselves do
// not depend on the log types, so that the runtime detector links without them.

#include <Eigen/Core>
#include <functional>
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

/// One block of an observer's run over a log (stream_observer): samples [k0, k0 + r.cols()).
struct ObserverBlock {
  Eigen::Index k0 = 0;
  Eigen::MatrixXd dq, tau;    ///< n x nb, the observer's inputs of the block (ObserverInput's)
  Eigen::MatrixXd r;          ///< n x nb momentum residual, N·m
  Eigen::MatrixXd u_direct;   ///< n x nb, as ObserverRun::u_direct
  std::vector<double> sigma;  ///< nb energy residual, W (empty for the motor-side observer)
  Eigen::VectorXd gain;       ///< K per joint used, 1/s
};

/// Fills the observer's velocity and drive torque of samples [k0, k0 + nb) (each n x nb, sized).
using ObserverInput = std::function<void(Eigen::Index k0, Eigen::Index nb, Eigen::MatrixXd& dq,
                                         Eigen::MatrixXd& tau)>;
/// Receives each block, in sample order; the block's storage is reused for the next one.
using ObserverSink = std::function<void(const ObserverBlock&)>;

/// Samples per block of the streamed runs: the per-sample dynamics of a block are evaluated in
/// parallel, then the recursion runs over it in order while the other threads wait. Few, long
/// blocks keep that waiting (OpenMP's threads spin a while before they sleep) short against the
/// work: 65536 samples are ~10 blocks per 10 min at 1 kHz, ~7 MB of buffers for 6 joints.
constexpr Eigen::Index kObserverBlock = 65536;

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

/// Samples [begin, end) of a log; end < 0: to the log's end.
struct SampleRange {
  Eigen::Index begin = 0;
  Eigen::Index end = -1;
};

/// run_observer without its n x N matrices: the log's t and q, the velocity and torque that
/// `input` gives block by block, each block's result to `sink` (bit-identical to run_observer's
/// columns on the same inputs, for any block size and thread count). Returns the largest K h.
/// `range`: only those samples, the observer starting at range.begin as if the log began there
/// (a restart after a gap); block and input indices stay the log's.
/// @throws as run_observer, and std::invalid_argument for a range outside the log.
double stream_observer(const RobotModel& model, const Log& log, const ObserverOptions& options,
                       const ObserverInput& input, const ObserverSink& sink,
                       Eigen::Index block = kObserverBlock, SampleRange range = {});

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

/// run_motor_observer block by block, as stream_observer (log.tau_j per sample from the log).
double stream_motor_observer(const Eigen::VectorXd& armature, const Log& log,
                             const ObserverOptions& options, const ObserverInput& input,
                             const ObserverSink& sink, Eigen::Index block = kObserverBlock);

}  // namespace ident
