#pragma once
// The residual envelope of the fit logs (friction.yaml `envelope:`, docs/identification.md
// "Residual envelope"): what a collision-free run of this arm looks like to the runtime detector.
//
// The residual is the detector's own (runtime/detector.hpp), recomputed offline per log:
//   r        momentum observer on the logged q, dq and drive torque (torque sampled), with the
//            file's observer_gain and discretization (exact when absent)
//   tau_ext  = r - F[tau_f_model]   in slip (|dq| >= eps): F the observer's filter over the real
//                                   steps, tau_f_model = runtime_friction (kept stick sign,
//                                   sgn(dq_des) at breakaway)
//            = r - clip(r, -tau_s-, tau_s+)   not slipping (|dq| < eps): the part beyond the
//                                   static friction; the filter continues from the clipped value
// The first sample of every log is not counted (the detector marks it not valid). A step longer
// than max_step is a gap, where the detector restarts its observer: the log is cut there, and the
// kConfirmSamples samples after the gap (flagged by the detector) are not counted either. The
// detector's other faults (non-finite, saturated, implausible velocity) are not replayed: the fit
// logs are read without them.
//
// Unresolved stops (runtime::CalibrationScreen, runtime/detector_config.hpp: a velocity step
// within one sample that brakes the joint, far beyond the joint's own steps) are left out with the
// observer's 3/K tail, on every joint, before everything below (EnvelopeOptions::stops).
//
// Per joint, from the samples of every log:
//   rest     quantile q of |tau_ext| over the samples with |dq| < eps (the file's deadband);
//   moving   quantile q of |tau_ext| per speed bin of |dq| >= eps. Bins: geometric edges
//            eps * bin_ratio^i up to the largest |dq| seen, merged from the slow end until each
//            holds at least min_tail / (1 - q) samples (so that at least min_tail samples lie
//            above its quantile); a short last bin joins the one before. Fewer moving samples than
//            that: one bin, whose quantile is then (close to) its largest value.
// Quantile q of N values: the ceil(q N)-th smallest (the smallest bound that at least q N of them
// do not exceed).
//
// Screening (robustness): a contact in a fit log would set the bound of its bin, because its
// samples (50-300 ms, plus the observer's 3/K tail) are a larger share of one bin than 1 - q. So
// before the quantiles, runs of consecutive samples where |tau_ext| exceeds screen_sigma robust
// sigmas of its class (1.4826 x median |tau_ext| of the rest samples or of the speed bin, never
// less than that of all the joint's moving samples) are left out, widened by 3/K on both sides
// (the observer's tail), as the fit's --auto-exclude does (friction_fit.hpp). In motion a run
// must last screen_min_run / K: a contact's torque passes the observer's low-pass and holds the
// residual up for about its own duration, while a one-sample velocity glitch moves r (through
// p = M dq) for that sample only, and the detector will meet such glitches again. At rest any run
// counts: the residual there is a dead zone (zero inside the static friction), and a contact
// shows only for the part of it that goes beyond, which can be a sample or two. A run is left out
// only when its peak exceeds screen_ratio x the quantile q of its class without any such run: a
// rare excursion of the size of the bound is the arm's own (on the real UR10e, stops that go a
// little beyond the wrists' static friction), and one that does not stand out can raise the bound
// by at most that ratio. When the runs would leave out more than screen_max_fraction of a joint's
// samples they are the model's normal behaviour, not contacts: nothing is left out for that
// joint.

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "ident/fit/friction_fit.hpp"
#include "ident/io/log.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/friction_yaml.hpp"
#include "ident/runtime/detector_config.hpp"

namespace ident {

struct EnvelopeOptions {
  double quantile = 0.999;  ///< in (0, 1]
  double bin_ratio = 2.0;   ///< > 1: ratio of consecutive speed-bin edges
  double min_tail = 5.0;    ///< > 0: samples expected above each bin's quantile (sets bin size)
  bool screen = true;       ///< leave out contact-like runs (header comment)
  double screen_sigma = 8.0;
  double screen_max_fraction = 0.02;
  double screen_min_run = 0.5;  ///< in units of 1/K: shorter runs in motion stay in
  double screen_ratio = 2.0;    ///< a run's peak over the bulk's bound to be left out
  double max_step = 0.05;       ///< s, DetectorConfig::max_step: a longer step is a gap
  /// s in the deadband before a sample counts as at rest (DetectorConfig::rest_settle; < 0:
  /// 3/K of the joint's gain): the detector applies the rest bound only then.
  double rest_settle = -1.0;
  /// Unresolved stops left out before everything else (runtime::CalibrationScreen; its
  /// settle_time and edge_time are not used here).
  runtime::CalibrationScreen stops;
  /// Segments left out as in the fit (log -1: every log; else the 0-based log index).
  std::vector<TimeSegment> exclude;
};

struct EnvelopeResult {
  std::vector<ResidualEnvelope> joints;
  Eigen::VectorXd max_rest, max_moving;  ///< per joint, largest |tau_ext| (before screening)
  std::vector<std::size_t> screened;     ///< per joint, samples left out by the screening
  std::size_t stops = 0;                 ///< unresolved stops found (EnvelopeOptions::stops)
  std::size_t stop_samples = 0;          ///< samples they left out (every joint)
  std::vector<std::string> notes;
};

/// tau_ext of `log` as the runtime detector computes it (header comment), n×N, N·m. Column 0 is 0.
/// @throws InputError when the log or the file does not match the robot (joint count).
[[nodiscard]] Eigen::MatrixXd detector_residual(const RobotModel& model,
                                                const FrictionFile& friction, const Log& log);

/// The envelope per joint over `logs` (header comment). Allocates; O(N log N) per joint.
/// @throws std::invalid_argument for options out of range; InputError as detector_residual.
[[nodiscard]] EnvelopeResult residual_envelope(const RobotModel& model,
                                               const FrictionFile& friction,
                                               const std::vector<const Log*>& logs,
                                               const EnvelopeOptions& options = {});

/// Quantile q of `values` (the ceil(q N)-th smallest; NaN when empty). Reorders `values`.
[[nodiscard]] double envelope_quantile(std::vector<double>& values, double q);

}  // namespace ident
