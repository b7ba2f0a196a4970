#pragma once
// `ident dynamics`: options and runner (main.cpp wires the flags; this file sees no CLI11).
//
// Flags (name, type, default) for main.cpp; the log options mean what they mean for
// `ident friction`:
//   --robot, --log (repeat), --out R2.robot.yaml, --columns, --skip-rows, --allow-nan,
//   --torque-timing sampled|held, --despike on|off, --exclude (repeat), --model
//   paper|odd|asymmetric,
//   --velocity-window auto|s (span of each zero-phase difference q -> dq -> q''; auto: chosen
//   by cross-validation over time), --block s,
//   --slip-speed rad/s (one or per joint), --prior-weight W, --validate (repeat), --metrics,
//   --payload-log (repeat) with --payload-mass KG, --report.
//
// run_dynamics: fits (ident/dynamics/dynamics_fit.hpp), writes R2.robot.yaml, the corrected URDF
// and the base-parameter YAML beside it (all or nothing), prints a summary. Returns 0.
// @throws ident::InputError for bad input (exit 1), UsageError for bad usage (exit 2).

#include <cstddef>
#include <string>
#include <vector>

namespace ident::app {

struct DynamicsOptions {
  std::string robot;
  std::vector<std::string> logs;
  std::string out;
  std::string columns;
  std::size_t skip_rows = 0;
  bool allow_nan = false;
  bool drop_invalid_rows = false;
  std::string torque_timing = "sampled";  // sampled | held
  std::string despike = "on";
  std::vector<std::string> exclude;
  std::string model = "odd";
  std::string velocity_window = "auto";  // auto | s
  double block = 0.02;
  std::vector<double> slip_speed;
  double prior_weight = 1.0;
  std::vector<std::string> validate;
  std::string metrics;
  std::string report;
  std::vector<std::string> payload_logs;
  double payload_mass = 0.0;
  std::string command;
  std::string version;
};

int run_dynamics(const DynamicsOptions& options);

}  // namespace ident::app
