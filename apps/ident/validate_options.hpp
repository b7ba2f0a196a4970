#pragma once
// `ident validate`: a fitted friction model against any log(s): stdout summary, HTML report,
// metrics.yaml (main.cpp wires the flags; this file sees no CLI11).
//
// Flags for main.cpp:
//   --robot     string    required           "robot.yaml (docs/formats.md)" [CLI::ExistingFile]
//   --friction  string    required           "friction.yaml from 'ident friction'"
//   [CLI::ExistingFile]
//   --payload   string    ""                 "payload.yaml from 'ident payload' (added to the tip
//   link)" [CLI::ExistingFile]
//   --log       string[]  required, repeat   "log to predict (CSV, docs/formats.md); repeatable"
//   [CLI::ExistingFile]
//   --report    string    ""                 "HTML report to write (self-contained, atomically)"
//   --metrics   string    ""                 "metrics.yaml to write: per log and joint rms, nrmse,
//   r2, max_error (atomically)"
//   --columns   string    ""                 "column map for logs with other names or no header"
//   [CLI::ExistingFile]
//   --skip-rows size_t    0                  "ignore this many data rows at the start of every log"
//   --allow-nan flag      false              "drop rows with NaN/inf cells instead of failing
//   (reported)"
//   --drop-invalid-rows flag false "drop rows with implausible values, time not increasing or
//   position jumps (listed)"
//
// Logs that are one of the friction file's `logs:` by file identity or content (docs/report.md)
// count as fitting logs, the rest as held out; a friction file fitted with another robot.yaml
// gives a warning. Returns 0. @throws ident::InputError for bad input (exit 1).

#include <cstddef>
#include <string>
#include <vector>

namespace ident::app {

struct ValidateOptions {
  std::string robot;
  std::string friction;
  std::string payload;
  std::vector<std::string> logs;
  std::string report;
  std::string metrics;
  std::string columns;
  std::size_t skip_rows = 0;
  bool allow_nan = false;
  bool drop_invalid_rows = false;
  std::string command;  ///< the command line, recorded in the report
  std::string version;  ///< toolkit version, recorded in the report
};

int run_validate(const ValidateOptions& options);

}  // namespace ident::app
