#pragma once
// `ident friction`: options and runner (main.cpp wires the flags; this file sees no CLI11).
//
// Flags (name, type, default, help text) for main.cpp, in this order:
//   --robot           string    required            "robot.yaml (docs/formats.md)"
//   [CLI::ExistingFile]
//   --log             string[]  required, repeat    "trajectory log (CSV, docs/formats.md); repeat
//   for several logs fitted together" [CLI::ExistingFile]
//   --out             string    required            "friction.yaml to write (atomically; never one
//   of the inputs)"
//   --columns         string    ""                  "column map for logs with other names or no
//   header (docs/formats.md)" [CLI::ExistingFile]
//   --model           string    "odd"               "friction model: paper (Lee & Song Eq. 18), odd
//   (b2 dq|dq|), asymmetric (separate sets for dq > 0 and dq < 0)" [IsMember paper, odd,
//   asymmetric]
//   --terms           string    ""                  "optional friction terms: stribeck,
//   temperature, load (comma-separated; docs/identification.md)"
//   --reference-temperature double NaN (per joint mean) "°C: T_ref of the temperature term"
//   --method          string    "ls"                "fit: ls (least squares), huber or cauchy
//   (robust, from the LS solution, scale from the MAD)" [IsMember ls, huber, cauchy]
//   --gain            double[]  {25}                "observer gain K in 1/s: one value for every
//   joint, or K1,..,Kn" [delimiter ',']
//   --deadband        double[]  {} (estimated)      "velocity deadband eps in rad/s: one value or
//   eps1,..,epsn (default: estimated from standstill segments)" [delimiter ',']
//   --regressor       string    "filtered"          "filtered: filter the regressor with the
//   observer's own filter (no lag bias); plain: fit W theta = r" [IsMember filtered, plain]
//   --discretization  string    "exact"             "observer step: exact (first-order hold, any
//   K*dt) or euler (Lee & Song Eq. 16, needs K*dt < 1)" [IsMember exact, euler]
//   --rest            string    "measured"          "samples at rest: measured (their holding
//   torque is taken from the data, only the slip law is fitted) or model (fit the paper's
//   stick/breakaway columns as printed)" [IsMember measured, model]
//   --source          string    "sensorless"        "where the friction torque is observed:
//   sensorless (momentum observer on the drive torque, needs the rigid-body model) or torque_sensor
//   (motor side, tau_m - tau_J from tau_j<j> columns, needs only the armature)" [enum_choice]
//   --observer-velocity string "from_positions"   "velocity in the observer's momentum: logged,
//   from_positions or lag_corrected" [enum_choice]
//   --regressor-velocity string "from_positions"  "velocity of the stick/slip regions and the
//   regressor: logged or from_positions" [enum_choice]
//   --velocity-window double  0.005               "s: span of the from_positions difference of the
//   regions and the regressor" [CLI::PositiveNumber]
//   --torque-timing   string    "sampled"           "sampled (tau/current is a measurement of a
//   continuous signal) or held (a command held until the next sample)" [IsMember]
//   --offset          flag      false               "add a constant torque column (absorbs a
//   constant model error; reported as offset)"
//   --despike         string    "on"                "on: replace single-sample spikes of the drive
//   torque (Hampel, 8 robust sigma) before the observer; off" [enum_choice OnOff]
//   --auto-exclude    flag      false               "leave out where the fit's residual jumps
//   (contacts), per joint, and refit"
//   --exclude         string[]  {}, repeat          "leave a time segment out of the fit: t0:t1
//   (every log) or k:t0:t1 (log k, 1-based), s in the log's clock"
//   --lookahead       double    0.1                 "s: without dq_des, rest followed by motion
//   within this is breakaway" [CLI::PositiveNumber]
//   --min-rest        double    0.2                 "s at rest before a start counts as a breakaway
//   event (static friction)" [CLI::PositiveNumber]
//   --validate        string[]  {}, repeat          "also predict the observer residual on this log
//   and print rms, nrmse, r2 per joint" [CLI::ExistingFile]
//   --skip-rows       size_t    0                   "ignore this many data rows at the start of
//   every log (junk rows)"
//   --allow-nan       flag      false               "drop rows with NaN/inf cells instead of
//   failing (reported)"
//   --drop-invalid-rows flag false "drop rows with implausible values, time not increasing or
//   position jumps (listed)"
//   --report          string    ""                  "HTML report (fit logs and --validate logs;
//   self-contained)"
//   --metrics         string    ""                  "metrics.yaml: per log and joint rms, nrmse,
//   r2, max_error"
//   --envelope-quantile double  0.999               "quantile of the detector's |tau_ext| on the
//   fit logs written as each joint's envelope" [CLI::Range(0.5, 1)]
//
// run_friction: loads the robot, reads the logs (tau from current via the robot's drive gains),
// fits (ident/fit/friction_fit.hpp), writes friction.yaml, prints a per-joint summary on stdout
// and notes on stderr. Returns 0. @throws ident::InputError for bad input (exit 1).

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "on_off.hpp"  // --despike's values (main.cpp checks the flag with enum_choice<OnOff>)

namespace ident::app {

struct FrictionOptions {
  std::string robot;
  std::vector<std::string> logs;
  std::string out;
  std::string columns;
  std::string model = "odd";
  std::string terms;                   // "stribeck,temperature,load" (any subset); "": none
  double reference_temperature = NAN;  // °C; NaN: per joint the mean of its fit samples
  std::string method = "ls";
  std::vector<double> gain = {25.0};
  std::vector<double> deadband;
  std::string regressor = "filtered";
  std::string discretization = "exact";
  std::string rest = "measured";
  std::string source = "sensorless";                  // sensorless | torque_sensor
  std::string observer_velocity = "from_positions";   // logged | from_positions | lag_corrected
  std::string regressor_velocity = "from_positions";  // logged | from_positions
  double velocity_window = 0.005;                     // s
  std::string torque_timing = "sampled";              // sampled | held
  bool offset = false;
  std::vector<std::string> exclude;
  bool auto_exclude = false;
  std::string despike = "on";  // on | off
  double lookahead = 0.1;
  double min_rest = 0.2;
  std::vector<std::string> validate;
  bool score = false;  // print each fit log's excitation score (ident excite --check)
  std::size_t skip_rows = 0;
  bool allow_nan = false;
  bool drop_invalid_rows = false;
  std::string report;   // report.html
  std::string metrics;  // metrics.yaml
  double envelope_quantile = 0.999;
  std::string command;  // the command line, recorded in the report
  std::string version;
};

int run_friction(const FrictionOptions& options);

}  // namespace ident::app
