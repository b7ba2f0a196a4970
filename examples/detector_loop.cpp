// A controller's 1 kHz loop with the ident runtime detector, in one file.
//
//   detector_loop robot.yaml friction.yaml log.csv [threshold_Nm]
//
// The "robot" here is a recorded log replayed sample by sample: each cycle reads q, dq, the drive
// torque and dq_des as a controller would from its drives, calls Detector::update() (no
// allocation, no exceptions) and reacts to its output. Everything that may allocate or throw
// (loading files) happens before the loop.

#include <cstdio>
#include <exception>

#include "ident/io/log_reader.hpp"
#include "ident/observe/friction_yaml.hpp"
#include "ident/runtime/detector.hpp"

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s robot.yaml friction.yaml log.csv [threshold_Nm]\n", argv[0]);
    return 2;
  }
  try {
    // --- Set-up (allocates, may throw).
    const ident::RobotModel robot = ident::RobotModel::load(argv[1]);
    const ident::FrictionFile friction = ident::read_friction_yaml(argv[2]);
    ident::LogOptions lo;
    lo.n_joints = robot.dof();
    lo.current_gain = robot.current_gains();
    const ident::Log log = ident::read_log(argv[3], lo);
    const int n = robot.dof();
    ident::runtime::DetectorConfig cfg;
    cfg.observer_gain = friction.observer_gain;
    const double th = argc > 4 ? std::atof(argv[4]) : 0.0;
    Eigen::VectorXd threshold(n);
    for (int j = 0; j < n; ++j)
      threshold[j] =
          th > 0 ? th
                 : 0.1 * robot.drives()[static_cast<std::size_t>(j)].torque_limit.value_or(10.0);
    cfg.thresholds = {threshold, threshold, Eigen::VectorXd::Zero(n)};
    ident::runtime::Detector detector(robot, ident::runtime::friction_set(friction), cfg);

    // --- The control loop (one iteration per sample: what a 1 kHz controller does each cycle).
    bool in_collision = false;
    int events = 0;
    for (Eigen::Index k = 0; k < static_cast<Eigen::Index>(log.n_samples()); ++k) {
      const auto& out =
          detector.update(log.t[static_cast<std::size_t>(k)], log.q.col(k), log.dq.col(k),
                          log.tau.col(k), log.has_dq_des ? log.dq_des.col(k) : log.dq.col(k));
      if (out.faults != ident::runtime::kFaultNone)
        continue;  // e.g. stop the robot on a sensor fault
      if (out.collision && !in_collision) {
        ++events;
        std::printf(
            "collision at t = %.3f s, contact on link %d or beyond (tau_ext %.2f N·m)\n", out.t,
            out.isolated,
            out.tau_ext[out.isolated - 1]);  // here a controller would switch to a reaction law
      }
      in_collision = out.collision;
    }
    std::printf("%d collision(s) in %zu cycles\n", events, log.n_samples());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
