#pragma once
// The runtime detector and a reaction in the simulator's control loop (SimOptions::control_hook):
// every control cycle the detector (ident::runtime::Detector) sees the measured q, dq and a drive
// torque measured like the log's (current noise and quantization of SensorOptions, from its own
// random stream so that the log's columns do not change), and once it fires the reaction
// (ident::runtime::Reaction) replaces the nominal controller's command:
//
//   kReference   the simulator's own position law (inertia-scaled PD + model feed-forward, the
//                same bandwidth, damping and model error), around q_ref/dq_ref/ddq_ref, bandwidth
//                × gain_scale
//   kTorque      the reaction's tau, with g(q) of the model at the measured q and, for the
//                friction compensation, the detector's friction model in slip (zero in stick)
//
// Causality: the detector's verdict at cycle k acts from cycle k+1 on (one control period of
// latency); the detector at cycle k sees the torque actually commanded at k (after the limit).

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "ident/model/dynamics.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/runtime/detector.hpp"
#include "ident/runtime/reaction.hpp"
#include "ident/sim/simulator.hpp"

namespace ident::sim {

/// What the loop saw, per control cycle (offline record: allocates).
struct ReactionTrace {
  std::vector<double> t;
  std::vector<Eigen::VectorXd> tau_ext;  ///< detector estimate, N·m (u convention)
  std::vector<std::uint8_t> reacting;    ///< 1 once the reaction is active
  std::optional<double> t_detect;        ///< s, first cycle with collision == true
  int isolated = 0;                      ///< the detector's isolation at t_detect (1-based)
  Eigen::VectorXd q_detect;              ///< measured q at t_detect
  std::size_t faults = 0;                ///< cycles with a detector fault
};

class ReactionLoop : public ControlHook {
 public:
  /// `sim` must be the options the simulation runs with (controller gains, sensors, rate).
  /// @throws std::invalid_argument as Detector and Reaction do.
  ReactionLoop(const RobotModel& model, const runtime::FrictionSet& friction,
               const runtime::DetectorConfig& detector, const runtime::ReactionParams& reaction,
               const SimOptions& sim);

  void control(double t, const Eigen::VectorXd& q_meas, const Eigen::VectorXd& dq_meas,
               const Eigen::VectorXd& q_d, const Eigen::VectorXd& dq_d,
               const Eigen::VectorXd& ddq_d, Eigen::VectorXd& tau_m) override;

  [[nodiscard]] const ReactionTrace& trace() const { return trace_; }
  [[nodiscard]] const runtime::Reaction& reaction() const { return reaction_; }

 private:
  RobotModel model_;
  runtime::FrictionSet friction_;
  runtime::Detector detector_;
  runtime::Reaction reaction_;
  ControllerOptions controller_;
  SensorOptions sensors_;
  double wn_ = 0.0;
  DynamicsWorkspace ws_;
  Eigen::VectorXd limit_, gains_, sigma_, g_, f_, hold_, tau_meas_, last_ext_, accel_;
  bool last_collision_ = false;
  std::uint64_t rng_state_;
  bool has_spare_ = false;
  double spare_ = 0.0;
  ReactionTrace trace_;

  double normal();
};

/// Diagonal of M(q) at `q` (armature included), for default_reaction_params().
[[nodiscard]] Eigen::VectorXd inertia_diagonal(const RobotModel& model, const Eigen::VectorXd& q);

}  // namespace ident::sim
