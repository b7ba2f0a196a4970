#pragma once
// The friction report (one self-contained HTML file: inline CSS and SVG, no scripts, nothing
// fetched at view time; prints on A4) of `ident friction --report` and `ident validate`.
// docs/report.md shows what each section contains. The metrics (metrics.yaml, the stdout summary)
// are in metrics.hpp and the detection report in detection_report.hpp; both come with this header.
//
// Deterministic: the same inputs give the same bytes (no clock, no random numbers, fixed number
// formatting). Size: O(joints x logs x plot width), independent of the log length: time plots are
// min/max-decimated per pixel column and scatter plots thinned on a pixel grid (a 600k-sample
// 6-DoF log gives well under 3 MB).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ident/fit/evaluate.hpp"
#include "ident/fit/friction_fit.hpp"
#include "ident/fit/term_selection.hpp"
#include "ident/fit/trust.hpp"
#include "ident/io/log.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/friction_yaml.hpp"
#include "ident/report/common.hpp"
#include "ident/report/detection_report.hpp"
#include "ident/report/metrics.hpp"

namespace ident::report {

struct FrictionReportInputs {
  const RobotModel* model = nullptr;  ///< required
  FrictionFile friction;              ///< the fitted (or read) model
  std::string title = "Friction identification";
  std::vector<const Log*> fit_logs;      ///< logs the model was fitted on (may be empty: validate)
  std::vector<const Log*> heldout_logs;  ///< other logs it is checked against
  /// Optional: the fit's details (notes, regions, events). nullptr for `ident validate`.
  const FrictionFitResult* fit = nullptr;
  /// Optional per joint: the m×m covariance of theta (LeastSquaresSolution::covariance); empty:
  /// the band uses the standard errors alone (correlations ignored).
  std::vector<Eigen::MatrixXd> covariance;
  /// Optional per joint: the trust checks of the model (assess_friction, fit/trust.hpp), shown
  /// in the overview and each joint's section; empty: not shown.
  std::vector<JointTrust> trust;
  /// Optional: the held-out comparison of the terms (compare_terms), shown after the overview.
  const TermSelection* term_selection = nullptr;
  double lookahead = 0.1;  ///< s, regions for colouring (RegionOptions)
  Provenance provenance;
  PlotOptions plot;
};

/// The report's HTML. `evaluations` = evaluate_logs(model, friction, fit_logs, heldout_logs)
/// (passed in so the caller computes them once for stdout and --metrics too). Per joint: friction
/// torque r vs dq coloured by region with the model's slip law and band; r and the model's F[tau_f]
/// over time per log (min/max per pixel column); parameter table (value, 1-sigma, identifiability);
/// metrics per log. Then provenance.
/// @throws std::invalid_argument when model is null or sizes disagree (expected/got).
[[nodiscard]] std::string format_friction_report(const FrictionReportInputs& in,
                                                 const std::vector<LogEvaluation>& evaluations);

/// format_friction_report written atomically to `path`, refusing to overwrite any of `inputs`.
/// @throws InputError naming `path`.
void write_friction_report(const std::string& path, const FrictionReportInputs& in,
                           const std::vector<LogEvaluation>& evaluations,
                           const std::vector<std::string>& inputs = {});

/// The terms' held-out comparison as a table for stdout: per joint the pooled moving rms of each
/// candidate (N·m) and its change against the base model (%).
[[nodiscard]] std::string format_term_selection(const FrictionFile& friction,
                                                const TermSelection& selection);
/// The same as a top-level YAML block `term_selection:` (appended to metrics.yaml):
///   term_selection:
///     score: held-out moving rms, N·m
///     models: [base, +stribeck, ...]
///     joints:
///       - {name: joint1, rms: [..], samples: [..]}
[[nodiscard]] std::string format_term_selection_yaml(const FrictionFile& friction,
                                                     const TermSelection& selection);

}  // namespace ident::report
