#pragma once
// Friction regions per joint and sample (docs/theory.md §6): stick / breakaway / slip, the velocity
// deadband eps they depend on, and the breakaway events that carry the static friction.
//
//   slip       |dq| >= eps
//   stick      |dq| <  eps and the joint is not commanded to move
//   breakaway  |dq| <  eps and the joint is commanded to move:
//              with dq_des logged: |dq_des| > RegionOptions::desired_zero;
//              without: look ahead in the log, |dq| >= eps is reached within
//              RegionOptions::lookahead seconds (an offline-only rule).
//
// Deadband estimate (when eps is not given): for each joint, the standstill samples are those
// whose centred window of DeadbandOptions::window seconds has a range of q (max - min) of at most
// DeadbandOptions::q_range; eps = max(floor, factor * quantile(|dq| over standstill samples)).
// The quantile is robust to the few samples where a joint starts or stops inside the window.

#include <Eigen/Core>
#include <functional>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ident/io/log.hpp"
#include "ident/observe/friction_model.hpp"

namespace ident {

struct DeadbandOptions {
  double window = 0.5;     ///< s, standstill window (centred on the sample)
  double q_range = 5e-4;   ///< rad, largest range of q inside a standstill window
  double quantile = 0.99;  ///< of |dq| over the standstill samples
  double factor = 1.5;     ///< eps = factor * that quantile ...
  double floor = 1e-3;     ///< ... but at least this, rad/s (noise-free data has |dq| = 0 at rest)
};

struct DeadbandEstimate {
  Eigen::VectorXd eps;                  ///< per joint, rad/s
  std::vector<std::size_t> standstill;  ///< standstill samples per joint (all logs)
  Eigen::VectorXd quantile;             ///< the |dq| quantile per joint (NaN: no standstill)
};

/// Estimates eps per joint from the standstill samples of all `logs` (pooled).
/// A joint without standstill samples gets `floor` (standstill[j] == 0 says so).
/// @pre every log has the same n_joints >= 1 (std::invalid_argument).
[[nodiscard]] DeadbandEstimate estimate_deadband(const std::vector<const Log*>& logs,
                                                 const DeadbandOptions& options);

struct RegionOptions {
  Eigen::VectorXd eps;     ///< deadband per joint, rad/s (size n)
  double lookahead = 0.1;  ///< s, without dq_des: rest followed by motion within this is breakaway
  double desired_zero = 1e-6;  ///< rad/s, |dq_des| above this counts as commanded motion
  bool use_dq_des = true;      ///< use dq_des when the log has it (else: look-ahead)
};

/// Regions of every joint at every sample, n×N, column k = sample k.
struct RegionMap {
  int n = 0;
  std::size_t samples = 0;
  std::vector<Region> data;  ///< column-major: data[k * n + j]
  [[nodiscard]] Region at(int joint, std::size_t k) const {
    return data[k * static_cast<std::size_t>(n) + static_cast<std::size_t>(joint)];
  }
};

/// @throws std::invalid_argument when options.eps.size() != log.n_joints ("expected n, got m").
[[nodiscard]] RegionMap classify_regions(const Log& log, const RegionOptions& options);

/// Fills the velocity of samples [k0, k0 + nb) (n x nb, sized by the callee).
using VelocityColumns = std::function<void(Eigen::Index k0, Eigen::Index nb, Eigen::MatrixXd& dq)>;
/// classify_regions with the velocity from `velocity`, `block` samples at a time, in place of
/// log.dq (log gives t and dq_des): the same map as classify_regions on a log with that dq,
/// without an n x N velocity matrix.
[[nodiscard]] RegionMap classify_regions(const Log& log, const RegionOptions& options,
                                         const VelocityColumns& velocity, Eigen::Index block);

/// A breakaway from rest: joint `joint` (0-based) rests (|dq| < eps) for at least
/// BreakawayOptions::min_rest seconds and then slips from sample `sample` on.
struct BreakawayEvent {
  int joint = 0;
  std::size_t sample = 0;      ///< first slip sample
  double t = 0.0;              ///< its time, s
  double direction = 0.0;      ///< sgn(dq) of the motion that starts, +-1
  double rest = 0.0;           ///< s at rest before it
  std::size_t rest_start = 0;  ///< first sample of that rest
  /// The static friction estimate of this event, N·m (NaN when the rest before it is too short
  /// for the fit): the holding torque direction * u_direct at the end of its ramp. A robust
  /// (Huber) polynomial of degree BreakawayOptions::ramp_degree is fitted over ramp_window of rest
  /// samples ending ramp_lookback before the first slip sample, then extended one rest sample at
  /// a time while the samples continue the ramp (not more than 3 robust sigma below it); the first
  /// one that falls below has already slipped. The value is the fit at the last sample taken in.
  /// Why a fit and not the largest sample: u_direct differentiates the momentum, its noise is
  /// spiky (encoder steps of the other joints), and the largest of 50 noisy samples is biased up
  /// by 2-3 sigma (that estimator, peak_direct: +40 to +135 % on the simulated arms). Why the
  /// extension test: the joint breaks away 1-6 ms before its velocity leaves the deadband at
  /// 1 kHz (the last rest samples already show the slip friction), within the last sample period
  /// at 100 Hz (docs/identification.md).
  double hold_ramp = 0.0;
  /// max of direction * u_direct over the REST samples in [t - pre_window, t): the largest
  /// holding torque sample before the joint broke away. N·m; reported for comparison (biased up
  /// by the noise, see hold_ramp).
  double peak_direct = 0.0;
  /// max of direction * r over [t - pre_window, t + lag_periods / K]: what the lagging observer
  /// shows (lower than the real peak, by the filter). N·m; reported for comparison.
  double peak_observer = 0.0;
};

struct BreakawayOptions {
  double min_rest = 0.2;      ///< s at rest before an event (excludes velocity reversals)
  double pre_window = 0.05;   ///< s before the first slip sample searched for the peak
  double lag_periods = 3.0;   ///< peak_observer searches up to lag_periods / K after the start
  double ramp_window = 0.04;  ///< s of rest samples fitted for hold_ramp (chosen on seeds 301-304,
                              ///< docs/identification.md) ...
  int ramp_min_samples = 8;   ///< ... but at least this many samples (low-rate logs)
  int ramp_degree =
      2;  ///< polynomial degree of the ramp fit (the PD's holding torque rises ~quadratically)
  double ramp_lookback =
      0.008;  ///< s: the ramp is first fitted up to this before the first slip sample,
              ///< then extended sample by sample while the samples continue it
  double ramp_extrapolate_period =
      0.008;  ///< s: with sample periods at least this long and no drop
              ///< seen, the ramp is read half a period past the last rest
              ///< sample (the breakaway fell inside that period)
};

/// Breakaway events of every joint in one log. `u_direct` and `r` are n×N (ObserverRun); `gain`
/// is K per joint. Events are in time order per joint, joints in order.
/// The end of the holding torque's ramp (BreakawayEvent::hold_ramp) for a breakaway whose first
/// slip sample is k, the rest starting at rest_start: u[i - offset] is the holding torque (N·m,
/// the observer's sign) at sample i for i in [offset, k), offset <= holding_ramp_begin() (any
/// offset <= rest_start is). NaN when the rest is too short for the fit, or when u does not reach
/// back to holding_ramp_begin().
[[nodiscard]] double holding_ramp_end(const std::vector<double>& t, const double* u,
                                      std::size_t offset, std::size_t rest_start, std::size_t k,
                                      double direction, const BreakawayOptions& options);

/// The first sample holding_ramp_end() reads (k when the rest is too short for the fit).
[[nodiscard]] std::size_t holding_ramp_begin(const std::vector<double>& t, std::size_t rest_start,
                                             std::size_t k, const BreakawayOptions& options);

/// A breakaway event before its values: where it is (joint, sample, t, direction, rest,
/// rest_start set) and the samples its values read: u_direct over [u_begin, sample), r over
/// [r_begin, r_end), of its joint. find_breakaway_events() is breakaway_windows() then
/// finish_breakaway() on each; the two steps let a streamed run keep only these samples.
struct BreakawayWindow {
  BreakawayEvent event;
  std::size_t u_begin = 0;
  std::size_t r_begin = 0, r_end = 0;
};

/// The events of every joint of `log` from its regions (what find_breakaway_events finds, in its
/// order), without their values. @throws as find_breakaway_events for the sizes.
[[nodiscard]] std::vector<BreakawayWindow> breakaway_windows(const Log& log,
                                                             const RegionMap& regions,
                                                             const Eigen::VectorXd& gain,
                                                             const BreakawayOptions& options);

/// The event of `w` with its values: u[i] = u_direct at sample u_begin + i, r[i] = r at sample
/// r_begin + i (its joint's); t the log's times.
[[nodiscard]] BreakawayEvent finish_breakaway(const BreakawayWindow& w,
                                              const std::vector<double>& t, const double* u,
                                              const double* r, const BreakawayOptions& options);

[[nodiscard]] std::vector<BreakawayEvent> find_breakaway_events(
    const Log& log, const RegionMap& regions, const Eigen::MatrixXd& u_direct,
    const Eigen::MatrixXd& r, const Eigen::VectorXd& gain, const BreakawayOptions& options);

}  // namespace ident
