#pragma once
// Base parameters of a RobotModel (docs/dynamics.md §2, Gautier 1990): the linear combinations of
// the 11 n inertial parameters pi that the joint torques can reveal.
//
// Y (regressor.hpp) is stacked over `samples` random states (q uniform within the joint limits,
// or [-pi, pi] without; |dq| <= speed, |ddq| <= acceleration; fixed seed). Its columns, scaled to
// unit norm, are taken in pi's own order: a column is independent when its residual after
// orthogonalisation against the columns already kept is above `tolerance` (column-pivoted QR of
// the kept set confirms the rank). Then, with Y_b the kept columns and Y_d the others,
//
//   Y_d = Y_b K_d  (exactly, on every state),   Y pi = Y_b beta,   beta = K pi = pi_b + K_d pi_d.
//
// Taking columns in pi's order gives the usual regrouping: later bodies' masses fold into earlier
// bodies' first moments and inertias, each armature into the inertia of its own link about the
// joint axis ("Izz1 + Ia1"). A column that is zero on every state (a parameter no motion reveals,
// such as body 1's mass) is in no combination.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ident/model/robot_model.hpp"

namespace ident {

struct BaseParameterOptions {
  int samples = 2000;               ///< random states
  unsigned seed = 1;                ///< fixed: the same model gives the same base set
  double speed = 2.0;               ///< rad/s (m/s), bound of the random dq
  double acceleration = 5.0;        ///< rad/s² (m/s²), bound of the random ddq
  double tolerance = 1e-7;          ///< relative residual below which a column counts as dependent
  double coefficient_zero = 1e-10;  ///< |K_d| entries below this are set to 0
};

struct BaseParameters {
  int rank = 0;                     ///< r
  int parameters = 0;               ///< 11 n
  std::vector<int> independent;     ///< r indices into pi (ascending)
  std::vector<int> unidentifiable;  ///< parameters with a zero column (in no combination)
  Eigen::MatrixXd K;                ///< r x 11 n, beta = K pi
  std::vector<std::string> names;   ///< r texts, "Izz1 + Ia1 + 0.6127 m2", in pi's names
  double condition = 0.0;           ///< of the column-scaled random-state base regressor
  /// (1/rows) Y_b^T Y_b over the random states: the reference excitation of each direction.
  Eigen::MatrixXd gram;
};

/// @throws std::invalid_argument for samples < 1.
[[nodiscard]] BaseParameters compute_base_parameters(const RobotModel& model,
                                                     const BaseParameterOptions& options = {});

/// The text of beta = K.row(i) pi with `names` (pi's names): the independent parameter first,
/// then "+ c name" / "- c name" with 6 significant digits, coefficient 1 omitted.
[[nodiscard]] std::string combination_text(const Eigen::Ref<const Eigen::RowVectorXd>& row,
                                           int independent, const std::vector<std::string>& names);

/// How much a set of logs excites each direction of beta, relative to the random states:
/// the generalized eigenproblem  G_log v = lambda G_random v  (both per-row Grams of Y_b), sorted
/// ascending. lambda = 1: as excited as by random states; lambda << 1: hardly seen.
struct Excitation {
  Eigen::VectorXd lambda;      ///< r, ascending
  Eigen::MatrixXd directions;  ///< r x r, column i = v_i (G_random-normalised)
};
/// @pre gram_log is r x r, symmetric positive semi-definite.
[[nodiscard]] Excitation relative_excitation(const BaseParameters& base,
                                             const Eigen::MatrixXd& gram_log);

}  // namespace ident
