#pragma once
// Desired joint trajectories for the simulator: a sequence of analytic segments, each starting
// where the previous one ended, with continuous q, dq and ddq at the joins (every segment starts
// and ends at rest). Built by the generators below from a seeded random engine.

#include <Eigen/Core>
#include <random>
#include <utility>
#include <vector>

#include "ident/model/robot_model.hpp"

namespace ident::sim {

class Trajectory {
 public:
  explicit Trajectory(const Eigen::VectorXd& q_start);

  /// Stay at the current pose for `duration` s (commanded velocity exactly zero).
  void hold(double duration);
  /// Quintic rest-to-rest move to `q_goal` in `duration` s.
  void move_to(const Eigen::VectorXd& q_goal, double duration);
  /// Joint velocities `velocity` (rad/s) with smooth (quintic) ramps of `ramp` s at both ends;
  /// displacement velocity * (duration - ramp).
  void cruise(const Eigen::VectorXd& velocity, double duration, double ramp);
  /// Fourier excitation about the current pose: q = q0 + w(t) sum_l A_jl sin(l w_f t + phi_jl) -
  /// offset, faded in and out by a quintic window over `ramp` s; returns to the current pose at the
  /// end.
  void fourier(const Eigen::MatrixXd& amplitude, const Eigen::MatrixXd& phase,
               double base_frequency_hz, double duration, double ramp);

  /// Desired q, dq, ddq at time t (clamped to [0, duration]).
  void eval(double t, Eigen::VectorXd& q, Eigen::VectorXd& dq, Eigen::VectorXd& ddq) const;
  [[nodiscard]] double duration() const { return t_end_; }
  [[nodiscard]] const Eigen::VectorXd& end_pose() const { return q_end_; }
  [[nodiscard]] int dof() const { return static_cast<int>(q_end_.size()); }
  /// Intervals [t0, t1] of hold segments, where the commanded velocity is zero.
  [[nodiscard]] std::vector<std::pair<double, double>> holds() const;

 private:
  enum class Kind { kHold, kQuintic, kCruise, kFourier };
  struct Segment {
    Kind kind;
    double t0, length;
    Eigen::VectorXd q0, q1;            // start pose; goal (quintic) or velocity (cruise)
    Eigen::MatrixXd amplitude, phase;  // fourier, n×L
    double omega = 0.0, ramp = 0.0;
  };
  std::vector<Segment> segments_;
  Eigen::VectorXd q_end_;
  double t_end_ = 0.0;
};

/// What the generated trajectory is for.
enum class Excitation {
  kFriction,  ///< velocity ladder 0.01..2 rad/s both ways, Fourier excitation, point-to-point moves
              ///< with rests
  kPayload,   ///< ~10 distinct static poses reached by slow moves, long rests
  kCollision,  ///< point-to-point moves with rests (contacts are scheduled by the simulator)
  kFourier,    ///< Fourier excitation only
};

/// Safe joint ranges: 80 % of the URDF limits around their middle, at most +-2.5 rad.
struct JointRange {
  Eigen::VectorXd center, half_width, velocity_limit;
};
JointRange safe_ranges(const RobotModel& model);

/// A trajectory of about `duration` s (at least one full pattern) for `model`.
Trajectory make_trajectory(const RobotModel& model, Excitation kind, double duration,
                           std::mt19937_64& rng);

}  // namespace ident::sim
