#pragma once
// The limits an excitation trajectory must respect at every sample (docs/excite.md):
//   lower_j <= q_j <= upper_j        URDF position limits reduced by the margin on both sides
//   |q'_j|  <= velocity_j            URDF `velocity` (or the --velocity-limit flag)
//   |q''_j| <= acceleration_j        the --acceleration-limit flag (default 3 rad/s²)
//   |tau_j| <= torque_j              robot.yaml `torque_limit` (else the URDF `effort`), for the
//                                    torque the model predicts, tau = M(q) q'' + C q' + g
//                                    (rigid body + armature, no friction; ident/model/dynamics.hpp)

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ident/excite/excitation.hpp"
#include "ident/model/robot_model.hpp"

namespace ident::excite {

struct LimitOptions {
  double margin = 0.05;                   ///< rad, taken off each end of every position range
  std::vector<double> velocity;           ///< rad/s: empty (URDF), one value, or one per joint
  std::vector<double> acceleration{3.0};  ///< rad/s²: one value or one per joint
  std::vector<double> start;              ///< rad: empty (middle of each range) or one per joint
};

struct Limits {
  Eigen::VectorXd start, lower, upper, velocity, acceleration, torque;  ///< size n each
};

/// The limits of `model` under `options`.
/// @throws InputError naming the joint and the limit when they are impossible: a range no wider
///   than twice the margin, a start pose outside the reduced range, no velocity limit, a
///   torque limit below the gravity torque at the start pose; or a list of the wrong length.
[[nodiscard]] Limits make_limits(const RobotModel& model, const LimitOptions& options);

/// How much of each limit a trajectory uses, per joint: the largest |q'|/velocity,
/// |q''|/acceleration, |tau|/torque over all samples, and the largest position excess beyond
/// [lower, upper] (rad; <= 0 inside).
struct LimitUse {
  Eigen::VectorXd position_excess, velocity, acceleration, torque;
  /// True when every sample is within every limit (ratios <= 1 + 1e-9, excess <= 1e-9 rad).
  [[nodiscard]] bool ok() const;
  /// "joint 3 velocity 1.02 of the limit" for the first violation, "" when ok().
  [[nodiscard]] std::string first_violation() const;
};
[[nodiscard]] LimitUse check_limits(const RobotModel& model, const Limits& limits,
                                    const TrajectorySamples& s);

/// The model's torque M q'' + C q' + g of every sample (n×K).
[[nodiscard]] Eigen::MatrixXd predicted_torque(const RobotModel& model, const TrajectorySamples& s);

}  // namespace ident::excite
