#pragma once
// The steps of fit_payload() (payload_fit.cpp reads as their list), private to ident_payload:
//   check_payload_inputs, payload_setup, solve_payload   payload_fit.cpp
//   accumulate_payload_log (rest poses, slip rows)       payload_rows.cpp
//   diagnose_identifiability (unobserved directions)     payload_identifiability.cpp
//   residual_rms, payload_values, unknown_values         payload_values.cpp
//   check_rest_poses                                     payload_rest.cpp

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "ident/model/dynamics.hpp"
#include "ident/model/payload_regressor.hpp"
#include "ident/payload/payload_fit.hpp"
#include "ident/payload/regressor_filter.hpp"

namespace ident::payload_steps {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// The slip law of one joint from friction.yaml, or `known = false`.
struct JointLaw {
  bool known = false;
  std::string missing;  // why not known
  JointFrictionParameters params;
  double band_pos = kNaN, band_neg = kNaN;  // tau_s for holding torques > 0 / < 0 (N·m, magnitudes)
};

/// What fit_payload fixes before it reads the logs.
struct PayloadSetup {
  int n = 0;  // joints
  int m = 0;  // parameters: 4 or 10
  PayloadMethod method = PayloadMethod::kDynamic;
  bool dynamic = true;
  bool with_inertia = false;
  bool robust = false;
  ObserverOptions obs;        // observer settings (friction file's unless overridden)
  Eigen::VectorXd K;          // per-joint observer gain, 1/s
  Eigen::VectorXd eps;        // friction file's deadband, rad/s
  Eigen::VectorXd vmin;       // max(eps, min_speed): slower samples give no rows
  std::vector<JointLaw> law;  // per joint
};

/// What the rows of all logs accumulate.
struct PayloadRows {
  PayloadRows(int n, int m)
      : ls(m),
        G(Eigen::MatrixXd::Zero(m, m)),
        Gj(static_cast<std::size_t>(n), Eigen::MatrixXd::Zero(m + 1, m + 1)) {
    rows.m = m;
  }
  StreamingLeastSquares ls;
  RegressionRows rows;              // kept for a robust fit
  Eigen::MatrixXd G;                // weighted Gram matrix, for the diagnosis
  std::vector<Eigen::MatrixXd> Gj;  // unweighted [Phi y], per joint
  Eigen::Matrix3d gscatter =
      Eigen::Matrix3d::Zero();  // gravity direction in the tip frame, over used samples
  Eigen::Vector3d gsum = Eigen::Vector3d::Zero();
  std::size_t gcount = 0;
  double inflation_sum = 0.0;
  std::vector<RestPose> rest_poses;
};

/// Buffers built once per fit and reused by every log and the rest-pose check.
struct PayloadWorkspace {
  PayloadWorkspace(const RobotModel& model, int m, PayloadMethod method)
      : ws(model),
        reg{PayloadRegressor(model.dof()), PayloadRegressor(model.dof())},
        filter(model.dof(), method),
        row(m),
        aug(m + 1),
        g_base(model.gravity().normalized()) {}
  DynamicsWorkspace ws;
  PayloadRegressor reg[2];
  PayloadRegressorFilter filter;
  Eigen::VectorXd row, aug;
  Eigen::Vector3d g_base;
};

/// Eigen-decomposition of the Gram matrix of the selected columns, each scaled by its reference
/// size (`reference`) or by 1 / its norm (otherwise).
struct ScaledSpectrum {
  std::vector<int> cols;         // selected column indices
  Eigen::VectorXd scale;         // 1 / column norm
  Eigen::VectorXd eigenvalues;   // ascending
  Eigen::MatrixXd eigenvectors;  // columns
  double condition = kInf;
};

[[nodiscard]] ScaledSpectrum scaled_spectrum(const Eigen::MatrixXd& G,
                                             const std::vector<bool>& select, bool reference);

/// @throws InputError when a log or the friction file does not match the robot, or an option is
/// unusable (message names the log or the option).
void check_payload_inputs(const RobotModel& model, const std::vector<Log>& logs,
                          const FrictionFile& friction, const PayloadFitOptions& opt);

/// Parameters, observer, speeds, and per joint the friction law and weight (res.joints sized,
/// their weights set; notes for joints without a law or a fit rms).
[[nodiscard]] PayloadSetup payload_setup(const RobotModel& model, const FrictionFile& friction,
                                         const PayloadFitOptions& opt, PayloadFitResult& res);

/// One log (index li): its observer, rest poses (into rows.rest_poses) and slip rows.
void accumulate_payload_log(const RobotModel& model, const Log& log, std::size_t li,
                            const FrictionFile& friction, const PayloadSetup& setup,
                            const PayloadFitOptions& opt, PayloadWorkspace& work, PayloadRows& rows,
                            PayloadFitResult& res);

/// The parameters the rows can identify: select = false (and a reason) for those they cannot;
/// res.reference_condition and res.unobserved filled.
void diagnose_identifiability(const RobotModel& model, const PayloadSetup& setup,
                              const PayloadFitOptions& opt, const PayloadRows& rows,
                              PayloadFitResult& res, std::vector<bool>& select,
                              std::vector<std::string>& reason);

/// res.rms and every joint's rms: the unweighted residual with theta's unknown entries at 0.
void residual_rms(const PayloadSetup& setup, const PayloadRows& rows, PayloadFitResult& res);

/// Mass, centre of mass, inertia about it (res.value) with first-order standard errors
/// (res.standard_error).
void payload_values(const PayloadSetup& setup, PayloadFitResult& res);

/// res.not_identifiable (payload.yaml keys) and res.identifiable, from the parameters' reasons.
void unknown_values(const PayloadSetup& setup, const std::vector<std::string>& reason,
                    PayloadFitResult& res);

/// The rest poses against the estimate (res.rest, RestPoseCheck) and the rest-only estimate.
void check_rest_poses(const RobotModel& model, const PayloadSetup& setup,
                      const PayloadFitOptions& opt, PayloadWorkspace& work,
                      std::vector<RestPose> poses, PayloadFitResult& res);

}  // namespace ident::payload_steps
