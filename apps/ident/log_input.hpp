#pragma once
// The log-reading set-up every subcommand that reads logs shares: the robot's joint count and
// drive gains, --columns, --allow-nan, --skip-rows; and the note for rows dropped under --allow-nan.

#include <fmt/format.h>

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/model/robot_model.hpp"

namespace ident::app {

class LogInput {
 public:
  /// `columns` empty: the log's own header names (INTERFACES §2).
  LogInput(const RobotModel& model, const std::string& columns, bool allow_nan,
           std::size_t skip_rows)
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

/// "note: ...: dropped N rows" on stderr for each log that lost rows (printed after all logs are
/// read, so that a failure reading a later log stays a one-line error).
inline void note_dropped_rows(const std::vector<Log>& logs) {
  for (const Log& l : logs) {
    if (!l.dropped_rows.empty()) fmt::print(stderr, "note: {}: dropped {} rows with NaN/inf cells\n", l.path, l.dropped_rows.size());
  }
}

}  // namespace ident::app
