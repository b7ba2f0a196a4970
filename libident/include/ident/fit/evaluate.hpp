#pragma once
// How well a friction model predicts the observer residual of a log (validation, `--metrics`).
//
// The log runs through the observer with the file's gains and discretization (r, observed) and
// the friction model is evaluated at every sample with the RUNTIME rules of docs/theory.md §6:
//   region from |dq| vs the file's eps and dq_des (or the look-ahead offline);
//   holding sign s = sgn(dq) of the last slip sample (kept through stick), at breakaway the sign
//   of the motion about to start (sgn(dq_des), or of the next slip sample's dq offline);
//   unidentified (NaN) parameters count as 0.
// With the file's terms (friction_model.hpp) each sample's input also carries the joint
// temperature (log.temperature; no column or a NaN cell: T_ref, with a note) and the transmitted
// torque tau_l as at the fit (the drive torque minus r; torque sensor: tau_J).
// The prediction is compared filtered, F[tau_f_model] vs r (F = the observer's own filter, so
// the lag is the same on both sides), joint by joint:
//   rms = sqrt(mean e^2), e = prediction - r        N·m
//   nrmse = rms / sqrt(mean r^2)                    (error relative to the residual's size)
//   r2 = 1 - sum e^2 / sum (r - mean r)^2           (share of the residual's variance explained)
//   max_error = max |e|                             N·m

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "ident/observe/friction_yaml.hpp"
#include "ident/io/log.hpp"
#include "ident/model/robot_model.hpp"

namespace ident {

struct ResidualMetrics {
  std::size_t samples = 0;
  double rms = 0.0;
  double nrmse = 0.0;
  double r2 = 0.0;
  double max_error = 0.0;
};

/// Per joint: over all scored samples, and split into moving (|dq| >= eps) and at rest. At rest
/// the friction holds whatever the drive leaves it (up to tau_s), which no friction law predicts:
/// expect `rest` to be much worse than `moving` on real data.
struct JointMetrics {
  ResidualMetrics all, moving, rest;
};

struct EvaluateOptions {
  double lookahead = 0.1;       ///< s, as RegionOptions::lookahead
  double warmup_periods = 5.0;  ///< the first warmup_periods / K s are not scored (observer start)
};

struct FrictionEvaluation {
  std::vector<JointMetrics> joints;
  Eigen::MatrixXd observed;        ///< n×N, r
  Eigen::MatrixXd predicted;       ///< n×N, F[tau_f_model]
  std::vector<std::string> notes;  ///< e.g. a temperature term evaluated without temperatures
};

/// @throws InputError when the log or the file does not match the robot (joint count).
[[nodiscard]] FrictionEvaluation evaluate_friction(const RobotModel& model,
                                                   const FrictionFile& friction, const Log& log,
                                                   const EvaluateOptions& options = {});

}  // namespace ident
