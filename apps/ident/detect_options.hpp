#pragma once
// `ident detect`: replay a log through the runtime detector and write events.csv (docs/formats.md).

#include <cstddef>
#include <string>
#include <vector>

namespace ident::app {

struct DetectOptions {
  std::string robot;
  std::string friction;  // required in motor-torque mode
  std::string payload;   // payload.yaml (optional)
  std::string log;
  std::string out;
  std::string columns;
  // "" (friction.yaml's residual envelopes, else 10 % of torque_limit), N·m (one for every joint
  // or one per joint, "8,8,4"), or "auto"
  std::string threshold;
  // collision-free logs for --threshold auto; with any thresholds, false alarms are counted on them
  std::vector<std::string> calibration_logs;
  std::string moving_bound = "linear";  // linear (th0 + slope |dq|) | constant (auto, envelopes)
  double margin = 1.5;
  double floor = 0.02;        // fraction of torque_limit
  double rest_settle = -1.0;  // s in the deadband before the rest threshold; < 0: 3/K
  std::string config;         // detector.yaml to read
  std::string write_config;   // detector.yaml to write
  std::vector<double> gain;   // default: friction.yaml's observer_gain
  double quiet_time = 0.2;
  std::string mode = "motor";  // motor | joint-torque
  std::size_t skip_rows = 0;
  bool allow_nan = false;
  bool drop_invalid_rows = false;
  std::string report;   // report.html
  std::string metrics;  // metrics.yaml (thresholds, sensitivity, false alarms)
  std::string command;  // the command line, recorded in the report
  std::string version;
};

int run_detect(const DetectOptions& options);

}  // namespace ident::app
