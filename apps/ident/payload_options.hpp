#pragma once
// `ident payload`: options and runner (main.cpp wires the flags; this file sees no CLI11).
//
// Flags (name, type, default, help text) for main.cpp, in this order:
//   --robot              string    required             "robot.yaml (docs/formats.md)"
//   [CLI::ExistingFile]
//   --friction           string    "" (required unless --poses)  "friction.yaml from 'ident
//   friction' on payload-free logs of the same robot" [CLI::ExistingFile]
//   --log                string[]  {} (required unless --poses), repeat  "trajectory log with the
//   payload on the tip (CSV, docs/formats.md); repeat for several logs fitted together"
//   [CLI::ExistingFile]
//   --out                string    "" (required unless --poses)  "payload.yaml to write
//   (atomically; never one of the inputs)"
//   --columns            string    ""                   "column map for logs with other names or no
//   header (docs/formats.md)" [CLI::ExistingFile]
//   --method             string    "both"               "static: gravity regressor on slow slip
//   samples; dynamic: acceleration-free filtered regressor on every slip sample; both: dynamic
//   written, static as cross_check" [PayloadMethodChoice]
//   --inertia            flag      false                "dynamic method: also fit the 6 inertia
//   terms (needs fast motion that turns the wrist)"
//   --loss               string    "ls"                 "ls (least squares), huber or cauchy
//   (robust, from the LS solution)" [FitMethod]
//   --gain               double[]  {} (friction.yaml's) "observer gain K in 1/s: one value or
//   K1,..,Kn (default: the friction file's observer_gain)" [delimiter ',']
//   --min-speed          double    0.05                 "rad/s: rows only where a joint slips at
//   least this fast (real friction near standstill follows no law)" [CLI::NonNegativeNumber]
//   --slow-velocity      double    0.5                  "static method: rad/s, every joint at most
//   this fast" [CLI::PositiveNumber]
//   --slow-acceleration  double    0.5                  "static method: rad/s², every joint at most
//   this much acceleration" [CLI::PositiveNumber]
//   --max-condition      double    100                  "condition number (in units of 1 kg, 0.1
//   kg·m) beyond which a direction of [m, m c] is reported not identifiable; a good excitation
//   gives 2-4" [CLI::Range(1.0, 1e12)]
//   --max-condition-inertia double 1000                 "the same for directions mostly in the
//   inertia terms (--inertia; units of 0.01 kg·m²)" [CLI::Range(1.0, 1e12)]
//   --max-com-radius     double    0.5                  "m: a centre of mass farther from the tip
//   frame's origin is reported implausible" [CLI::PositiveNumber]
//   --no-weights         flag      false                "weight every joint equally (default: 1 /
//   the friction fit's rms of the joint)"
//   --exclude            string[]  {}, repeat           "leave a time segment out of the fit: t0:t1
//   (every log) or k:t0:t1 (log k, 1-based), s in the log's clock"
//   --min-pose-rest      double    0.5                  "s: every joint at rest this long makes a
//   rest pose (checked, not fitted)" [CLI::PositiveNumber]
//   --skip-rows          size_t    0                    "ignore this many data rows at the start of
//   every log (junk rows)"
//   --allow-nan          flag      false                "drop rows with NaN/inf cells instead of
//   failing (reported)"
//   --drop-invalid-rows flag false "drop rows with implausible values, time not increasing or
//   position jumps (listed)"
//   --poses              int       0                    "print this many joint configurations that
//   identify [m, m c] well (greedy D-optimal) and exit; needs only --robot"
//   [CLI::NonNegativeNumber]
//   --poses-out          string    ""                   "with --poses: also write them as CSV
//   (pose,q1,..,qn)"
//   --candidates         int       2000                 "with --poses: random candidate
//   configurations to choose from" [CLI::PositiveNumber]
//   --seed               uint64    1                    "with --poses: seed of the candidates"
//   --pose-range         double    0.8                  "with --poses: fraction of each joint's
//   range (about its middle, at most +-pi) to draw from" [CLI::Range(0.01, 1.0)]
//   --report             string    ""                   "HTML report to write: estimate,
//   identifiability, consistency, fit quality without/with the payload (self-contained,
//   atomically)"
//   --metrics            string    ""                   "metrics.yaml to write: the payload and,
//   per log and joint, rms, nrmse, r2, max_error with and without it"
//
// run_payload: loads the robot, the friction file and the logs (tau from current via the
// robot's drive gains), fits (ident/payload/payload_fit.hpp), writes payload.yaml, prints a
// per-parameter summary on stdout and notes on stderr. With --poses: prints (and optionally
// writes) the poses instead. Returns 0 (also when a parameter is not identifiable: the file then
// says null with the reason, and stdout says NOT IDENTIFIABLE).
// @throws ident::InputError for bad input (exit 1), UsageError for a missing flag (exit 2).

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "ident/core/enum_text.hpp"

namespace ident::app {

/// --method: which payload fit is run; kBoth writes the dynamic fit with the static one as its
/// cross_check.
enum class PayloadMethodChoice { kStatic, kDynamic, kBoth };

}  // namespace ident::app

namespace ident {
template <>
struct EnumNames<app::PayloadMethodChoice> {
  static constexpr std::array<std::pair<app::PayloadMethodChoice, const char*>, 3> kNames{{
      {app::PayloadMethodChoice::kStatic, "static"},
      {app::PayloadMethodChoice::kDynamic, "dynamic"},
      {app::PayloadMethodChoice::kBoth, "both"},
  }};
};
[[nodiscard]] constexpr const char* to_string(app::PayloadMethodChoice value) {
  return enum_name(value);
}
}  // namespace ident

namespace ident::app {

struct PayloadOptions {
  std::string robot;
  std::string friction;
  std::vector<std::string> logs;
  std::string out;
  std::string columns;
  std::string method = "both";  // PayloadMethodChoice (flag_enum)
  bool inertia = false;
  std::string solver = "ls";  // --loss: FitMethod (flag_enum)
  std::vector<double> gain;
  double min_speed = 0.05;
  double slow_velocity = 0.5;
  double slow_acceleration = 0.5;
  double max_condition = 100.0;
  double max_condition_inertia = 1000.0;
  double max_com_radius = 0.5;
  bool no_weights = false;
  std::vector<std::string> exclude;
  double min_rest = 0.5;
  std::size_t skip_rows = 0;
  bool allow_nan = false;
  bool drop_invalid_rows = false;
  int poses = 0;
  std::string poses_out;
  int candidates = 2000;
  std::uint64_t seed = 1;
  double pose_range = 0.8;
  std::string report;   // report.html
  std::string metrics;  // metrics.yaml
  std::string command;  // the command line, recorded in the report
  std::string version;
};

int run_payload(const PayloadOptions& options);

}  // namespace ident::app
