#pragma once
// `ident calibrate`: every stage the inputs allow, into one folder (docs/guide.md "One command").
//
// Stages, in order, each the subcommand of the same name with the shared read options:
//   dynamics  (unless --no-dynamics) the corrected robot.yaml + URDF; drive gains when
//             --payload-log and --payload-mass are both given
//   friction  friction.yaml on the (corrected) robot, with --validate logs held out
//   payload   payload.yaml from --payload-log logs
//   detector  detector.yaml: thresholds from friction.yaml's residual envelopes (`ident detect`'s
//             default), false alarms counted on the fit logs, replayed on the first --validate log
//             (else the first fit log)
// DIR gets the stage outputs (robot.yaml, friction.yaml, ..., their reports and metrics), the
// column map (columns.yaml), calibration.yaml (ident/report/calibration_yaml.hpp) and report.html,
// the summary page linking the stage reports. The folder appears complete or not at all: it is
// built in a hidden sibling folder and renamed at the end.
//
// apply_calibration() fills the options a later command leaves empty (robot, friction, config,
// columns, read options) from DIR/calibration.yaml: `ident detect --calibration DIR --log L`.

#include <cstddef>
#include <string>
#include <vector>

#include "detect_options.hpp"
#include "validate_options.hpp"

namespace ident::app {

struct CalibrateOptions {
  std::string robot;
  std::vector<std::string> logs;
  std::string out;  // the folder
  std::string columns;
  std::vector<std::string> payload_logs;
  double payload_mass = 0.0;  // kg; 0: unknown (no drive gains)
  std::vector<std::string> validate;
  bool no_dynamics = false;
  bool force = false;  // replace an existing calibration folder
  std::size_t skip_rows = 0;
  bool allow_nan = false;
  bool drop_invalid_rows = false;
  std::string torque_timing = "sampled";
  std::string command;
  std::string version;
};

int run_calibrate(const CalibrateOptions& options);

/// Fills `o`'s empty robot, friction, config, columns and its read options from
/// DIR/calibration.yaml (options given on the command line win).
/// @throws InputError naming DIR when it is not a calibration folder.
void apply_calibration(const std::string& dir, DetectOptions& o);
void apply_calibration(const std::string& dir, ValidateOptions& o);

}  // namespace ident::app
