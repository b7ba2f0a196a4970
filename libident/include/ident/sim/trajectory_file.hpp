#pragma once
// A desired trajectory from a file, for `ident simulate --trajectory` (docs/simulator.md): the
// traj.csv that `ident excite` writes (docs/excite.md), header t,q1..qn,dq1..dqn,ddq1..ddqn
// (columns in any order, each exactly once), one row per sample; t in s, q in rad, dq in rad/s,
// ddq in rad/s². The rows become one sampled segment (Trajectory::sampled: quintic Hermite
// between rows) starting at time 0 (t is shifted by the first row's t).

#include <Eigen/Core>
#include <string>

#include "ident/model/robot_model.hpp"
#include "ident/sim/trajectory.hpp"

namespace ident::sim {

/// Rows further apart than this are refused (s): the interpolation would decide the motion.
inline constexpr double kMaxTrajectoryRowSpacing = 0.1;

/// Reads traj.csv for `model`.
/// @throws InputError "path:line: ..." naming the field for: a header without t or with a column
///   other than t/q<j>/dq<j>/ddq<j>, or whose joint count differs from the robot's ("path:1:
///   header has 7 joints (q1..q7), the robot has 6"); a row with another number of fields; a cell
///   that is not a finite number; t not increasing or rows more than kMaxTrajectoryRowSpacing
///   apart; q outside the joint's URDF range or |dq| above its URDF velocity limit; fewer than 2
///   rows.
[[nodiscard]] Trajectory read_trajectory_csv(const std::string& path, const RobotModel& model);

/// The trajectory of a table (t size K >= 2, strictly increasing; n×K q, dq, ddq), starting at
/// time 0 at q.col(0). `what` names the table in messages (a path).
/// @throws InputError as read_trajectory_csv for the checks on values (line = row + 2).
[[nodiscard]] Trajectory trajectory_from_samples(const std::string& what, const RobotModel& model,
                                                 const Eigen::VectorXd& t, const Eigen::MatrixXd& q,
                                                 const Eigen::MatrixXd& dq,
                                                 const Eigen::MatrixXd& ddq);

}  // namespace ident::sim
