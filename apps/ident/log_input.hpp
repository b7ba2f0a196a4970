#pragma once
// The log-reading set-up every subcommand that reads logs shares: the robot's joint count, drive
// gains and velocity limits, --columns, --allow-nan, --skip-rows, --drop-invalid-rows.

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/model/robot_model.hpp"

namespace ident::app {

class LogInput {
 public:
  /// `columns` empty: the log's own header names (docs/formats.md).
  LogInput(const RobotModel& model, const std::string& columns, bool allow_nan,
           std::size_t skip_rows, bool drop_invalid_rows)
      : model_(model) {
    options_.n_joints = model.dof();
    options_.current_gain = model.current_gains();
    // A joint without a drive gain matters only for a log with motor currents, and then the file
    // to fix is robot.yaml: such logs are read with a stand-in gain of 1 N·m/A, and
    // require_current_gains() names robot.yaml and the joint (the torques are never used).
    gains_known_ = options_.current_gain.allFinite();
    if (!gains_known_) {
      options_.current_gain =
          options_.current_gain.unaryExpr([](double g) { return std::isfinite(g) ? g : 1.0; });
    }
    options_.allow_nan = allow_nan;
    options_.skip_rows = skip_rows;
    options_.drop_invalid_rows = drop_invalid_rows;
    options_.velocity_limit =
        Eigen::VectorXd::Constant(model.dof(), std::numeric_limits<double>::quiet_NaN());
    for (int j = 0; j < model.dof(); ++j) {
      const auto& v = model.bodies()[static_cast<std::size_t>(j)].velocity_limit;
      if (v) options_.velocity_limit(j) = *v;
    }
    if (!columns.empty()) {
      map_ = load_column_map(columns);
      options_.columns = &map_;
    }
  }
  LogInput(const LogInput&) = delete;  // options_.columns points at map_
  LogInput& operator=(const LogInput&) = delete;

  [[nodiscard]] Log read(const std::string& path) const {
    Log log = read_log(path, options_);
    if (log.tau_from_current && !gains_known_) {
      model_.require_current_gains(path + " has motor currents");
    }
    return log;
  }

 private:
  RobotModel model_;
  bool gains_known_ = true;
  ColumnMap map_;
  LogOptions options_;
};

}  // namespace ident::app
