#pragma once
// The metrics of a friction model on logs (evaluate_friction per log), as metrics.yaml for CI
// gating and as the per-joint summary `ident friction` and `ident validate` print.
// docs/report.md describes the file.

#include <string>
#include <vector>

#include "ident/fit/evaluate.hpp"
#include "ident/fit/trust.hpp"
#include "ident/io/log.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/friction_yaml.hpp"

namespace ident::report {

/// The metrics of one log (evaluate_friction), as they go into reports, --metrics and stdout.
struct LogEvaluation {
  std::string path;     ///< log path as given
  bool fitted = false;  ///< true: one of the fitting logs; false: held out
  FrictionEvaluation evaluation;
  Eigen::VectorXd speed;          ///< per joint, speeds_seen of this log (rad/s)
  std::vector<JointTrust> trust;  ///< per joint, assess_metrics (fit_speed: the fitting logs')
};

/// evaluate_friction on every log, in order: fitting logs first (fitted = true), then held out;
/// each with its speeds and the metric trust checks (fit/trust.hpp: no motion; a held-out log
/// faster than every fitting log given here).
/// @throws InputError as evaluate_friction.
[[nodiscard]] std::vector<LogEvaluation> evaluate_logs(const RobotModel& model,
                                                       const FrictionFile& friction,
                                                       const std::vector<const Log*>& fit_logs,
                                                       const std::vector<const Log*>& heldout_logs,
                                                       const EvaluateOptions& options = {});

/// metrics.yaml (format ident-metrics/1), per log and per joint the all-samples rms, nrmse, r2,
/// max_error (N·m or 1) and the same for moving / rest, plus sample counts:
///
///   format: ident-metrics/1
///   friction: f.yaml
///   logs:
///     - path: a.csv
///       fitted: false
///       joints:
///         - name: joint1
///           samples: 59876
///           rms: 0.21
///           nrmse: 0.08
///           r2: 0.99
///           max_error: 1.3
///           moving: {samples: .., rms: .., nrmse: .., r2: .., max_error: ..}
///           rest: {...}
///
/// Each joint of a log also gets `flags:` (the log's trust flags, `[]` when none:
/// `{check: no_motion, parameter: r2, message: "..."}`). With `trust` (assess_friction of the
/// model, one per joint), a top-level `trust:` lists per joint `trusted: true|false` and its
/// flags, before `logs:`.
/// Numbers in the shortest form that reads back to the same double; NaN as .nan.
[[nodiscard]] std::string format_metrics_yaml(const FrictionFile& friction,
                                              const std::string& friction_path,
                                              const std::vector<LogEvaluation>& evaluations,
                                              const std::vector<JointTrust>& trust = {});
void write_metrics_yaml(const std::string& path, const FrictionFile& friction,
                        const std::string& friction_path,
                        const std::vector<LogEvaluation>& evaluations,
                        const std::vector<std::string>& inputs = {},
                        const std::vector<JointTrust>& trust = {});

/// Short per-joint text for stdout: one header per log, one line per joint (rms, nrmse, r2, max
/// over all samples; rms and r2 moving; rms at rest); R² is "-" on a joint without motion
/// (kNoMotion), and the log's trust flags follow its table, one line each.
[[nodiscard]] std::string format_metrics_summary(const FrictionFile& friction,
                                                 const std::vector<LogEvaluation>& evaluations);

/// The trust verdict for stdout: "trust: no flags (checks: docs/identification.md \"Trust\")"
/// or a header with the count of flagged joints and one line per flag, "  j name: message".
/// `over`: what the speeds were taken from, e.g. "the fit's data".
[[nodiscard]] std::string format_trust_summary(const FrictionFile& friction,
                                               const std::vector<JointTrust>& trust,
                                               const std::string& over);

}  // namespace ident::report
