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
#include <utility>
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

/// Where each parameter sits in one joint's theta (friction_model.hpp: per side the block
/// [base 5][temperature 5][load 1], the blocks present; asymmetric: two sides; offset last).
struct ColumnLayout {
  ColumnLayout(FrictionModelType type, const FrictionTerms& t, bool with_offset)
      : terms(t),
        sides(type == FrictionModelType::kAsymmetric ? 2 : 1),
        block(5 + (t.temperature ? 5 : 0) + (t.load ? 1 : 0)),
        m(friction_parameter_count(type, t, with_offset)) {}
  FrictionTerms terms;
  int sides, block, m;
  /// Base parameter k (0 coulomb, 1 static, 2..4 b1..b3) of `side`.
  [[nodiscard]] int base(int side, int k) const { return side * block + k; }
  /// Its temperature coefficient (-1 without the temperature term).
  [[nodiscard]] int temperature(int side, int k) const {
    return terms.temperature ? side * block + 5 + k : -1;
  }
  /// The side's load coefficient (-1 without the load term).
  [[nodiscard]] int load(int side) const { return terms.load ? side * block + block - 1 : -1; }
  /// Every column of `side` (its whole block).
  [[nodiscard]] std::vector<int> side_columns(int side) const {
    std::vector<int> c;
    for (int i = 0; i < block; ++i) c.push_back(side * block + i);
    return c;
  }
  /// The columns that scale base parameter k of `side`: itself and its temperature coefficient
  /// (and the load coefficient for Coulomb).
  [[nodiscard]] std::vector<int> family(int side, int k) const {
    std::vector<int> c{base(side, k)};
    if (terms.temperature) c.push_back(temperature(side, k));
    if (k == 0 && terms.load) c.push_back(load(side));
    return c;
  }
};

/// Everything one joint accumulates over the logs. With a Stribeck profile (profile_vs not
/// empty) every row has `sides x profile_vs.size()` extra columns after the model's m: in slip
/// sgn(dq) e(dq; v_g, delta) of side s at m + s G + g (friction_fit.cpp, stribeck_profile).
struct JointAccumulator {
  JointAccumulator(int m, bool keep_rows, std::vector<double> profile = {}, int sides = 1)
      : model_m(m),
        profile_vs(std::move(profile)),
        ls(m + sides * static_cast<int>(profile_vs.size())),
        support(static_cast<std::size_t>(m + sides * static_cast<int>(profile_vs.size())), 0),
        keep(keep_rows) {
    rows.m = m + sides * static_cast<int>(profile_vs.size());
  }
  int model_m;                     // columns of the model (without the profile's)
  std::vector<double> profile_vs;  // candidate v_s of the Stribeck profile, rad/s
  /// The joint's nonlinear shape: Stribeck v_s, delta per side and T_ref (friction_regressor).
  JointFrictionParameters shape;
  double stribeck_velocity_se = kNaN;  // 1-sigma of v_s from the profile (rad/s)
  std::vector<std::pair<double, double>> stribeck_profile;  // (v_s, rms) of the profile's grid
  std::map<std::string, std::string> shape_reasons;  // "stribeck.velocity" when it is not found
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
  std::vector<double> event_temperature;  // °C at each event's last rest sample (NaN: none)
  double t_min = kNaN, t_max = kNaN;      // range of the finite temperatures of the fit samples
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

/// Leaves out (with a reason) the columns of theta that joint j's rows cannot identify: never
/// moved, one direction only, a side without motion, a temperature spread below
/// min_temperature_spread, a column no row supports (header of friction_fit.hpp).
void drop_unsupported(const FrictionFitOptions& opt, const JointAccumulator& a, double eps,
                      ColumnSelection& cols);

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
