#pragma once
// Offline use of the detector (part of ident_offline): the detector config file, replaying a
// recorded log through a Detector, and thresholds calibrated from collision-free logs.
//
// detector.yaml (format ident-detector/1), written by `ident detect --threshold auto` and read
// back with --config:
//
//   format: ident-detector/1
//   mode: motor_torque            # motor_torque | joint_torque
//   observer_gain: [25, ...]      # K per joint (or one for all), 1/s
//   discretization: euler         # the observer's step, only when not exact (friction.yaml's)
//   thresholds:                   # N·m per joint
//     rest: [..]                  # once the joint has stayed at rest (|dq| < eps) for
//                                 #   rest_settle: beyond static friction
//     moving: [..]                # th0 otherwise (slipping, or passing through the deadband)
//     slope: [..]                 # + slope * |dq|, N·m per rad/s
//     rest_settle: 0.12           # s, optional (default 3/K per joint; DetectorConfig)
//   max_step: 0.05                # s; a longer time step is a gap (detector.hpp: flagged; the
//                                 #   observer restarts when the samples after it confirm it)
//   quiet_time: 0.2               # s below threshold before a new event may start (events.csv)
//   plausibility:                 # optional, every key optional (sensor faults, detector.hpp)
//     velocity_limit: [..]        # v_max per joint, rad/s; default: the URDF's velocity limits
//     velocity_margin: 4          # |dq| > margin v_max, or q moving faster: a fault; >= 1, 0 = off
//     position_slack: 0.05        # rad a step may move beyond margin v_max h (jitter)
//     drive_limit: [..]           # |drive input| >= this is saturation (N·m, or A); default none
//   calibration:                  # how auto thresholds were made (informational, optional)
//     logs: [a.csv]
//     margin: 1.5
//     max_rest: [..]              # largest |tau_ext| seen at rest / moving, N·m
//     max_moving: [..]
//
// Writing: numbers in the shortest form that reads back to the same double, log paths quoted when
// YAML would not read them back as written. Reading is strict: unknown keys (the error lists the
// allowed ones), duplicate keys and wrong sizes are errors naming file, line, column and key.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ident/io/log.hpp"
#include "ident/observe/friction_yaml.hpp"
#include "ident/runtime/detector.hpp"

namespace ident::runtime {

struct DetectorFile {
  DetectorConfig config;
  double quiet_time = 0.2;
  std::vector<std::string> calibration_logs;
  double margin = 0.0;
  Eigen::VectorXd max_rest, max_moving;
};

[[nodiscard]] std::string format_detector_yaml(const DetectorFile& file);
void write_detector_yaml(const std::string& path, const DetectorFile& file,
                         const std::vector<std::string>& inputs = {});
/// @throws InputError "path:line:col: key '...': ..."; sizes are checked against n_joints.
[[nodiscard]] DetectorFile read_detector_yaml(const std::string& path, int n_joints);

/// One detected collision onset (events.csv row).
struct DetectionEvent {
  double t_detect = 0.0;  ///< s, first sample over a threshold after a quiet period
  int joint = 0;  ///< isolation: highest joint over its threshold during the event (1-based)
  double residual = 0.0;   ///< tau_ext of that joint when it first crossed, N·m
  double threshold = 0.0;  ///< its threshold, N·m
};

struct ReplayResult {
  std::vector<DetectionEvent> events;
  Eigen::MatrixXd tau_ext;               ///< n×N
  Eigen::MatrixXd threshold;             ///< n×N
  std::vector<std::uint8_t> collision;   ///< N
  Eigen::VectorXd max_rest, max_moving;  ///< per joint, largest |tau_ext| (valid samples)
  std::size_t faults = 0;                ///< samples with a fault flag
  /// n×N: 1 where the joint did not slip (|dq| < eps); valid samples
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic> at_rest;
  /// n×N: 1 where the rest threshold applied (at rest for rest_settle s); valid samples.
  /// max_rest / max_moving and auto_thresholds split the samples by this.
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic> settled;
  std::vector<std::uint8_t> valid;  ///< N: the observer ran for the sample
};

/// Replays a log through `detector` (reset first). An event starts at the first sample over a
/// threshold after at least `quiet_time` s with none. The log's joint temperatures go to the
/// detector when it has them (Log::has_temperature). Offline helper: allocates.
/// @pre log.n_joints == detector.dof().
[[nodiscard]] ReplayResult replay(Detector& detector, const Log& log, double quiet_time);

/// The detector's configuration for a friction.yaml: the observer gain and discretization the
/// friction was fitted with (the identified model is only valid with that observer: replaying it
/// with another gain or step shifts tau_ext), motor-torque mode, no thresholds yet. Every caller
/// that builds a Detector from a friction.yaml starts here.
[[nodiscard]] DetectorConfig detector_config(const FrictionFile& file);

/// @throws InputError naming `detector_path` when `config` (read from a detector.yaml) uses
/// another observer discretization than `file` (friction.yaml `friction_path`) was fitted with.
void check_same_observer(const DetectorConfig& config, const std::string& detector_path,
                         const FrictionFile& file, const std::string& friction_path);

/// How the moving threshold depends on speed.
enum class MovingBound {
  kLinear,    ///< th0 + k |dq| (k >= 0), the smallest line over the residual (fit_moving_bound)
  kConstant,  ///< th0 alone (k = 0): the largest residual at any speed sets it
};

/// A line th0 + slope * s over speed s (rad/s), N·m.
struct Line {
  double th0 = 0.0;
  double slope = 0.0;
};

/// The smallest line over the points (s_i, y_i): th0 + k s_i >= y_i for every i, k >= 0,
/// minimizing th0 + k s_mean, i.e. the line's mean over the speeds seen when s_mean is their
/// (weighted) mean. A 2-variable linear program: its optimum is a supporting line of the points'
/// upper convex hull (an edge, or the flat line through the highest point when every edge of the
/// hull at s_mean falls). With `constant`, k = 0 and th0 = max y. No points: {0, 0}.
/// @pre s.size() == y.size().
[[nodiscard]] Line fit_moving_bound(const std::vector<double>& s, const std::vector<double>& y,
                                    double s_mean, MovingBound kind = MovingBound::kLinear);

/// The threshold floor per joint: `floor_fraction` x torque_limit, 0.5 N·m without a limit
/// (auto_thresholds and envelope_thresholds also keep every threshold >= 0.001 N·m).
[[nodiscard]] Eigen::VectorXd threshold_floor(const RobotModel& model, double floor_fraction);

/// Why a calibration sample is left out of the threshold statistics (calibration_exclusions).
enum class ExclusionReason : std::uint8_t {
  kNone = 0,        ///< counted
  kNotValid,        ///< the detector did not run its observer for it (first sample, fault, gap)
  kAfterRestart,    ///< within settle_time after a not-valid sample (the observer's start)
  kLogEdge,         ///< within edge_time of the log's first or last sample
  kUnresolvedStop,  ///< a velocity step the log's sampling does not resolve, and its tail
};
[[nodiscard]] const char* to_string(ExclusionReason reason);

/// What calibration_exclusions leaves out. An unresolved stop: on some joint the velocity changes
/// within one sample by more than stop_ratio x the step that joint's motion makes at its
/// stop_quantile (|dq_k - dq_k-1|, over the log's samples where the joint slips), by at least
/// stop_min rad/s, and against the motion by at least half the speed (it brakes or reverses:
/// a fast speed-up of a resolved motion is not one). Across such a step the observer integrates the
/// sampled torque (two samples) against a momentum change M (dq_k - dq_k-1) that happened between
/// them: the residual carries the difference, about K M_jj |dq_k - dq_k-1|, whatever the model. The
/// sample, the one before and stop_tail after it (the observer's decay, 3/K s at the smallest K)
/// are left out on every joint (M couples them). A contact (50-300 ms) changes the velocity over
/// many samples and stays.
struct CalibrationScreen {
  bool enabled = true;
  double settle_time = 0.0;     ///< s after a not-valid sample
  double edge_time = 0.0;       ///< s at each end of a log
  double stop_quantile = 0.99;  ///< in (0, 1)
  double stop_ratio = 4.0;      ///< > 1
  double stop_min = 0.02;       ///< rad/s
  double stop_tail = -1.0;      ///< s; < 0: 3/K (K the smallest observer gain)
};

/// Per sample of one log, the reason it is left out (kNone: counted), and the counts.
struct Exclusions {
  std::vector<ExclusionReason> reason;  ///< N
  std::size_t counted = 0;
  std::size_t not_valid = 0, after_restart = 0, log_edge = 0, unresolved_stop = 0;
  std::size_t stops = 0;  ///< unresolved velocity steps found (each excludes a window)
  Exclusions& operator+=(const Exclusions& o);
};

/// Per sample of `log`: 1 inside an unresolved stop's window (CalibrationScreen: the sample
/// before the step, the step, and `tail` s after it); `at_rest` n×N, 1 where the joint does not
/// slip. `stops` (if given) gets the number of steps found. Nothing when !screen.enabled.
[[nodiscard]] std::vector<std::uint8_t> unresolved_stops(
    const Log& log, const Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic>& at_rest,
    double tail, const CalibrationScreen& screen, std::size_t* stops = nullptr);
/// The same over samples [begin, end) of `log` alone, as if the log were only those (a piece
/// between time gaps): `at_rest` is n×(end - begin), and so is the result's length.
/// @throws std::invalid_argument for a range outside the log.
[[nodiscard]] std::vector<std::uint8_t> unresolved_stops(
    const Log& log, Eigen::Index begin, Eigen::Index end,
    const Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic>& at_rest, double tail,
    const CalibrationScreen& screen, std::size_t* stops = nullptr);

/// The samples of `log` (replayed as `r`) that auto_thresholds leaves out, and why. Allocates.
/// @pre r is replay(detector, log, ...) of this log; gain = the detector's observer gain.
[[nodiscard]] Exclusions calibration_exclusions(const Log& log, const ReplayResult& r,
                                                const Eigen::VectorXd& gain,
                                                const CalibrationScreen& screen = {});

/// "N counted; left out: a not valid, b after a restart, c at log edges, d in S unresolved stops".
[[nodiscard]] std::string summary(const Exclusions& e);

/// Thresholds from collision-free logs: rest = `margin` x the largest |tau_ext| at rest; moving =
/// the smallest line over margin x |tau_ext| against |dq| of every moving sample
/// (fit_moving_bound, s_mean the mean |dq| of those samples), or with kConstant margin x the
/// largest |tau_ext| in motion and slope 0. Both at least `floor_fraction` x the joint's
/// torque_limit (0.5 N·m without one): calibration logs never show every stop and every noise
/// peak, and a joint that never moved still needs a sane value. The floor enters the line as one
/// more point at |dq| = 0: the smallest line that is also at least the floor. Only the samples
/// that calibration_exclusions(log, replay, gain, `screen`) keeps are counted (also for
/// max_rest / max_moving); `excluded` (if given) gets the counts over all logs.
[[nodiscard]] Thresholds auto_thresholds(const RobotModel& model, const FrictionSet& friction,
                                         DetectorConfig config, const std::vector<Log>& logs,
                                         double margin, double floor_fraction,
                                         Eigen::VectorXd* max_rest = nullptr,
                                         Eigen::VectorXd* max_moving = nullptr,
                                         MovingBound bound = MovingBound::kLinear,
                                         const CalibrationScreen& screen = {},
                                         Exclusions* excluded = nullptr);

/// True when every joint of `file` has a residual envelope (ResidualEnvelope).
[[nodiscard]] bool has_envelopes(const FrictionFile& file);

/// Thresholds from friction.yaml's residual envelopes (docs/detector.md "Thresholds from the
/// fit"): rest = margin x the rest quantile; moving = the smallest line over margin x each speed
/// bin's quantile placed at the bin's lower speed edge (the velocity deadband for bin 0), so the
/// line covers the bin at every speed in it, with s_mean the sample-weighted mean of the bins'
/// mid speeds (fit_moving_bound). Bins without samples are skipped. Floors as auto_thresholds
/// (the floor a point at zero speed).
/// @throws InputError "<path>: joint <j> has no residual envelope" unless has_envelopes(file).
[[nodiscard]] Thresholds envelope_thresholds(const RobotModel& model, const FrictionFile& file,
                                             const std::string& path, double margin,
                                             double floor_fraction,
                                             MovingBound bound = MovingBound::kLinear);

/// How hard a contact must be for the thresholds to see it (docs/detector.md "Sensitivity").
/// Torques: the smallest |tau_ext| on the joint that crosses its threshold. Forces: a force F at
/// the tip link's origin gives tau = J_v^T F; on joint j at most |F| |J_v column j| (F along the
/// column), so the smallest tip force joint j can see is th_j / |J_v,j|, over the log's poses:
/// `lever_max` gives the smallest (most favourable pose), `lever_median` the median pose.
struct JointSensitivity {
  double rest = 0.0;          ///< N·m, threshold at rest
  double low_speed = 0.0;     ///< rad/s where moving_low is taken
  double moving_low = 0.0;    ///< N·m, moving threshold at low_speed
  double high_speed = 0.0;    ///< rad/s, the joint's largest |dq| in the log (>= low_speed)
  double moving_high = 0.0;   ///< N·m, moving threshold at high_speed
  double lever_max = 0.0;     ///< m, largest |J_v column j| over the poses
  double lever_median = 0.0;  ///< m, median |J_v column j| over the poses
  /// The tip force for threshold `th` (N): min over poses with `best`, else median; inf when
  /// the joint cannot feel a tip force (lever 0).
  [[nodiscard]] double force(double th, bool best) const;
};

/// Sensitivity per joint for `thresholds` over the poses of `log` (at most `max_poses` of them,
/// evenly spaced), moving thresholds at `low_speed` rad/s and at each joint's largest |dq|.
[[nodiscard]] std::vector<JointSensitivity> detection_sensitivity(const RobotModel& model,
                                                                  const Thresholds& thresholds,
                                                                  const Log& log,
                                                                  double low_speed = 0.3,
                                                                  std::size_t max_poses = 500);

}  // namespace ident::runtime
