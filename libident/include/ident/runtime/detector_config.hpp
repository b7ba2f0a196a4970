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
//   thresholds:                   # N·m per joint
//     rest: [..]                  # while the joint does not slip (|dq| < eps): beyond static
//     friction moving: [..]                # th0 while slipping slope: [..]                 # +
//     slope * |dq| while slipping, N·m per rad/s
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
};

/// Replays a log through `detector` (reset first). An event starts at the first sample over a
/// threshold after at least `quiet_time` s with none. Offline helper: allocates.
/// @pre log.n_joints == detector.dof().
[[nodiscard]] ReplayResult replay(Detector& detector, const Log& log, double quiet_time);

/// Thresholds from collision-free logs: `margin` x the largest |tau_ext| per joint and mode, at
/// least `floor_fraction` x the joint's torque_limit (0.5 N·m without one): calibration logs never
/// show every stop and every noise peak, and a joint that never moved still needs a sane value.
/// Slope zero.
[[nodiscard]] Thresholds auto_thresholds(const RobotModel& model, const FrictionSet& friction,
                                         DetectorConfig config, const std::vector<Log>& logs,
                                         double margin, double floor_fraction,
                                         Eigen::VectorXd* max_rest = nullptr,
                                         Eigen::VectorXd* max_moving = nullptr);

}  // namespace ident::runtime
