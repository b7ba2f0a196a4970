#pragma once
// The log-reading set-up every subcommand that reads logs shares: the robot's joint count and
// drive gains, --columns, --allow-nan, --skip-rows; and the note for rows dropped under --allow-nan.

#include <fmt/format.h>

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
  LogInput(const RobotModel& model, const std::string& columns, bool allow_nan, std::size_t skip_rows) {
    options_.n_joints = model.dof();
    options_.current_gain = model.current_gains();
    options_.allow_nan = allow_nan;
    options_.skip_rows = skip_rows;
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

/// "note: ...: dropped N rows" on stderr for each log that lost rows (printed after all logs are
/// read, so that a failure reading a later log stays a one-line error).
inline void note_dropped_rows(const std::vector<Log>& logs) {
  for (const Log& l : logs) {
    if (!l.dropped_rows.empty()) fmt::print(stderr, "note: {}: dropped {} rows with NaN/inf cells\n", l.path, l.dropped_rows.size());
  }
}

}  // namespace ident::app
