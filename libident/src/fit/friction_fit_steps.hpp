#pragma once
// The steps of fit_friction() (friction_fit.cpp reads as their list), private to ident_fit:
//   check_fit_inputs, fit_deadband, describe_fit  friction_fit.cpp
//   accumulate_log (observer, regions, events,  friction_rows.cpp
//     regressor rows of one log)
//   fit_joint (support, solve, auto-exclude,    friction_joint.cpp
//     static friction, identifiability)
//   auto_exclude                                auto_exclude.cpp
//   static_friction                             static_friction.cpp

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "ident/fit/friction_fit.hpp"
#include "ident/fit/least_squares.hpp"

namespace ident::friction_steps {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// @throws InputError naming the log when its joint count is not the robot's, or when the
/// friction model has another joint count (evaluate_friction, detector_residual).
void check_log_and_friction(const RobotModel& model, const FrictionFile& friction, const Log& log);

/// "1 sample", "3 samples".
[[nodiscard]] std::string count_text(std::size_t n, const char* what);

/// Everything one joint accumulates over the logs.
struct JointAccumulator {
  JointAccumulator(int m, bool keep_rows)
      : ls(m), support(static_cast<std::size_t>(m), 0), keep(keep_rows) {
    rows.m = m;
  }
  StreamingLeastSquares ls;
  RegressionRows rows;
  std::vector<double> row_t, row_v;  // per kept row: the sample's time and |velocity| (with keep)
  std::vector<int> row_log;          // ... and its log
  std::vector<std::size_t> support;  // raw (unfiltered) non-zero entries per column
  bool keep;
  std::size_t slip_pos = 0, slip_neg = 0, stick = 0, breakaway = 0;
  double hold_sum[2] = {0.0, 0.0};  // sum of sgn(r) u_direct over breakaway samples, per side
  std::size_t hold_count[2] = {0, 0};
  std::vector<BreakawayEvent> events;
};

/// The columns of one joint's fit that are solved for, and why the others are not (keyed by
/// parameter name, the first reason given wins).
struct ColumnSelection {
  std::vector<std::string> names;  ///< friction_parameter_names(type, offset)
  std::vector<bool> select;
  std::map<std::string, std::string> reasons;
  /// Leaves column `col` out, with `why` unless it already has a reason.
  void drop(int col, const std::string& why);
};

/// @throws InputError when a log does not match the robot or names a missing log (--exclude).
void check_fit_inputs(const RobotModel& model, const std::vector<Log>& logs,
                      const FrictionFitOptions& opt);

/// eps per joint: FrictionFitOptions::deadband, or estimated from the logs' standstill (result's
/// deadband, deadband_estimated and notes filled) and raised above every log's
/// velocity_resolution() for the from-positions velocity. @throws InputError on a bad --deadband.
[[nodiscard]] Eigen::VectorXd fit_deadband(const std::vector<Log>& logs,
                                           const FrictionFitOptions& opt, int n,
                                           FrictionFitResult& result);

/// The friction file's description of the fit: model, deadband, observer, velocity choices, logs.
void describe_fit(FrictionFile& file, const std::vector<Log>& logs, const FrictionFitOptions& opt,
                  const Eigen::VectorXd& eps, const Eigen::VectorXd& K);

/// One log (index li) into every joint's accumulator: the observer (velocity and despiked torque
/// as the options say), regions, breakaway events and the regressor rows. Notes go to `notes`.
void accumulate_log(const RobotModel& model, const Log& log, std::size_t li,
                    const FrictionFitOptions& opt, const Eigen::VectorXd& K,
                    const RegionOptions& regions, std::vector<JointAccumulator>& acc,
                    std::vector<std::string>& notes);

/// Joint j's fit from its accumulator: the parameters solved for (support, motion per
/// direction), LS and the robust fit, auto-exclude passes, static friction from the events,
/// identifiability. Appends to result.joints and result.file.joints; notes to result.notes.
void fit_joint(const RobotModel& model, int j, std::size_t n_logs, const FrictionFitOptions& opt,
               double K, double eps, JointAccumulator& a, FrictionFitResult& result);

/// Up to three --auto-exclude passes over joint j's kept rows, each dropping the residual's jumps
/// and calling `refit` on the rest (FrictionFitOptions::auto_exclude); d.auto_excluded gets the
/// merged segments, `notes` what was left out.
void auto_exclude(int j, std::size_t n_logs, double K, const FrictionFitOptions& opt,
                  JointAccumulator& a, JointFitDetail& d,
                  const std::function<void(const StreamingLeastSquares&)>& refit,
                  std::vector<std::string>& notes);

/// Static friction per side from the breakaway events (header of friction_fit.hpp): d.theta and
/// d.standard_error at the static columns, d.static_ls; the column's reason set or cleared in
/// `columns`. Returns the number of events used.
[[nodiscard]] std::size_t static_friction(int j, const FrictionFitOptions& opt,
                                          const JointAccumulator& a, JointFitDetail& d,
                                          ColumnSelection& columns,
                                          std::vector<std::string>& notes);

}  // namespace ident::friction_steps
