#pragma once
// fit_friction(): logs -> friction parameters (docs/theory.md §5-8), the core of `ident friction`.
//
// Per log: momentum observer (r), regions (stick / breakaway / slip, with the holding sign
// s = sgn(r), the observer's own estimate), breakaway events. Per joint, one streaming fit over
// all logs (rows in log order, the observer and the regressor filter restarted for each log):
//
//   filtered (default):  F[W] theta = r,  F = the observer's own discrete filter (filter.hpp),
//                        applied to every regressor column from zero at each log's start, so the
//                        observer lag is modelled, not fitted around. Holds exactly in continuous
//                        time; in discrete time up to the quadrature of p' (O(K h^2)).
//   plain:               W theta = r; the first warmup_periods / K seconds of each log are skipped
//                        (the observer's start transient). Biased where dq changes fast.
//
// Least squares: StreamingLeastSquares (block QR, column scaling; rank, condition, standard
// errors). Huber / Cauchy: Ceres from the LS solution, scale = 1.4826 MAD of the LS residuals
// (robust.hpp); these keep the rows in memory (m+1 doubles per sample and joint).
//
// Samples at rest (stick and breakaway, |dq| < eps): the friction there is the HOLDING torque,
// anything up to tau_s, not a law of dq. RestSamples::kMeasured (default) moves it to the known
// side: the lag-free estimate u_direct (= tau_m - g at rest, ObserverRun) enters as a known input,
// filtered like the rest, and the regressor row is zero there:
//     F[W_slip] theta = r - F[w_rest u_direct]
// so only the slip law is fitted and nothing is averaged over holding torques. kModel fits the
// paper's Eq. 20 (docs/theory.md §7) as printed (w1 tau_c sgn(tau_h), w2 tau_s sgn(tau_h)): a
// position-controlled joint at rest holds less than tau_c on average, and tau_c is pulled down by
// it (measured in tests/fit/test_friction_fit.cpp). With the plain regressor, kMeasured skips the
// rest samples.
//
// Static friction: NOT the LS coefficient of the breakaway column (that is the MEAN holding torque
// over the breakaway samples, well below tau_s); it is the mean over the breakaway events of the
// lag-free holding torque just before the joint broke away (BreakawayEvent::peak_direct),
// stderr = standard deviation / sqrt(events). An event whose holding torque never pointed along
// the starting motion (peak_direct <= 0: the breakaway fell between samples) is not used, and a
// note says so; fit.breakaway_events counts the events used.
//
// Identifiability (per parameter; an unidentifiable one is NaN with a reason, never a number):
//   - joint never moved (fewer than min_support slip samples): every parameter;
//   - symmetric models with one direction only (fewer than min_support slip samples in the other
//     direction): the slip parameters (a symmetric law cannot be told from a one-sided one);
//   - asymmetric: a side without min_support slip samples: that side's parameters;
//   - no breakaway events (in that direction for asymmetric): static;
//   - a column that is linearly dependent on the others on this data (rank test): that column.
//
// Terms (FrictionFitOptions::terms; docs/identification.md "Friction that changes"): the rows are
// the term-aware friction_regressor's at each sample's temperature (log.temperature, NaN: T_ref)
// and transmitted torque tau_l (sensorless: the observer's drive torque minus r; torque sensor:
// tau_J), filtered like the rest. T_ref per joint: the option's value or the mean temperature of
// the fit samples rounded to 0.1 °C. Identifiability adds: temperature.* when the fit samples
// span less than min_temperature_spread °C; stribeck.velocity when no candidate v_s solves.
//   - temperature, static friction: the breakaway events' holding torques regressed on their
//     temperatures (intercept tau_s(T_ref), slope temperature.static; >= 3 events spanning
//     min_temperature_spread, else temperature.static not identifiable and tau_s as without).
//   - stribeck: v_s from a profile over stribeck_grid log-spaced candidates, all accumulated in
//     one extra pass (extra columns F[sgn(dq) e(v_g)]), each candidate's residual from the same
//     QR, refined by a parabola in ln v_s (stderr from its curvature); delta fixed at 2; then the
//     model's pass at that v_s. static is then the Stribeck peak fitted from the slip rows, and
//     the events' estimate goes to JointFitDetail::static_events and a note.

#include <Eigen/Core>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "ident/observe/despike.hpp"  // despike(), used on the drive torque
#include "ident/observe/friction_yaml.hpp"
#include "ident/fit/least_squares.hpp"
#include "ident/fit/robust.hpp"
#include "ident/io/log.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/friction_model.hpp"
#include "ident/observe/fit_method.hpp"
#include "ident/observe/friction_source.hpp"
#include "ident/observe/regressor_kind.hpp"
#include "ident/fit/rest_samples.hpp"
#include "ident/observe/velocity_source.hpp"
#include "ident/observe/momentum_observer.hpp"
#include "ident/observe/observer_run.hpp"
#include "ident/observe/regions.hpp"
#include "ident/observe/velocity.hpp"  // smoothed_velocity(), velocity_log(), velocity_resolution()

namespace ident {

/// The velocity the observer's momentum uses for `log` (the logged dq for kLogged or fewer than 3
/// samples). kLagCorrected (lag_corrected_velocity(), observe/velocity.hpp) writes the lags it
/// measured into *note (when note is not null).
[[nodiscard]] Eigen::MatrixXd observer_velocity(const Log& log, ObserverVelocity kind,
                                                std::string* note = nullptr);
/// Where the observed friction torque comes from (docs/theory.md §11):
///   kSensorless:   the momentum observer on the drive torque, r -> u = tau_f (+ model error);
///                  needs the rigid-body model (robot.yaml + URDF).
///   kTorqueSensor: the motor-side observer on tau_m - tau_J (observe/motor_observer.hpp),
///                  r_F -> tau_f; needs tau_j<j> columns in every log and only the armature B of
///                  robot.yaml: no mass, gravity or Coriolis term enters. Regions, regressor, fits
///                  and static friction are the same as for kSensorless.
/// (FrictionSource, fit/friction_source.hpp)

/// A time interval [t0, t1] (s, in the log's own clock) left out of the fit (the observer still
/// runs through it). log = 0-based index into the logs, or -1 for every log.
struct TimeSegment {
  int log = -1;
  double t0 = 0.0;
  double t1 = 0.0;
};

struct FrictionFitOptions {
  FrictionModelType model = FrictionModelType::kPaper;
  /// Optional terms on top of `model` (friction_model.hpp; `--terms`). temperature needs
  /// temp<j> columns in the logs; load uses the transmitted torque tau_l = tau - r (sensorless)
  /// or tau_J (torque sensor).
  FrictionTerms terms;
  /// T_ref, °C, of the temperature term; NaN: per joint, the mean temperature of its fit samples.
  double reference_temperature = std::numeric_limits<double>::quiet_NaN();
  FitMethod method = FitMethod::kLeastSquares;
  RegressorKind regressor = RegressorKind::kFiltered;
  bool offset = false;  ///< add a constant column (model error, not friction)
  RestSamples rest = RestSamples::kMeasured;
  FrictionSource source = FrictionSource::kSensorless;
  ObserverOptions observer;  ///< K (one or per joint), discretization
  ObserverVelocity observer_velocity = ObserverVelocity::kFromPositions;
  RegressorVelocity regressor_velocity = RegressorVelocity::kFromPositions;
  double velocity_window = 0.005;  ///< s, span of RegressorVelocity::kFromPositions' difference
  Eigen::VectorXd deadband;        ///< eps per joint (size n or 1), rad/s; empty: estimate
  DeadbandOptions deadband_estimation;
  double lookahead = 0.1;  ///< s, breakaway look-ahead without dq_des (RegionOptions)
  BreakawayOptions breakaway;
  std::vector<TimeSegment> exclude;
  /// Leave out, per joint, the segments where the fit's residual jumps above auto_exclude_sigma x
  /// its robust scale (1.4826 MAD within its speed band, 8 bands of |dq|), widened by 3 / K, and
  /// refit; nothing is left out when that would be more than auto_exclude_max_fraction of the rows.
  /// A note lists the segments either way.
  bool auto_exclude = false;
  double auto_exclude_sigma = 6.0;
  double auto_exclude_max_fraction = 0.2;
  /// Remove single-sample spikes from the drive torque before the observer (despike()).
  bool despike = true;
  double despike_threshold = 8.0;
  std::size_t min_support = 20;  ///< slip samples (per direction) a parameter set needs
  /// Temperature term: a joint whose fit samples span fewer °C leaves its temperature
  /// coefficients not identifiable (a slope needs a spread).
  double min_temperature_spread = 2.0;
  /// Stribeck term: the candidate v_s of the profile (header), log-spaced from
  /// max(stribeck_min_velocity, eps) to stribeck_max_velocity, rad/s (eps: the deadband).
  int stribeck_grid = 16;
  double stribeck_min_velocity = 1e-3;
  double stribeck_max_velocity = 0.5;
  double warmup_periods = 5.0;   ///< plain regressor: skip the first warmup_periods / K s
  double rank_tolerance = 1e-9;  ///< relative, on the column-scaled regressor
  RobustOptions robust;          ///< loss is set from `method`; scale/tuning/iterations
};

struct JointFitDetail {
  LeastSquaresSolution ls;  ///< always computed (the robust start)
  bool robust_used = false;
  RobustSolution robust;  ///< when method is huber or cauchy
  Eigen::VectorXd theta;  ///< the final theta (method's), NaN where not identifiable
  Eigen::VectorXd standard_error;
  std::vector<BreakawayEvent> events;  ///< this joint's events over all logs (also unused ones)
  /// The mean holding torque over the breakaway samples, sgn(r) u_direct (what LS of the breakaway
  /// column gives): 1 value (symmetric) or 2 (+, -). With RestSamples::kModel, the LS coefficient.
  Eigen::VectorXd static_ls;
  std::size_t slip_positive = 0, slip_negative = 0, stick = 0, breakaway = 0;  ///< rows by region
  double rms = 0.0, r2 = 0.0;                                                  ///< of the final fit
  std::vector<TimeSegment> auto_excluded;  ///< --auto-exclude's segments (log 0-based, t0, t1 in s)
  /// Terms: the nonlinear shape used (v_s, delta per side, T_ref), the stderr of v_s (rad/s,
  /// from the profile's curvature), the profile itself ((v_s, rms) per candidate), the range of
  /// the fit samples' temperatures (°C, NaN: none).
  JointFrictionParameters shape;
  double stribeck_velocity_se = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::pair<double, double>> stribeck_profile;
  double temperature_min = std::numeric_limits<double>::quiet_NaN();
  double temperature_max = std::numeric_limits<double>::quiet_NaN();
  /// With the Stribeck term, static friction is the curve's peak fitted from slip; the breakaway
  /// events' estimate (the rule without the term) per side, for comparison (NaN: no events).
  Eigen::VectorXd static_events;
};

struct FrictionFitResult {
  FrictionFile file;  ///< ready for write_friction_yaml (file.robot left empty)
  std::vector<JointFitDetail> joints;
  bool deadband_estimated = false;
  DeadbandEstimate deadband;       ///< when estimated
  std::vector<std::string> notes;  ///< things a user should know (gaps, Euler stability, ...)
};

/// Fits one friction model to every joint over all `logs` (each with the model's joint count).
/// @throws InputError when a log does not match the robot or an option is unusable
///         (message names the log or the option).
[[nodiscard]] FrictionFitResult fit_friction(const RobotModel& model, const std::vector<Log>& logs,
                                             const FrictionFitOptions& options);

/// Parses "t0:t1" (every log) or "k:t0:t1" (log k, 1-based) into a TimeSegment.
/// @throws InputError "--exclude 'text': ..." when malformed or t1 <= t0.
[[nodiscard]] TimeSegment parse_time_segment(const std::string& text);

}  // namespace ident
