#pragma once
// The excitation criterion (docs/excite.md): the information of the chosen parameter set,
//
//   F = sum_k Ybar_k^T Ybar_k,     Ybar_k = S^-1 Y_k U          (criterion: log det F)
//
// with Y_k (n×p) the stacked regressor of sample k, the same columns the fits use:
//   friction  per joint j the odd-model columns [tau_c, tau_s, b1, b2, b3] of
//             ident/observe/friction_model.hpp (5n), regions from ident/observe/regions.hpp;
//   payload   the payload's 10 joint-torque columns (payload_torque.hpp, from
//             ident/model/payload_regressor.hpp);
//   dynamics  the rigid-body inertial columns of ident/dynamics/regressor.hpp (10 per link +
//             n armatures), reduced to its base set (below);
// S = diag(noise * torque_limit_j) (the torque noise each joint is assumed to have) and U the
// diagonal of parameter units (friction: 0.01 torque_limit_j N·m for tau_c and tau_s, the same
// divided by v_lim^3, v_lim^2, v_lim for b1, b2, b3; payload: 1 kg, 0.1 kg·m, 0.01 kg·m²; links:
// the URDF mass m_i, 0.1 m_i kg·m, 0.01 m_i kg·m², armatures 0.01 kg·m²), so that units do not
// decide. F^-1 is the covariance of the
// parameters in those units for white torque noise of that size: sqrt(diag F^-1) * U is the
// expected standard deviation of each parameter.
//
// Base set, once per model: the rigid-body columns are ident/dynamics/base_parameters.hpp's
// independent ones (ordered, Gautier 1990); a payload column is kept when it is independent of
// those (ordered orthogonalisation of Ybar over random states), so with `dynamics` the payload is
// folded into the last link. Only the kept columns enter F. Friction columns are always kept:
// whether a log supports them is a property of the log (report.unidentified).

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "ident/excite/excitation.hpp"
#include "ident/io/log.hpp"
#include "ident/model/dynamics.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/friction_model.hpp"

namespace ident::excite {

struct ParameterSet {
  bool friction = false;
  bool payload = false;
  bool dynamics = false;
  [[nodiscard]] bool empty() const { return !friction && !payload && !dynamics; }
};
/// "friction,payload,dynamics" (any non-empty combination, any order); false on anything else.
[[nodiscard]] bool parse_parameter_set(const std::string& text, ParameterSet& set);
[[nodiscard]] std::string to_string(const ParameterSet& set);

struct InformationOptions {
  double noise = 0.01;             ///< torque noise per joint, fraction of torque_limit
  double deadband = 0.01;          ///< eps, rad/s: |dq| below is at rest (regions)
  double lookahead = 0.1;          ///< s: rest followed by motion within this is breakaway
  double min_rest = 0.2;           ///< s at rest before a start counts as a breakaway event
  Eigen::VectorXd velocity_limit;  ///< rad/s per joint (friction column units)
};

/// Per-sample friction state: region and sgn(tau_h) per joint (n×K).
struct FrictionStates {
  std::vector<Region> region;   ///< column-major n×K
  Eigen::MatrixXd hold;         ///< n×K, sgn of the holding torque in {-1, 0, 1}
  std::vector<int> breakaways;  ///< per joint: rests of >= min_rest followed by slip
};
/// Regions as the friction fit classifies them without dq_des (rest followed by motion within
/// the lookahead is breakaway, classify_regions), hold sign = the direction of the last slip
/// before a stick sample and of the next slip at a breakaway.
[[nodiscard]] FrictionStates friction_states(const Eigen::VectorXd& t, const Eigen::MatrixXd& dq,
                                             const InformationOptions& options);

/// What a trajectory or a log tells about the parameters.
struct InformationReport {
  double log_det = 0.0;    ///< log det F (-inf when singular)
  double condition = 0.0;  ///< cond(F)^(1/2) = cond(Ybar) over the kept columns
  int rank = 0;            ///< numerical rank of F (relative tolerance 1e-10 on eigenvalues)
  std::vector<std::string> names;  ///< kept parameters, column order
  Eigen::VectorXd stddev;  ///< expected 1-sigma per kept parameter, SI units (NaN: unidentified)
  std::vector<std::string> unidentified;  ///< kept parameters the data do not determine
  std::vector<int> breakaways;            ///< per joint (friction only)
  Eigen::Index samples = 0;
};

class InformationModel {
 public:
  /// @pre set non-empty, options.velocity_limit of size n (or empty: 1 rad/s).
  InformationModel(const RobotModel& model, const ParameterSet& set,
                   const InformationOptions& options);
  ~InformationModel();
  InformationModel(InformationModel&&) noexcept;

  [[nodiscard]] int dof() const;
  [[nodiscard]] int columns() const;  ///< kept columns p
  [[nodiscard]] const std::vector<std::string>& names() const;
  [[nodiscard]] const Eigen::VectorXd& units() const;  ///< U of the kept columns
  [[nodiscard]] const InformationOptions& options() const;
  [[nodiscard]] const ParameterSet& set() const;

  /// Ybar (n×p) at one sample; `region` and `hold` per joint (size n). Not thread-safe (owns
  /// buffers).
  void regressor(const VectorCRef& q, const VectorCRef& dq, const VectorCRef& ddq,
                 const Region* region, const double* hold, Eigen::Ref<Eigen::MatrixXd> Y);

  /// F of samples (t, q, dq, ddq: n×K) with their friction states.
  [[nodiscard]] Eigen::MatrixXd information(const Eigen::MatrixXd& q, const Eigen::MatrixXd& dq,
                                            const Eigen::MatrixXd& ddq,
                                            const FrictionStates& states);

  /// The report of F (log det, condition, rank, stddev, unidentified).
  [[nodiscard]] InformationReport report(const Eigen::MatrixXd& F) const;

  /// The whole chain on a sampled trajectory.
  [[nodiscard]] InformationReport score(const TrajectorySamples& s);
  /// ... and on a log: ddq from a central difference of dq over +-`smooth` s (the log carries no
  /// acceleration), friction states from its dq.
  [[nodiscard]] InformationReport score(const Log& log, double smooth = 0.01);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// log det of a symmetric positive semi-definite F (-inf when not positive definite).
[[nodiscard]] double log_det(const Eigen::MatrixXd& F);

/// One line per log for the fit commands (`ident dynamics`): the criterion of `ident excite
/// --check --for <set>` with the default options (friction units from the URDF's velocity limits,
/// else 1 rad/s): "log det F X (Y per sample), condition C, rank r/p[, k unidentified]".
[[nodiscard]] std::vector<std::string> check_summaries(const RobotModel& model,
                                                       const std::vector<Log>& logs,
                                                       const ParameterSet& set);

}  // namespace ident::excite
