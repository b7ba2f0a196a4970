#pragma once
// payload.yaml (docs/formats.md): the result of `ident payload`, read back by detection.
//
//   format: ident-payload/1
//   frame: flange                      # the tip link; the frame of com and inertia
//   mass: 2.013                        # kg
//   com: [0.001, -0.002, 0.081]        # m, in the tip link frame
//   inertia: [ixx, iyy, izz, ixy, ixz, iyz]   # optional, about the com, tip axes, kg·m²
//   stderr: {mass: .., com: [.., .., ..], inertia: [...]}   # 1-sigma; inertia only with inertia
//   fit: {method: dynamic, samples: 41250, rms: 0.06,       # method: static | dynamic
//         solver: ls, condition: 7.9, rank: 4, r2: 0.93, identifiable: true}   # extensions
//   # extensions, all optional:
//   robot: robot.yaml                  # as given
//   friction: friction.yaml            # as given
//   logs: [a.csv]
//   not_identifiable: {com.z: "reason"}   # names: mass, com.x|y|z, inertia.xx|yy|zz|xy|xz|yz
//   physical: {consistent: true, checked: [mass, com], violations: []}
//   cross_check:                       # the other method's estimate (--method both)
//     mass: ..
//     com: [..]
//     inertia: [..]                    # optional
//     stderr: {mass: .., com: [..]}
//     fit: {method: static, ...}
//
// A value the data cannot identify is `null` and must be listed in not_identifiable with the
// reason (a null without a reason is an error); in cross_check, nulls need no reason. The reader
// does not judge physics (an unloaded robot may well come out at -0.02 kg): `physical` says.
//
// Only format, frame, mass and com are required, so a payload known from its datasheet can be
// written by hand. Writing is deterministic (fixed key order, numbers in the shortest form that
// reads back to the same double), so write -> read -> write is the identity. Reading is strict:
// an unknown or duplicate key, a wrong type or list size is an InputError
// "path:line:col: key 'stderr.com[1]': ...".

#include <Eigen/Core>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ident/observe/fit_method.hpp"
#include "ident/payload/payload_method.hpp"

namespace ident {

/// mass (kg), com (m, tip frame), inertia about the com (kg·m², [xx, yy, zz, xy, xz, yz]).
/// NaN marks a value that is not known (`null` in the file).
struct PayloadValues {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 1> inertia = Eigen::Matrix<double, 6, 1>::Zero();
};

struct PayloadFitInfo {
  PayloadMethod method = PayloadMethod::kDynamic;
  std::size_t samples = 0;                      ///< regression rows (joint-samples) fitted
  double rms = 0.0;                             ///< N·m, residual RMS over those rows
  FitMethod solver = FitMethod::kLeastSquares;  ///< extension (written with the others)
  double condition = 0.0;      ///< extension: of the column-scaled regressor (NaN = not written)
  int rank = 0;                ///< extension
  double r2 = 0.0;             ///< extension (NaN = null)
  bool identifiable = true;    ///< extension
  bool has_extensions = true;  ///< write / was read with solver, condition, rank, r2, identifiable
};

struct PayloadCrossCheck {
  PayloadValues value;
  bool has_inertia = false;
  PayloadValues standard_error;
  PayloadFitInfo fit;
};

struct PayloadFile {
  std::string frame;
  PayloadValues value;
  bool has_inertia = false;
  bool has_stderr = true;
  PayloadValues standard_error;
  bool has_fit = true;
  PayloadFitInfo fit;
  // Extensions ("" / empty = not written).
  std::string robot;
  std::string friction;
  std::vector<std::string> logs;
  std::map<std::string, std::string> not_identifiable;  ///< value name -> reason
  bool has_physical = false;
  bool physical_consistent = true;
  std::vector<std::string> physical_checked;
  std::vector<std::string> physical_violations;
  std::optional<PayloadCrossCheck> cross_check;
};

/// The names not_identifiable may use: mass, com.x, com.y, com.z, inertia.xx ... inertia.yz.
[[nodiscard]] const std::vector<std::string>& payload_value_names();

/// The YAML text of `file` (deterministic).
[[nodiscard]] std::string format_payload_yaml(const PayloadFile& file);

/// Writes format_payload_yaml(file) to `path` atomically, refusing to overwrite any of `inputs`.
/// @throws InputError naming `path` on failure.
void write_payload_yaml(const std::string& path, const PayloadFile& file,
                        const std::vector<std::string>& inputs = {});

/// Reads payload.yaml. @throws InputError "path:line:col: key '...': ..." (see above).
[[nodiscard]] PayloadFile read_payload_yaml(const std::string& path);
/// As read_payload_yaml, from text; `path` only names the place in messages.
[[nodiscard]] PayloadFile parse_payload_yaml(std::string_view yaml, const std::string& path);

}  // namespace ident
