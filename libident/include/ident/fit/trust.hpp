#pragma once
// Trust checks of a friction model: whether its parameters and its validation metrics mean what
// they seem to, per joint (docs/identification.md "Trust"). Separate from identifiability: a
// parameter is identifiable (FrictionFitInfo::identifiable) when the data determine it (support,
// rank); it is trusted when, in addition, no check below finds it implausible or unsupported.
//
// Checks on the parameters (assess_friction), per joint and side:
//   kStaticBelowCoulomb   tau_s < tau_c - k sigma (sigma of the difference, standard errors
//                         combined; 0 where unknown, and 0 with fewer than min_breakaway_events
//                         events, whose standard deviation is itself not known). Breakaway needs at
//                         least the slip friction at zero speed: a static estimate below Coulomb
//                         was not measured where the joint broke away (sampling, or a holding
//                         torque the drive shared).
//   kFewBreakawayEvents   fewer than min_breakaway_events events behind tau_s. Its 1-sigma is the
//                         event-to-event scatter / sqrt(events); at the scatter measured on the
//                         real UR10e and the simulated arms (0.1-0.5 tau_s, typically 0.3) ten
//                         events give about 0.1 tau_s, two give about 0.2.
//   kSlipNotMonotonic     the slip law |tau_f|(|dq|) falls, by more than monotonic_tolerance of
//                         its largest value, somewhere over the speeds the data cover
//                         [eps, speed_seen] (either direction). Friction in slip does not
//                         decrease with speed above the deadband in these models; a fit that
//                         does is fitting something else (model error, a poorly spread speed
//                         range).
//   kBeyondData           the law between the fastest data (speed_seen) and the joint's velocity
//                         limit, where the runtime will evaluate it, falls (as above) or exceeds
//                         extrapolation_ratio x its tangent continuation from speed_seen: the
//                         dq^3 and dq|dq| terms are then set by the data's edge and blow up or
//                         bend over outside it.
// Checks on one log's metrics (assess_metrics), per joint:
//   kNoMotion             fewer than min_moving_samples samples with |dq| >= eps: at rest the
//                         friction is whatever holding torque the drive leaves (up to tau_s),
//                         which no slip law predicts, so R² there is not a measure of the model
//                         (the rest-only UR10e validation logs give R² down to -1100).
//   kBeyondData           the log reaches speeds above fit_speed (the fit's speed_seen) by more
//                         than 10 %: the prediction there is an extrapolation of the slip law.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ident/fit/evaluate.hpp"
#include "ident/io/log.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/friction_yaml.hpp"

namespace ident {

enum class TrustCheck : std::uint8_t {
  kStaticBelowCoulomb,
  kFewBreakawayEvents,
  kSlipNotMonotonic,
  kBeyondData,
  kNoMotion,
};

/// "static_below_coulomb", "few_breakaway_events", "slip_not_monotonic", "beyond_data",
/// "no_motion" (the names metrics.yaml writes).
[[nodiscard]] const char* to_string(TrustCheck check);

struct TrustFlag {
  TrustCheck check = TrustCheck::kNoMotion;
  std::string parameter;  ///< "static", "b1..b3", "r2"; prefixed "positive." / "negative."
  std::string message;    ///< one line with the numbers and what would be needed
};

struct JointTrust {
  std::vector<TrustFlag> flags;
  [[nodiscard]] bool trusted() const { return flags.empty(); }
  [[nodiscard]] bool has(TrustCheck check) const;
};

struct TrustOptions {
  std::size_t min_breakaway_events = 10;
  double static_sigma = 2.0;            ///< k of kStaticBelowCoulomb
  double speed_quantile = 0.999;        ///< speeds_seen: the fastest 0.1 % count as outliers
  double monotonic_tolerance = 0.02;    ///< fraction of the law's largest |tau_f| on the range
  double extrapolation_ratio = 2.0;     ///< kBeyondData, against the tangent continuation
  std::size_t min_moving_samples = 20;  ///< kNoMotion; = FrictionFitOptions::min_support
};

/// Per joint, the speed_quantile quantile of |dq| over every sample of `logs` (rad/s; 0 without
/// samples). @pre every log has the same joint count (std::invalid_argument).
[[nodiscard]] Eigen::VectorXd speeds_seen(const std::vector<const Log*>& logs,
                                          double quantile = 0.999);

/// Per joint the URDF velocity limit, rad/s (NaN where the URDF gives none).
[[nodiscard]] Eigen::VectorXd velocity_limits(const RobotModel& model);

/// The parameter checks, per joint of `file`. speed_seen: per joint, the fastest speed of the
/// data (speeds_seen; <= eps skips the speed checks of that joint). speed_limit: per joint, where
/// kBeyondData looks up to (NaN, or an empty vector: no kBeyondData). Parameters that are NaN
/// (not identifiable) are not checked: identifiability already reports them.
/// @throws std::invalid_argument when speed_seen or a non-empty speed_limit has another size.
[[nodiscard]] std::vector<JointTrust> assess_friction(const FrictionFile& file,
                                                      const Eigen::VectorXd& speed_seen,
                                                      const Eigen::VectorXd& speed_limit,
                                                      const TrustOptions& options = {});

/// The metric checks of one log, per joint. log_speed: this log's speeds_seen; fit_speed: the
/// fit's (empty: no kBeyondData).
[[nodiscard]] std::vector<JointTrust> assess_metrics(const FrictionEvaluation& evaluation,
                                                     const Eigen::VectorXd& log_speed,
                                                     const Eigen::VectorXd& fit_speed,
                                                     const TrustOptions& options = {});

}  // namespace ident
