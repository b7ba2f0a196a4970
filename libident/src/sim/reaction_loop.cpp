#include "ident/sim/reaction_loop.hpp"

#include <algorithm>
#include <cmath>

namespace ident::sim {

namespace {
double quantize(double x, double step) { return step > 0.0 ? step * std::round(x / step) : x; }
}  // namespace

Eigen::VectorXd inertia_diagonal(const RobotModel& model, const Eigen::VectorXd& q) {
  DynamicsWorkspace ws(model);
  compute_mass_matrix(model, ws, q);
  return ws.M.diagonal();
}

ReactionLoop::ReactionLoop(const RobotModel& model, const runtime::FrictionSet& friction,
                           const runtime::DetectorConfig& detector,
                           const runtime::ReactionParams& reaction, const SimOptions& sim)
    : model_(model),
      friction_(friction),
      detector_(model, friction, detector),
      reaction_(model.dof(), reaction),
      controller_(sim.controller),
      sensors_(sim.sensors),
      wn_(2.0 * M_PI * sim.controller.bandwidth_hz),
      ws_(model_),
      rng_state_(sim.seed ^ 0xd1b54a32d192ed03ULL) {
  const int n = model.dof();
  limit_.resize(n);
  sigma_.resize(n);
  gains_ = model.current_gains();
  for (int j = 0; j < n; ++j) {
    const JointDrive& dr = model.drives()[static_cast<std::size_t>(j)];
    limit_[j] = dr.torque_limit.value_or(
        model.bodies()[static_cast<std::size_t>(j)].effort_limit.value_or(1e9));
    const bool current = sensors_.log_current && std::isfinite(gains_[j]);
    const double rated = current ? limit_[j] / std::abs(gains_[j]) : limit_[j];
    sigma_[j] = sensors_.current_noise * rated;  // A with currents, N·m without (as the log's)
  }
  g_ = Eigen::VectorXd::Zero(n);
  f_ = Eigen::VectorXd::Zero(n);
  hold_ = Eigen::VectorXd::Zero(n);
  tau_meas_ = Eigen::VectorXd::Zero(n);
  last_ext_ = Eigen::VectorXd::Zero(n);
  accel_ = Eigen::VectorXd::Zero(n);
}

double ReactionLoop::normal() {
  // splitmix64 + Box-Muller: deterministic on every platform, independent of the simulator's
  // stream.
  auto next = [this] {
    std::uint64_t z = (rng_state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0);
  };
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u1 = next();
  while (u1 <= 0.0) u1 = next();
  const double u2 = next();
  const double rad = std::sqrt(-2.0 * std::log(u1));
  spare_ = rad * std::sin(2.0 * M_PI * u2);
  has_spare_ = true;
  return rad * std::cos(2.0 * M_PI * u2);
}

void ReactionLoop::control(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                           const Eigen::VectorXd& /*q_d*/, const Eigen::VectorXd& dq_d,
                           const Eigen::VectorXd& /*ddq_d*/, Eigen::VectorXd& tau_m) {
  const int n = model_.dof();
  // 1. The reaction, on the detector's verdict of the previous cycle.
  compute_gravity(model_, ws_, q);
  g_ = ws_.g;
  for (int j = 0; j < n; ++j) {
    const bool slip =
        !friction_.velocity_deadband.size() || std::abs(dq[j]) >= friction_.velocity_deadband[j];
    f_[j] = (slip && !friction_.joints.empty())
                ? runtime::runtime_friction(friction_, j, dq[j], dq[j], hold_[j])
                : 0.0;
  }
  const runtime::ReactionOutput& ro =
      reaction_.update(t, last_collision_, q, dq, last_ext_, g_, f_);
  Eigen::VectorXd dq_des = dq_d;
  if (ro.active && ro.kind == runtime::ReactionKind::kReference) {
    // The simulator's position law around the reaction's reference.
    compute_mass_matrix(model_, ws_, ro.q_ref);
    compute_coriolis(model_, ws_, ro.q_ref, ro.dq_ref);
    compute_gravity(model_, ws_, ro.q_ref);
    const double w = wn_ * ro.gain_scale;
    accel_ = ro.ddq_ref + w * w * (ro.q_ref - q) + 2.0 * controller_.damping * w * (ro.dq_ref - dq);
    tau_m = (1.0 + controller_.model_error) * (ws_.M * accel_ + ws_.c + ws_.g);
    dq_des = ro.dq_ref;
  } else if (ro.active && ro.kind == runtime::ReactionKind::kTorque) {
    tau_m = ro.tau;
    dq_des = dq;
  }
  tau_m = tau_m.cwiseMax(-limit_).cwiseMin(limit_);

  // 2. The detector on this cycle's measurements and command (as a drive reports it).
  for (int j = 0; j < n; ++j) {
    if (sensors_.log_current && std::isfinite(gains_[j])) {
      tau_meas_[j] = gains_[j] * quantize(tau_m[j] / gains_[j] + sigma_[j] * normal(),
                                          sensors_.current_resolution);
    } else {
      tau_meas_[j] = tau_m[j] + sigma_[j] * normal();
    }
  }
  const runtime::DetectorOutput& out = detector_.update(t, q, dq, tau_meas_, dq_des);
  if (out.faults) ++trace_.faults;
  last_collision_ = out.valid && !out.faults && out.collision;
  if (out.valid && !out.faults) last_ext_ = out.tau_ext;
  if (last_collision_ && !trace_.t_detect) {
    trace_.t_detect = t;
    trace_.isolated = out.isolated;
    trace_.q_detect = q;
  }
  trace_.t.push_back(t);
  trace_.tau_ext.push_back(out.tau_ext);
  trace_.reacting.push_back(ro.active ? 1 : 0);
}

}  // namespace ident::sim
