#pragma once
// The payload report (`ident payload --report`) and its metrics (`--metrics`): one self-contained
// HTML file (as friction_report.hpp: inline CSS and SVG, no scripts, deterministic bytes) that
// shows whether a payload estimate can be trusted. docs/report.md, "Payload report".
//
// Sections: the estimate (mass, centre of mass, inertia if fitted, each with its 1-sigma and the
// other method's cross-check); identifiability (condition in reference units against the limit,
// every unobserved combination with its reason and the poses that would observe it);
// physical consistency and the rest-pose check; fit quality per joint and log, as the prediction
// of the observer residual by the friction model with the robot modelled WITHOUT and WITH the
// estimated payload (moving samples: the payload's torque is in r until it is modelled);
// residual vs prediction over time (min/max per pixel column); provenance.

#include <string>
#include <vector>

#include "ident/fit/evaluate.hpp"
#include "ident/io/log.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/friction_yaml.hpp"
#include "ident/payload/payload_fit.hpp"
#include "ident/report/friction_report.hpp"

namespace ident::report {

/// One log run through the observer twice: robot without the payload, and with the estimate.
struct PayloadLogEvaluation {
  std::string path;
  FrictionEvaluation without;  ///< robot as loaded (payload torque still in r)
  FrictionEvaluation with;     ///< robot + the estimated payload; empty when !has_with
  bool has_with = false;
};

/// The payload the estimate puts on the tip for `with`: mass and com with unknown (NaN) com
/// components taken as 0, the inertia about the com when it was fitted and is finite (else 0).
/// Returns false (and `why`) when there is none to add: mass unknown or <= 0, or with_payload
/// refuses the values (non-physical inertia: then retried without the inertia).
bool payload_model(const RobotModel& model, const PayloadFitResult& result, RobotModel& out,
                   std::string& why);

/// evaluate_friction on every log without and with the payload.
/// @throws InputError as evaluate_friction.
[[nodiscard]] std::vector<PayloadLogEvaluation> evaluate_payload_logs(
    const RobotModel& model, const FrictionFile& friction, const PayloadFitResult& result,
    const std::vector<const Log*>& logs, const EvaluateOptions& options = {});

struct PayloadReportInputs {
  const RobotModel* model = nullptr;         ///< required: the robot without payload
  const FrictionFile* friction = nullptr;    ///< required
  const PayloadFitResult* result = nullptr;  ///< required: the estimate written to payload.yaml
  const PayloadFitResult* cross_check = nullptr;  ///< optional: the other method (--method both)
  std::vector<const Log*> logs;                   ///< the logs fitted, in order
  std::string title = "Payload identification";
  std::string note;              ///< e.g. why there is no "with payload" evaluation
  double max_condition = 100.0;  ///< the limits the fit used (PayloadFitOptions), shown
  double max_condition_inertia = 1000.0;
  Provenance provenance;
  PlotOptions plot;
};

/// The report's HTML. `evaluations` = evaluate_payload_logs(...) for in.logs (passed in so that the
/// caller computes them once for stdout and --metrics too).
/// @throws std::invalid_argument on null pointers or size mismatches (expected/got).
[[nodiscard]] std::string format_payload_report(
    const PayloadReportInputs& in, const std::vector<PayloadLogEvaluation>& evaluations);

/// metrics.yaml (format ident-metrics/1) for a payload: a `payload:` block (frame, mass, com,
/// inertia when fitted, their stderr, identifiable, consistent, condition) and, per log and joint,
/// the metrics of ident-metrics/1 for the robot WITH the payload plus `without_payload:` (the
/// same robot without it), so a CI gate can check both the estimate and what it explains.
/// Numbers in the shortest form that reads back to the same double; unknown values as .nan.
[[nodiscard]] std::string format_payload_metrics_yaml(
    const RobotModel& model, const FrictionFile& friction, const std::string& friction_path,
    const PayloadFitResult& result, const std::vector<PayloadLogEvaluation>& evaluations);

/// Text for stdout: per log, one line per joint: moving-sample rms and R² without / with the
/// payload.
[[nodiscard]] std::string format_payload_fit_summary(
    const FrictionFile& friction, const std::vector<PayloadLogEvaluation>& evaluations);

}  // namespace ident::report
