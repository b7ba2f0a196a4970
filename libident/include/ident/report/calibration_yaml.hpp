#pragma once
// calibration.yaml (format ident-calibration/1), written by `ident calibrate` into its output
// folder: what the calibration was made from and with which read options, so that later commands
// (`ident detect --calibration DIR`, `ident validate --calibration DIR`) need nothing retyped.
//
//   format: ident-calibration/1
//   version: 0.4.0
//   command: "ident calibrate ..."
//   robot: robot.yaml              # the robot the files are for (corrected, or the one given)
//   robot_given: /abs/robot.yaml   # the robot.yaml given to calibrate
//   columns: columns.yaml          # the column map, copied into the folder (absent: none)
//   read: {skip_rows: 0, allow_nan: false, drop_invalid_rows: false, torque_timing: sampled}
//   files: {friction: friction.yaml, detector: detector.yaml, payload: payload.yaml,
//           report: report.html}   # each only when written
//   stages: [dynamics, friction, payload, detector]
//   inputs:                        # every input file, identified by its content
//     - {role: log, path: /abs/a.csv, bytes: 123, fnv1a64: 0123456789abcdef}
//
// Paths of files in the folder are relative to it; inputs are absolute. Reading is strict
// (unknown or duplicate keys are errors naming file, line, column and key) and resolves the
// folder's relative paths against the folder.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace ident::report {

struct CalibrationInput {
  std::string role;  ///< robot, columns, log, payload_log, validate
  std::string path;  ///< absolute
  std::uint64_t bytes = 0;
  std::string fnv1a64;  ///< report/checksum.hpp
};

struct CalibrationFile {
  std::string version;
  std::string command;
  std::string robot;        ///< relative to the folder or absolute
  std::string robot_given;  ///< absolute
  std::string columns;      ///< "" when none
  std::size_t skip_rows = 0;
  bool allow_nan = false;
  bool drop_invalid_rows = false;
  std::string torque_timing = "sampled";
  std::string friction, detector, payload, report;  ///< "" when not written
  std::vector<std::string> stages;
  std::vector<CalibrationInput> inputs;
};

[[nodiscard]] std::string format_calibration_yaml(const CalibrationFile& file);

/// Reads DIR/calibration.yaml; the folder's relative paths come back joined to `dir`.
/// @throws InputError "path:line:col: key '...': ..." for a bad file, or naming the folder when
///         it holds no calibration.yaml.
[[nodiscard]] CalibrationFile read_calibration_dir(const std::string& dir);

}  // namespace ident::report
