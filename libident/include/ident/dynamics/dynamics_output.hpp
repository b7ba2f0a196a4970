#pragma once
// What `ident dynamics` writes (docs/dynamics.md as documented in docs/dynamics.md §6):
//
//   format_corrected_robot_yaml   ident-robot/1: the input's keys, `urdf:` naming the corrected
//                                 URDF, `armature` (and `drive_gain` when given) updated.
//   format_corrected_urdf         the input URDF's text with only the chain bodies' <inertial>
//                                 elements replaced (mass, CoM origin with rpy 0, inertia about the
//                                 CoM in link axes); links folded into a body lose their
//                                 <inertial> (their mass is in the body's); every other byte kept.
//   format_base_parameter_yaml    ident-base-parameters/1: per base parameter its combination,
//                                 value, LS value and 1-sigma, URDF value; rank, condition number,
//                                 the directions held at the URDF, per link the divergence.
//   format_dynamics_metrics       per joint rms / r2, nominal and corrected, fit and held out.
//   format_dynamics_report        the same and the per-link inertials as one HTML page.
//
// Every function is pure (text out); the caller writes atomically (core/atomic_file.hpp).

#include <optional>
#include <string>
#include <vector>

#include "ident/dynamics/dynamics_fit.hpp"
#include "ident/model/robot_model.hpp"

namespace ident {

struct DynamicsOutputInputs {
  const RobotModel* model = nullptr;
  const DynamicsFitResult* fit = nullptr;
  std::string urdf_file_name;                 ///< as R2's `urdf:` writes it (beside R2)
  std::optional<Eigen::VectorXd> drive_gain;  ///< N·m/A per joint, replaces the current gains
  std::string command;
  std::string version;
};

[[nodiscard]] std::string format_corrected_robot_yaml(const DynamicsOutputInputs& in);
/// @throws InputError naming the URDF when a chain link's element cannot be found in its text.
[[nodiscard]] std::string format_corrected_urdf(const DynamicsOutputInputs& in);
[[nodiscard]] std::string format_base_parameter_yaml(const DynamicsOutputInputs& in);
[[nodiscard]] std::string format_dynamics_metrics(
    const DynamicsOutputInputs& in, const std::vector<JointPrediction>& validate_nominal,
    const std::vector<JointPrediction>& validate_corrected);

/// A self-contained HTML page (no scripts, no external files): the fit's summary, per joint rms and
/// r2 nominal vs corrected (fit rows and held out), per link the URDF's and the corrected
/// inertials, the base parameters and the held directions. With `series` (nominal and corrected,
/// one per joint, from predict_dynamics on the held-out logs), a plot per joint of the measured
/// and both predicted torques over the first held-out log.
struct PredictionPlots {
  const std::vector<PredictionSeries>* nominal = nullptr;
  const std::vector<PredictionSeries>* corrected = nullptr;
  std::string log;  ///< the first held-out log's path, for the caption
};
[[nodiscard]] std::string format_dynamics_report(
    const DynamicsOutputInputs& in, const std::vector<JointPrediction>& validate_nominal,
    const std::vector<JointPrediction>& validate_corrected,
    const std::vector<std::string>& validate_logs, const PredictionPlots& plots = {});

/// The URDF text `urdf` with link `link`'s <inertial> element replaced by `inertial` (a complete
/// element, or empty to remove it); inserted as the link's first child when it has none.
/// Comments are skipped when searching. @throws InputError (path `where`) when the link is absent.
[[nodiscard]] std::string replace_link_inertial(const std::string& urdf, const std::string& link,
                                                const std::string& inertial,
                                                const std::string& where);

}  // namespace ident
