#pragma once
// A designed excitation trajectory (docs/excite.md): on [0, T_f) a periodic Fourier motion
// (fourier.hpp, `periods` whole periods, at rest at the start pose at both ends), then, for
// friction, a rest-to-motion section: moves from rest to rest of every joint together, each
// followed by `rest` seconds standing still, so that static friction sees one breakaway per joint
// and move, in both directions, at several accelerations and peak speeds (the slip curve).
//
// A move k of duration T_k from pose p_k by displacement d_k is a minimum-jerk profile,
//   q(t) = p_k + d_k s(tau),   s = 10 tau^3 - 15 tau^4 + 6 tau^5,   tau = (t - t_k) / T_k,
// with peak |q'| = 1.875 |d|/T and peak |q''| = 5.7735 |d|/T^2 (at tau = 1/2 and 1/2 -+ sqrt(3)/6).
// Moves come in pairs (out and back), so the section starts and ends at the start pose.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ident/excite/fourier.hpp"

namespace ident::excite {

struct RestToMotionMove {
  double t0 = 0.0;               ///< start time, s (the joint rested before it)
  double duration = 1.0;         ///< T_k, s
  Eigen::VectorXd from;          ///< p_k, rad
  Eigen::VectorXd displacement;  ///< d_k, rad
};

struct Excitation {
  FourierTrajectory fourier;
  int periods = 1;                      ///< whole Fourier periods on [0, periods / f)
  std::vector<RestToMotionMove> moves;  ///< after the Fourier part, in time order
  double duration = 0.0;                ///< total, s (ends at rest at the start pose)

  [[nodiscard]] int dof() const { return fourier.dof(); }
  [[nodiscard]] double fourier_duration() const { return periods / fourier.base_frequency; }
  /// q, dq, ddq at t in [0, duration] (clamped outside). No heap allocation.
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> dq,
                Eigen::Ref<Eigen::VectorXd> ddq) const;
};

/// Samples of a trajectory: t (size K) and n×K matrices, column k = sample k.
struct TrajectorySamples {
  Eigen::VectorXd t;
  Eigen::MatrixXd q, dq, ddq;
  [[nodiscard]] Eigen::Index size() const { return t.size(); }
};

/// Rows at `rate` Hz from t = 0 to the last multiple of 1/rate <= duration, plus t = duration
/// itself when it is not on the grid (so the last row is at rest). @pre rate > 0.
[[nodiscard]] TrajectorySamples sample(const Excitation& traj, double rate);

/// The rest-to-motion plan: `pairs` out-and-back move pairs starting at t_begin at pose `start`,
/// with per-joint bounds [lower, upper] (rad, already reduced by the margin), velocity and
/// acceleration limits (rad/s, rad/s²), and `scale` in (0, 1] multiplying the displacements
/// (to shorten the section or lower its torques). Pair i moves out in direction (-1)^i, its peak
/// speed target is (0.2 + 0.75 i/(pairs-1)) of each joint's velocity limit, its acceleration
/// target cycles through 1, 0.55, 0.3 of the acceleration limit (raised where needed so that
/// no move takes longer than 1.2 s; at most 0.999 of the limit). `rest` s of standstill precede
/// every move and follow the last one. Returns the moves; *end receives the section's end time.
[[nodiscard]] std::vector<RestToMotionMove> plan_rest_to_motion(
    const Eigen::VectorXd& start, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
    const Eigen::VectorXd& velocity_limit, const Eigen::VectorXd& acceleration_limit,
    double t_begin, double rest, int pairs, double scale, double* end);

/// traj.csv (docs/excite.md): header t,q1..qn,dq1..dqn,ddq1..ddqn, one row per sample.
[[nodiscard]] std::string format_trajectory_csv(const TrajectorySamples& s);
/// traj.yaml: the closed form (format ident-excite/1): base frequency, periods, harmonics, start
/// pose, Swevers's offset q0, a and b per joint, the rest-to-motion moves, and `extra` (already
/// formatted YAML lines appended at the end, e.g. the design's criterion).
[[nodiscard]] std::string format_trajectory_yaml(const Excitation& traj, const std::string& extra);
/// Reads traj.yaml back (format ident-excite/1; the `design:` block and q0 are not needed and not
/// read; q0 is checked against the coefficients). Every key is checked: sizes (the same n and N
/// throughout), finite numbers, base_frequency > 0, periods >= 1, moves in time order inside
/// [periods/f, duration].
/// `dof` > 0: the number of joints expected (the robot's), checked at `start`.
/// @throws InputError "path:line:column: key '...': ..." for a malformed file.
[[nodiscard]] Excitation read_trajectory_yaml(const std::string& path, int dof = 0);

}  // namespace ident::excite
