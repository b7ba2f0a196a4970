#pragma once
// Poses for payload identification (`ident payload --poses N`, docs/payload.md §5).
//
// At a pose q the payload's gravity torque is Yg(q) [m, m c] (model/payload_regressor.hpp). A set
// of poses identifies [m, m c] well when the stacked, per-joint weighted regressor
//
//   A = [W Yg(q_1); ...; W Yg(q_N)]      (W = diag(1/sigma_j): torque noise per joint, N·m)
//
// is well conditioned. Each pose sees the gravity wrench on the flange: the force m g gives m,
// the moment (R m c) x g the two components of m c perpendicular to gravity in the flange frame,
// so at least two distinct flange orientations relative to gravity are needed, and the
// orientations should be spread.
//
// select_payload_poses: greedy D-optimal design. `candidates` random configurations, uniform in
// the middle `range` fraction of each joint's limits (at most +-pi around the middle; seeded,
// deterministic), then N times the candidate that maximises log det(A^T A + delta I) is added
// (delta: 1e-9 of the mean candidate information, so that the first picks are well defined).
// The reported condition number is that of A with its columns scaled to unit norm, the same
// definition as the fit's (least_squares.hpp). The poses are joint configurations only: the
// user must check that they are reachable without collision in the cell.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "ident/model/robot_model.hpp"

namespace ident {

struct PoseSelectionOptions {
  int poses = 10;          ///< N
  int candidates = 2000;   ///< random candidates to choose from
  std::uint64_t seed = 1;  ///< of the candidate generator
  double range = 0.8;      ///< fraction of each joint's range (about its middle) to sample
  Eigen::VectorXd
      sigma;  ///< torque noise per joint, N·m (size n); empty: 1 % of torque_limit, or 1
  std::vector<Eigen::VectorXd>
      prior;  ///< poses already measured: their information is the starting point
};

struct PoseSelection {
  std::vector<Eigen::VectorXd> poses;  ///< the N chosen, in the order chosen (rad)
  std::vector<double>
      condition;  ///< condition number after each pick (prior included; inf while rank < 4)
  double final_condition = 0.0;  ///< of all N (and the prior)
  double random_condition =
      0.0;  ///< median condition of 50 random N-pose sets from the same candidates
};

/// @throws std::invalid_argument for poses < 1, candidates < poses, range not in (0, 1], or a
///         sigma of the wrong size (expected n, got m).
[[nodiscard]] PoseSelection select_payload_poses(const RobotModel& model,
                                                 const PoseSelectionOptions& options);

/// Condition number (column-scaled, as above) of [m, m c] from these poses with weights 1/sigma
/// (sigma empty: as in PoseSelectionOptions). inf when rank < 4.
[[nodiscard]] double payload_pose_condition(const RobotModel& model,
                                            const std::vector<Eigen::VectorXd>& poses,
                                            const Eigen::VectorXd& sigma = {});

/// The `count` candidates (drawn as in select_payload_poses) whose weighted gravity torque is most
/// sensitive to the parameter directions `directions` (4 × k, columns in [m, m c] units),
/// relative to their sensitivity to everything: score = |W Yg D|_F / (|W Yg|_F |D|_F). Chosen
/// poses differ by at least 0.5 rad on some joint. Used to say which poses would fix an
/// unobserved direction.
[[nodiscard]] std::vector<Eigen::VectorXd> poses_observing(const RobotModel& model,
                                                           const Eigen::MatrixXd& directions,
                                                           const PoseSelectionOptions& options,
                                                           int count);

/// Default torque noise per joint: 1 % of torque_limit, or 1 N·m where robot.yaml gives none.
[[nodiscard]] Eigen::VectorXd default_torque_sigma(const RobotModel& model);

}  // namespace ident
