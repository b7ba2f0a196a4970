#pragma once
// Desired joint trajectories for the simulator: a sequence of analytic segments, each starting
// where the previous one ended, with continuous q, dq and ddq at the joins (every generated
// segment starts and ends at rest). Built by the generators below from a seeded random engine, or
// from a table of samples (a designed trajectory, `ident simulate --trajectory`).

#include <Eigen/Core>
#include <array>
#include <random>
#include <utility>
#include <vector>

#include "ident/core/enum_text.hpp"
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

  /// A table of samples: times `t` (s, strictly increasing, size K >= 2; the segment starts at
  /// t[0]) and n×K q, dq, ddq. Between two samples the quintic Hermite polynomial through both
  /// samples' q, dq and ddq (exact for polynomials up to degree 5; q, dq, ddq continuous). The
  /// table's first q is expected to be the current pose (it is not checked).
  void sampled(const Eigen::VectorXd& t, const Eigen::MatrixXd& q, const Eigen::MatrixXd& dq,
               const Eigen::MatrixXd& ddq);
  /// Drops trailing segments that end after `t_max` s (the first segment always stays); a rest
  /// (hold) that starts before t_max is cut at t_max instead. Every generated segment ends at
  /// rest, so the trajectory still ends at rest.
  void truncate(double t_max);

  /// Desired q, dq, ddq at time t (clamped to [0, duration]).
  void eval(double t, Eigen::VectorXd& q, Eigen::VectorXd& dq, Eigen::VectorXd& ddq) const;
  [[nodiscard]] double duration() const { return t_end_; }
  [[nodiscard]] const Eigen::VectorXd& end_pose() const { return q_end_; }
  [[nodiscard]] int dof() const { return static_cast<int>(q_end_.size()); }
  /// Intervals [t0, t1] of hold segments, where the commanded velocity is zero.
  [[nodiscard]] std::vector<std::pair<double, double>> holds() const;

 private:
  enum class Kind { kHold, kQuintic, kCruise, kFourier, kSampled };
  struct Segment {
    Kind kind;
    double t0, length;
    Eigen::VectorXd q0, q1;            // start pose; goal (quintic) or velocity (cruise)
    Eigen::MatrixXd amplitude, phase;  // fourier, n×L
    double omega = 0.0, ramp = 0.0;
    Eigen::VectorXd q_after{};            // pose at the segment's end
    Eigen::VectorXd st{};                 // sampled: times from the segment's start, size K
    Eigen::MatrixXd sq{}, sdq{}, sddq{};  // sampled: n×K
  };
  void eval_sampled(const Segment& s, double tau, Eigen::VectorXd& q, Eigen::VectorXd& dq,
                    Eigen::VectorXd& ddq) const;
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

}  // namespace ident::sim

namespace ident {
template <>
struct EnumNames<sim::Excitation> {
  static constexpr std::array<std::pair<sim::Excitation, const char*>, 4> kNames{{
      {sim::Excitation::kFriction, "friction"},
      {sim::Excitation::kPayload, "payload"},
      {sim::Excitation::kCollision, "collision"},
      {sim::Excitation::kFourier, "fourier"},
  }};
};
}  // namespace ident

namespace ident::sim {

[[nodiscard]] constexpr const char* to_string(Excitation value) { return enum_name(value); }

/// Safe joint ranges: 80 % of the URDF limits around their middle, at most +-2.5 rad.
struct JointRange {
  Eigen::VectorXd center, half_width, velocity_limit;
};
JointRange safe_ranges(const RobotModel& model);

/// A trajectory of `duration` s for `model`, to within one segment: the pattern of `kind` is
/// generated as it always was (whole patterns, at least `duration`), then, unless
/// `whole_patterns`, the trailing segments that would end after `duration` less the final 0.5 s
/// rest are dropped. The random draws are the same either way.
Trajectory make_trajectory(const RobotModel& model, Excitation kind, double duration,
                           std::mt19937_64& rng, bool whole_patterns = false);

}  // namespace ident::sim
