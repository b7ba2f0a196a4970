#pragma once
// friction.yaml (docs/formats.md): the result of `ident friction`, read back by detection.
//
//   format: ident-friction/1
//   robot: robot.yaml                 # as given
//   model: paper                      # paper | odd | asymmetric
//   terms: [stribeck, temperature, load]  # extension, only when the model has any (FrictionTerms)
//   velocity_deadband: [0.002, ...]   # eps per joint, rad/s
//   observer_gain: [25, ...]          # K per joint, 1/s
//   regressor: filtered               # extension: filtered | plain (how it was fitted)
//   discretization: exact             # extension: exact | euler (the observer's step)
//   source: sensorless                # extension: sensorless | torque_sensor (docs/theory.md §11);
//   absent
//                                     # in older files, which are sensorless
//   torque_timing: held               # extension: sampled | held (ObserverOptions::torque_timing)
//   observer_velocity: from_positions # extension: logged | from_positions | lag_corrected
//   regressor_velocity: from_positions  # extension: logged | from_positions
//   velocity_window: 0.005            # extension: s, the from_positions regressor velocity's span
//                                     # (absent in older files: sampled, logged, logged)
//   logs: [a.csv, b.csv]              # extension: the logs fitted, as given
//   read: {columns: map.yaml, skip_rows: 0, allow_nan: false, drop_invalid_rows: true}
//                                     # extension: how they were read (columns only when given)
//   joints:
//     - name: joint1
//       coulomb: 3.1                  # tau_c, N·m           (paper, odd)
//       static: 4.0                   # tau_s, N·m
//       viscous: [b1, b2, b3]         # paper: b1 dq^3 + b2 dq^2 + b3 dq; odd: b2 dq|dq|
//       # asymmetric: positive: {coulomb, static, viscous} and negative: {...} instead,
//       # magnitudes positive for a dissipative joint (friction_model.hpp)
//       stribeck: {velocity: 0.031, exponent: 2}  # stribeck term: v_s (rad/s, > 0), delta (> 0)
//       reference_temperature: 31.5   # temperature term: T_ref, °C (joint level, also asymmetric)
//       temperature: {coulomb: -0.021, static: -0.03, viscous: [0, 0, -0.004]}  # p_T, per °C
//       load: 0.012                   # load term: mu, N·m of Coulomb per N·m of |tau_l|
//       # stribeck, temperature and load are per side: inside positive: / negative: (asymmetric)
//       offset: 0.1                   # extension, only when fitted with a constant column, N·m
//       stderr: {coulomb: .., static: .., viscous: [.., .., ..]}     # 1-sigma, same shape
//                                     # (with terms: stribeck, temperature, load too; no T_ref)
//       fit: {method: huber, samples: 51234, rms: 0.21, condition: 37.5, identifiable: true,
//             rank: 5, r2: 0.98, breakaway_events: 12}              # rank, r2, events: extensions
//       not_identifiable: {static: "no breakaway events"}           # only when identifiable: false
//       envelope:                     # extension: the fit logs' residual (ResidualEnvelope)
//         quantile: 0.999
//         rest: 1.6                   # N·m; null when rest_samples is 0
//         rest_samples: 10001
//         speed: [0.12, 0.24, 1.7]    # rad/s, bin upper edges, increasing
//         moving: [2.1, 0.95, 0.69]   # N·m per bin
//         moving_samples: [7293, 6323, 10940]
//
// A parameter the data cannot identify is `null`, listed in `not_identifiable` with the reason,
// and the joint's fit says `identifiable: false`. Names in not_identifiable are those of
// friction_parameter_names() ("static", "positive.coulomb", "temperature.coulomb", "load", ...),
// and "stribeck.velocity" (or "positive.stribeck.velocity", ...) for a Stribeck velocity the data
// could not give. The keys of a term are written exactly when `terms` lists it, in the order
// above; reading, a term key without its term in `terms` (or the reverse) is an error, so a file
// without terms reads and writes as before the terms existed.
//
// Writing is deterministic (fixed key order, numbers in the shortest form that reads back to the
// same double, strings quoted only when needed), so the same result gives the same bytes and
// write -> read -> write is the identity. Reading is strict like robot.yaml: an unknown key, a
// missing key, a wrong type or size is an InputError "path:line:col: key 'joints[2].coulomb': ...".

#include <Eigen/Core>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ident/observe/fit_method.hpp"
#include "ident/observe/friction_source.hpp"
#include "ident/observe/regressor_kind.hpp"
#include "ident/observe/velocity_source.hpp"
#include "ident/observe/discretization.hpp"
#include "ident/observe/friction_model.hpp"
#include "ident/observe/torque_timing.hpp"

namespace ident {

struct FrictionFitInfo {
  FitMethod method = FitMethod::kLeastSquares;
  std::size_t samples = 0;           ///< rows fitted
  double rms = 0.0;                  ///< N·m, residual RMS of the fit
  double condition = 0.0;            ///< of the column-scaled regressor
  bool identifiable = true;          ///< false when any parameter is not identifiable
  int rank = 0;                      ///< of the regressor (extension)
  double r2 = 0.0;                   ///< of the fit (extension)
  std::size_t breakaway_events = 0;  ///< events behind `static` (extension)
};

/// The residual of the fit's own logs, |tau_ext| after the friction model, per joint (docs/
/// detector.md "Thresholds from the fit"): what a collision-free run of this arm looks like to
/// the detector. Written by `ident friction`, optional in friction.yaml (`envelope:` per joint).
/// Robust quantiles, so that a stray contact in a fit log does not set the bound.
struct ResidualEnvelope {
  double quantile = 0.999;       ///< fraction of samples under each bound below
  double rest = 0.0;             ///< N·m, |residual| quantile while the joint does not slip
                                 ///< (NaN when rest_samples is 0: written `null`)
  std::size_t rest_samples = 0;  ///< samples behind `rest`
  /// Upper edges of the speed bins, rad/s, increasing; bin i holds |dq| in (speed[i-1], speed[i]]
  /// (bin 0 from the velocity deadband). Same size as `moving` and `moving_samples`.
  Eigen::VectorXd speed;
  Eigen::VectorXd moving;                   ///< N·m, |residual| quantile per speed bin
  std::vector<std::size_t> moving_samples;  ///< samples per speed bin
};

struct JointFriction {
  std::string name;
  JointFrictionParameters params;  ///< NaN: not identifiable
  /// 1-sigma, NaN where unknown; nullopt: no `stderr` key (the key is written when present).
  std::optional<JointFrictionParameters> standard_error = JointFrictionParameters{};
  bool has_offset = false;  ///< params.offset was fitted (offset column)
  bool has_fit = true;
  FrictionFitInfo fit;
  std::map<std::string, std::string> not_identifiable;  ///< parameter name -> reason
  std::optional<ResidualEnvelope> envelope;             ///< nullopt: not written (older files)
};

/// How the fit read its logs (`read:` in friction.yaml, optional): later commands that read logs
/// for this friction model warn when they read them otherwise.
struct LogReadOptions {
  std::string columns;  ///< the column map as given; "" = none
  std::size_t skip_rows = 0;
  bool allow_nan = false;
  bool drop_invalid_rows = false;
};

struct FrictionFile {
  std::string robot;
  FrictionModelType model = FrictionModelType::kPaper;
  /// Optional terms of the model (extension `terms: [stribeck, temperature, load]`, written only
  /// when any); the joints' params then carry the terms' parameters (friction_model.hpp).
  FrictionTerms terms;
  Eigen::VectorXd velocity_deadband;             ///< rad/s, per joint
  Eigen::VectorXd observer_gain;                 ///< 1/s, per joint
  std::optional<RegressorKind> regressor;        ///< nullopt: not written
  std::optional<Discretization> discretization;  ///< nullopt: not written (read as exact)
  /// nullopt: not written; a file without the key is sensorless.
  std::optional<FrictionSource> source;
  [[nodiscard]] bool from_torque_sensor() const { return source == FrictionSource::kTorqueSensor; }
  /// How the fit read the logs' time (docs/identification.md "Time alignment"); nullopt = not
  /// written, read as sampled / logged / logged (the behaviour before these keys existed).
  std::optional<TorqueTiming> torque_timing;
  std::optional<ObserverVelocity> observer_velocity;
  std::optional<RegressorVelocity> regressor_velocity;
  double velocity_window = 0.0;        ///< s; 0 = not written
  std::vector<std::string> logs;       ///< not written when empty
  std::optional<LogReadOptions> read;  ///< nullopt: not written (older files)
  std::vector<JointFriction> joints;
};

/// The YAML text of `file` (deterministic).
/// @throws std::invalid_argument when velocity_deadband / observer_gain sizes differ from joints.
[[nodiscard]] std::string format_friction_yaml(const FrictionFile& file);

/// Writes format_friction_yaml(file) to `path` atomically, refusing to overwrite any of `inputs`.
/// @throws InputError naming `path` on failure.
void write_friction_yaml(const std::string& path, const FrictionFile& file,
                         const std::vector<std::string>& inputs = {});

/// Reads friction.yaml. @throws InputError "path:line:col: key '...': ..." (see above).
[[nodiscard]] FrictionFile read_friction_yaml(const std::string& path);
/// As read_friction_yaml, from text; `path` only names the place in messages.
[[nodiscard]] FrictionFile parse_friction_yaml(std::string_view yaml, const std::string& path);

}  // namespace ident
