#include "ident/runtime/detector.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ident/core/error.hpp"

namespace ident::runtime {
namespace {

void require_size(const char* what, Eigen::Index got, int n) {
  if (got != n) throw_size_mismatch(what, static_cast<std::size_t>(n), static_cast<std::size_t>(got));
}

double finite_or_zero(double x) { return std::isfinite(x) ? x : 0.0; }

ObserverOptions observer_options(const DetectorConfig& c) {
  ObserverOptions o;
  o.gain = c.observer_gain;
  o.discretization = c.discretization;
  return o;
}

}  // namespace

FrictionSet friction_set(const FrictionFile& file) {
  FrictionSet f;
  f.model = file.model;
  f.velocity_deadband = file.velocity_deadband;
  for (const auto& j : file.joints) {
    f.joints.push_back(j.params);
    f.has_offset.push_back(j.has_offset);
  }
  return f;
}

double runtime_friction(const FrictionSet& f, int j, double dq, double dq_des, double& hold_sign) noexcept {
  const auto ju = static_cast<std::size_t>(j);
  const double eps = f.velocity_deadband[j];
  Region region = Region::kSlip;
  if (std::abs(dq) >= eps) {
    hold_sign = dq > 0.0 ? 1.0 : -1.0;
  } else if (std::abs(dq_des) >= eps) {
    region = Region::kBreakaway;
    hold_sign = dq_des > 0.0 ? 1.0 : -1.0;
  } else {
    region = Region::kStick;
  }
  // Parameters the data could not identify (NaN) contribute nothing.
  JointFrictionParameters p = f.joints[ju];
  for (FrictionSide* s : {&p.positive, &p.negative}) {
    s->coulomb = finite_or_zero(s->coulomb);
    s->static_friction = finite_or_zero(s->static_friction);
    for (double& b : s->viscous) b = finite_or_zero(b);
  }
  p.offset = finite_or_zero(p.offset);
  const bool offset = !f.has_offset.empty() && f.has_offset[ju];
  return friction_torque(f.model, p, offset, region, dq, hold_sign);
}

Detector::Detector(const RobotModel& model, const FrictionSet& friction, const DetectorConfig& config)
    // Joint-torque mode: tau_J acts after the gear, on the links alone, so the observer's model is
    // the link side, M(q) without the armature (the rotor's B q'' is on the motor side of tau_J).
    : n_(model.dof()),
      friction_(friction),
      config_(config),
      observer_(config.mode == DetectorMode::kJointTorque ? model.without_armature() : model, observer_options(config)) {
  const int n = n_;
  if (config.mode == DetectorMode::kMotorTorque) {
    if (static_cast<int>(friction.joints.size()) != n) throw_size_mismatch("friction joints", static_cast<std::size_t>(n), friction.joints.size());
    require_size("friction velocity_deadband", friction.velocity_deadband.size(), n);
  } else {
    friction_.joints.assign(static_cast<std::size_t>(n), JointFrictionParameters{});
    friction_.velocity_deadband = Eigen::VectorXd::Constant(n, 1e-3);
  }
  if (friction_.velocity_deadband.size() == 0) friction_.velocity_deadband = Eigen::VectorXd::Constant(n, 1e-3);
  require_size("thresholds.rest", config.thresholds.rest.size(), n);
  require_size("thresholds.moving", config.thresholds.moving.size(), n);
  if (config_.thresholds.slope.size() == 0) config_.thresholds.slope = Eigen::VectorXd::Zero(n);
  require_size("thresholds.slope", config_.thresholds.slope.size(), n);
  if (config.input_is_current) require_size("current_gain", config.current_gain.size(), n);
  if (config.drive_limit.size() != 0) require_size("drive_limit", config.drive_limit.size(), n);
  out_.r = Eigen::VectorXd::Zero(n);
  out_.tau_f = Eigen::VectorXd::Zero(n);
  out_.tau_ext = Eigen::VectorXd::Zero(n);
  out_.threshold = Eigen::VectorXd::Zero(n);
  out_.over = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1>::Zero(n);
  out_.at_rest = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1>::Zero(n);
  tau_m_ = Eigen::VectorXd::Zero(n);
  hold_sign_ = Eigen::VectorXd::Zero(n);
  tf_raw_ = Eigen::VectorXd::Zero(n);
  tf_filtered_ = Eigen::VectorXd::Zero(n);
}

void Detector::reset() noexcept {
  observer_.reset();
  started_ = false;
  hold_sign_.setZero();
}

const DetectorOutput& Detector::update(double t, const VectorCRef& q, const VectorCRef& dq, const VectorCRef& drive, const VectorCRef& dq_des) noexcept {
  const int n = n_;
  out_.t = t;
  out_.faults = kFaultNone;
  out_.collision = false;
  out_.isolated = 0;
  out_.over.setZero();
  if (q.size() != n || dq.size() != n || drive.size() != n || dq_des.size() != n) {
    out_.faults |= kFaultSize;
    out_.valid = false;
    return out_;
  }
  if (!std::isfinite(t) || !q.allFinite() || !dq.allFinite() || !drive.allFinite() || !dq_des.allFinite()) out_.faults |= kFaultNonFinite;
  if (started_ && !(t > t_prev_)) out_.faults |= kFaultTimeBackwards;
  if (config_.drive_limit.size() == n) {
    for (int j = 0; j < n; ++j) {
      if (std::abs(drive[j]) >= config_.drive_limit[j]) out_.faults |= kFaultSaturated;
    }
  }
  if (out_.faults != kFaultNone) {
    out_.valid = false;
    return out_;
  }
  if (started_ && t - t_prev_ > config_.max_step) {
    out_.faults |= kFaultTimeJump;  // a gap: the integral cannot be trusted across it, restart
    observer_.reset();
    started_ = false;
  }
  if (config_.input_is_current) {
    tau_m_ = drive.cwiseProduct(config_.current_gain);
  } else {
    tau_m_ = drive;
  }
  // Inputs are checked above: MomentumObserver::update cannot throw here (sizes and time order).
  const bool first = !started_;
  const double h = first ? 0.0 : t - t_prev_;
  observer_.update(t, q, dq, tau_m_);
  started_ = true;
  t_prev_ = t;
  out_.r = observer_.residual();
  out_.sigma = observer_.energy_residual();
  out_.valid = observer_.samples() > 1;

  const Thresholds& th = config_.thresholds;
  for (int j = 0; j < n; ++j) {
    const double eps = friction_.velocity_deadband[j];
    const bool rest = std::abs(dq[j]) < eps;  // stick or breakaway: friction holds up to tau_s
    out_.at_rest[j] = rest ? 1 : 0;
    double hs = hold_sign_[j];
    const bool motor = config_.mode == DetectorMode::kMotorTorque;
    const double x = motor ? runtime_friction(friction_, j, dq[j], dq_des[j], hs) : 0.0;
    hold_sign_[j] = hs;
    if (!motor) {
      tf_filtered_[j] = 0.0;
    } else if (rest) {
      // Not slipping: the friction is whatever it holds, up to the breakaway torque. Estimate it
      // as r clipped to that band; the filtered model continues from here when slip starts.
      const JointFrictionParameters& p = friction_.joints[static_cast<std::size_t>(j)];
      const bool asym = friction_.model == FrictionModelType::kAsymmetric;
      const double up = finite_or_zero(p.positive.static_friction);
      const double down = finite_or_zero(asym ? p.negative.static_friction : p.positive.static_friction);
      tf_filtered_[j] = std::clamp(out_.r[j], -down, up);
      tf_raw_[j] = tf_filtered_[j];
    } else if (first) {
      tf_filtered_[j] = 0.0;
    } else {
      // F[tau_f_model]: the observer's filter, over the same step.
      const FilterStep fs = filter_step(observer_.gains()[j], h, config_.discretization);
      tf_filtered_[j] = fs.apply(tf_filtered_[j], tf_raw_[j], x);
    }
    if (!rest) tf_raw_[j] = x;
    out_.tau_f[j] = tf_filtered_[j];
    out_.tau_ext[j] = out_.r[j] - out_.tau_f[j];
    out_.threshold[j] = rest ? th.rest[j] : th.moving[j] + th.slope[j] * std::abs(dq[j]);
    if (out_.valid && std::abs(out_.tau_ext[j]) > out_.threshold[j]) {
      out_.over[j] = 1;
      out_.collision = true;
      out_.isolated = j + 1;
    }
  }
  if (out_.valid && config_.energy_threshold > 0.0 && std::abs(out_.sigma) > config_.energy_threshold) out_.collision = true;
  return out_;
}

}  // namespace ident::runtime
