#pragma once
// The log-reading set-up every subcommand that reads logs shares: the robot's joint count, drive
// gains and velocity limits, --columns, --allow-nan, --skip-rows, --drop-invalid-rows.

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include <filesystem>
#include <fmt/format.h>

#include "ident/core/atomic_file.hpp"
#include "ident/io/column_map.hpp"
#include "ident/observe/friction_yaml.hpp"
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

/// The read options as flags ("--columns m.yaml --skip-rows 3"; "defaults" for none).
inline std::string read_flags(const LogReadOptions& r) {
  std::string s;
  if (!r.columns.empty()) s += " --columns " + r.columns;
  if (r.skip_rows) s += fmt::format(" --skip-rows {}", r.skip_rows);
  if (r.allow_nan) s += " --allow-nan";
  if (r.drop_invalid_rows) s += " --drop-invalid-rows";
  return s.empty() ? "the defaults" : s.substr(1);
}

/// A warning on stderr when this call reads logs otherwise than the fit behind `friction` (read
/// from `friction_path`) did: other rows or columns make its numbers another model's. Nothing for
/// a file that does not record it. A recorded column map is the same when it names the same file
/// from here or from beside friction.yaml.
inline void warn_read_options(const FrictionFile& friction, const std::string& friction_path,
                              const LogReadOptions& now) {
  if (!friction.read) return;
  const LogReadOptions& was = *friction.read;
  bool same_columns = was.columns.empty() == now.columns.empty();
  if (same_columns && !was.columns.empty()) {
    const std::string beside =
        (std::filesystem::path(friction_path).parent_path() / was.columns).string();
    same_columns = was.columns == now.columns || same_file(was.columns, now.columns) ||
                   same_file(beside, now.columns);
  }
  if (same_columns && was.skip_rows == now.skip_rows && was.allow_nan == now.allow_nan &&
      was.drop_invalid_rows == now.drop_invalid_rows)
    return;
  fmt::print(stderr,
             "warning: {}: fitted on logs read with {}; this call reads them with {}: give the "
             "same options (or --calibration DIR) so the rows and columns match\n",
             friction_path, read_flags(was), read_flags(now));
}

}  // namespace ident::app
