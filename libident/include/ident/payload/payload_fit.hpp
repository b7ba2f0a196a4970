#pragma once
// fit_payload(): robot + friction + logs -> payload mass, centre of mass (and inertia)
// (docs/theory.md §9, docs/payload.md), the core of `ident payload`.
//
// Per log, the momentum observer (K and discretization from friction.yaml unless overridden)
// gives r, a first-order low-pass of u = tau_f + u_pi (+ contacts). Friction is known from
// friction.yaml only while a joint SLIPS: at rest the friction is the holding torque, anything in
// [-tau_s, tau_s], which no model predicts and which is as large as the payload's torque on a
// typical arm; and just above standstill real friction rises steeply (Stribeck, pre-sliding),
// which the polynomial law does not follow. So a joint's rows come only from its slip segments
// (|dq_j| >= max(eps_j, min_speed), one sign of dq_j, no excluded sample and no time gap > 3
// median steps), and the filter is RESTARTED at the start of each segment k0: by linearity of
// the observer's recursion,
//
//   y_k = r_k - Phi_a(k, k0) r_k0 - F_k0[tau_f]_k = Phi_k pi        (k > k0, inside the segment)
//
// with Phi_a(k, k0) the product of the steps' a (the free response of r from its value at k0),
// F_k0 the observer's filter started from zero at k0, tau_f the slip law of friction.yaml at the
// logged dq, and Phi the filtered payload regressor started at k0 (regressor_filter.hpp). Exact
// up to the observer's own quadrature error, O(K h^2); no acceleration is needed.
//
// Methods:
//   kDynamic  Phi = F[dP/dt + [Yg 0] - Ct]: all slip samples; [m, m c] (4) or, with `inertia`,
//             also the 6 inertia terms about the tip origin (10).
//   kStatic   Phi = F[Yg]: only samples where the arm moves slowly (every joint |dq| <=
//             slow_velocity and |ddq| <= slow_acceleration, ddq by a central difference over
//             +-acceleration_window): the payload's inertial torque is then neglected.
//
// Rows are weighted per joint by 1/sigma_j, sigma_j = friction.yaml's fit.rms of that joint (the
// residual level of the friction model; `weights = false` gives every joint weight 1). Fit:
// StreamingLeastSquares (rank, column-scaled condition, covariance), optionally Huber/Cauchy from
// the LS solution (robust.hpp).
//
// Identifiability: the regressor's columns are expressed in reference units (the torque of 1 kg,
// of 1 kg moved by 0.1 m, of 0.01 kg·m²), so that a parameter no torque depends on keeps a tiny
// column (scaling columns to unit norm would hide it). A good excitation gives a condition number
// of 2-4 in these units. While the selected parameters have directions whose singular value ratio
// is below 1/max_condition (1/max_condition_inertia for directions mostly in the inertia terms,
// which are inherently seen ~100x less than the mass), that null subspace
// is reported (UnobservedDirections: which combinations the torques do not see, why, which poses
// would observe them); k pivot parameters are left out so that what the data do determine is
// solved without bias, and every parameter the subspace touches is reported unknown (NaN, never a
// number fitted to noise). Fewer than min_rows_per_parameter rows per parameter: nothing is
// identifiable. The reported `condition` is the least-squares one (column-scaled), as for friction.
//
// Standard errors: the LS ones, multiplied by sqrt((1 + a)/(1 - a)) with a = exp(-K h) at the
// median step (stderr_inflation): the residual of a filtered equation is correlated over ~1/K
// seconds, which the LS formula ignores. Then propagated to c = (m c)/m and to the inertia about
// the centre of mass to first order.
//
// Rest poses (every joint at rest for >= min_rest s; the mean of the lag-free u_direct over the
// second half): not fitted, but checked: the holding friction the estimate implies there,
// u_rest - Yg pi_4, must lie within +-tau_s of friction.yaml on every joint (RestPoseCheck).
// The rest poses alone also give a gravity-only LS estimate, with a hard bound on its error from
// the unknown holding friction (|f_j| <= tau_s,j): reported, not used.

#include <Eigen/Core>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ident/fit/friction_fit.hpp"
#include "ident/fit/least_squares.hpp"
#include "ident/fit/robust.hpp"
#include "ident/io/log.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/filter.hpp"
#include "ident/observe/friction_yaml.hpp"
#include "ident/payload/consistency.hpp"
#include "ident/payload/excitation_poses.hpp"
#include "ident/payload/payload_yaml.hpp"
#include "ident/payload/regressor_filter.hpp"

namespace ident {

struct PayloadFitOptions {
  PayloadMethod method = PayloadMethod::kDynamic;
  bool inertia = false;  ///< kDynamic: also fit the 6 inertia terms
  FitMethod solver = FitMethod::kLeastSquares;
  RobustOptions robust;  ///< loss set from `solver`
  Eigen::VectorXd gain;  ///< K per joint (size 1 or n), 1/s; empty: friction.yaml's observer_gain
  std::optional<Discretization>
      discretization;       ///< empty: friction.yaml's (exact when it says none)
  double min_speed = 0.05;  ///< rad/s: rows only where |dq_j| >= max(eps_j, min_speed)
  std::size_t min_rows_per_parameter =
      50;                          ///< fewer rows than this x parameters: nothing is identifiable
  double slow_velocity = 0.5;      ///< rad/s, kStatic
  double slow_acceleration = 0.5;  ///< rad/s², kStatic
  double acceleration_window = 0.05;  ///< s, half-width of the ddq difference
  double max_condition =
      100.0;  ///< in reference units (see below); beyond: a direction is not identifiable
  double max_condition_inertia = 1000.0;  ///< the same for directions mostly in the inertia terms
  double max_com_radius = 0.5;            ///< m, physical-consistency check
  bool weights = true;                    ///< weight joints by 1/friction fit rms
  std::vector<TimeSegment> exclude;       ///< left out (segments break there)
  double gap_factor = 3.0;                ///< a step longer than this x the median breaks segments
  double min_rest = 0.5;                  ///< s, rest poses for the rest check
  PoseSelectionOptions suggestions;       ///< candidates for "poses that would observe it"
  double rank_tolerance = 1e-9;
};

/// Parameter combinations the logged torques do not see: one null subspace of the regressor
/// (in reference units, condition beyond max_condition).
struct UnobservedDirections {
  Eigen::MatrixXd basis;  ///< m × k, unit columns in pi's units: the combinations not seen
  std::vector<double> singular_ratio;  ///< s / s_max of each (reference units)
  std::vector<std::string>
      description;         ///< each in reference units, e.g. "0.93 m c_x - 0.38 m c_y"
  std::vector<int> fixed;  ///< k parameters left out of the fit (pivots), so the rest is solvable
  std::vector<int>
      confounded;  ///< every parameter the subspace touches (projection >= 0.1): reported unknown
  bool gravity_axis =
      false;  ///< the CoM component along gravity is among them (one flange orientation)
  Eigen::Vector3d gravity_tip = Eigen::Vector3d::Zero();  ///< that gravity direction, tip frame
  std::string reason;  ///< the sentence for not_identifiable: what, why, which poses would fix it
  std::vector<Eigen::VectorXd>
      suggested_poses;  ///< poses that observe it (gravity parameters only)
};

struct RestPose {
  std::size_t log = 0;
  double t0 = 0.0, t1 = 0.0;  ///< the averaged interval, s
  Eigen::VectorXd q;          ///< mean q, rad
  Eigen::VectorXd u;          ///< mean u_direct (= tau_m - g at rest), N·m
  Eigen::VectorXd
      friction;  ///< implied holding friction u - Yg pi_4, N·m (NaN without an estimate)
};

struct RestPoseCheck {
  std::vector<RestPose> poses;
  std::size_t checked = 0;           ///< joint-poses with a known tau_s
  std::size_t within_band = 0;       ///< of those, |implied friction| <= tau_s
  double max_ratio = 0.0;            ///< max |implied friction| / tau_s
  bool rest_only_available = false;  ///< >= 2 poses and a well-conditioned rest-only problem
  Eigen::Vector4d rest_only = Eigen::Vector4d::Constant(
      std::numeric_limits<double>::quiet_NaN());  ///< [m, m c] from the rest poses alone
  Eigen::Vector4d rest_only_bound = Eigen::Vector4d::Constant(
      std::numeric_limits<double>::quiet_NaN());  ///< its worst-case error from |f| <= tau_s
  double rest_only_condition = 0.0;
};

struct JointRows {
  std::size_t rows = 0;      ///< rows of this joint in the fit
  std::size_t segments = 0;  ///< slip segments used
  double weight = 1.0;       ///< 1/sigma_j
  double rms = 0.0;          ///< N·m, residual of this joint's rows at the estimate (unweighted)
};

struct PayloadFitResult {
  PayloadMethod method = PayloadMethod::kDynamic;
  FitMethod solver = FitMethod::kLeastSquares;
  bool inertia = false;
  Eigen::VectorXd theta;         ///< pi estimate (size 4 or 10), NaN where not identifiable
  Eigen::VectorXd theta_stderr;  ///< 1-sigma, inflated (see header)
  Eigen::MatrixXd
      covariance;  ///< of theta, inflated; NaN rows/cols likewise (diagonal only for robust fits)
  PayloadValues value;  ///< mass, com, inertia about the com (NaN where unknown)
  PayloadValues standard_error;
  LeastSquaresSolution ls;
  bool robust_used = false;
  RobustSolution robust;
  std::size_t rows = 0;
  double rms = 0.0;        ///< N·m, unweighted residual RMS over all rows
  double r2 = 0.0;         ///< of the weighted fit
  double condition = 0.0;  ///< column-scaled (least_squares.hpp), of the parameters fitted
  /// Of all parameters before any was removed, with the columns in reference units (1 kg,
  /// 0.1 kg·m, 0.01 kg·m²): the number compared with max_condition.
  double reference_condition = 0.0;
  int rank = 0;
  double stderr_inflation = 1.0;
  bool identifiable = true;
  std::vector<UnobservedDirections> unobserved;
  std::map<std::string, std::string> not_identifiable;  ///< payload.yaml value name -> reason
  PhysicalCheck physical;
  RestPoseCheck rest;
  std::vector<JointRows> joints;
  Eigen::VectorXd gain;  ///< K used, 1/s
  std::vector<std::string> notes;
};

/// Fits the payload on the tip link of `model` from `logs` (each with the model's joint count),
/// with the friction of `friction` (joint names and count must match the robot).
/// @throws InputError when a log or the friction file does not match the robot, or an option is
///         unusable (message names it). Non-identifiability is a result, not an exception.
[[nodiscard]] PayloadFitResult fit_payload(const RobotModel& model, const std::vector<Log>& logs,
                                           const FrictionFile& friction,
                                           const PayloadFitOptions& options);

/// payload.yaml contents for a result (fit, not_identifiable, physical); `cross_check`, when
/// given, is written as the other method's estimate. frame = the model's tip link.
[[nodiscard]] PayloadFile payload_file(const RobotModel& model, const PayloadFitResult& result,
                                       const PayloadFitResult* cross_check = nullptr);

}  // namespace ident
