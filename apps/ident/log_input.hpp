#pragma once
// The log-reading set-up every subcommand that reads logs shares: the robot's joint count, drive
// gains and velocity limits, --columns, --allow-nan, --skip-rows, --drop-invalid-rows.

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
  /// `columns` empty: the log's own header names (INTERFACES §2).
  LogInput(const RobotModel& model, const std::string& columns, bool allow_nan, std::size_t skip_rows,
           bool drop_invalid_rows) {
    options_.n_joints = model.dof();
    options_.current_gain = model.current_gains();
    options_.allow_nan = allow_nan;
    options_.skip_rows = skip_rows;
    options_.drop_invalid_rows = drop_invalid_rows;
    options_.velocity_limit = Eigen::VectorXd::Constant(model.dof(), std::numeric_limits<double>::quiet_NaN());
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

  [[nodiscard]] Log read(const std::string& path) const { return read_log(path, options_); }

 private:
  ColumnMap map_;
  LogOptions options_;
};

}  // namespace ident::app
