#include "ident/runtime/detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "ident/core/error.hpp"

namespace ident::runtime {
namespace {

void require_size(const char* what, Eigen::Index got, int n) {
  if (got != n)
    throw_size_mismatch(what, static_cast<std::size_t>(n), static_cast<std::size_t>(got));
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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
  f.terms = file.terms;
  f.velocity_deadband = file.velocity_deadband;
  for (const auto& j : file.joints) {
    f.joints.push_back(j.params);
    f.has_offset.push_back(j.has_offset);
  }
  return f;
}

namespace {

/// Parameters the data could not identify (NaN) contribute nothing: zero, a Stribeck shape that
/// is not usable switches the dip off (v_s = 0), a T_ref that is not finite the temperature term.
void sanitize(JointFrictionParameters& p) {
  const bool has_t_ref = std::isfinite(p.reference_temperature);
  if (!has_t_ref) p.reference_temperature = 0.0;
  for (FrictionSide* s : {&p.positive, &p.negative}) {
    s->coulomb = finite_or_zero(s->coulomb);
    s->static_friction = finite_or_zero(s->static_friction);
    for (double& b : s->viscous) b = finite_or_zero(b);
    if (!(s->stribeck_exponent > 0.0) || !std::isfinite(s->stribeck_exponent))
      s->stribeck_velocity = 0.0;
    s->stribeck_velocity = finite_or_zero(s->stribeck_velocity);
    FrictionCoefficients& c = s->temperature;
    c.coulomb = has_t_ref ? finite_or_zero(c.coulomb) : 0.0;
    c.static_friction = has_t_ref ? finite_or_zero(c.static_friction) : 0.0;
    for (double& b : c.viscous) b = has_t_ref ? finite_or_zero(b) : 0.0;
    s->load = finite_or_zero(s->load);
  }
  p.offset = finite_or_zero(p.offset);
}

/// The region of this sample, with the kept hold sign updated (runtime_friction's rule).
Region runtime_region(double eps, double dq, double dq_des, double& hold_sign) {
  if (std::abs(dq) >= eps) {
    hold_sign = dq > 0.0 ? 1.0 : -1.0;
    return Region::kSlip;
  }
  if (std::abs(dq_des) >= eps) {
    hold_sign = dq_des > 0.0 ? 1.0 : -1.0;
    return Region::kBreakaway;
  }
  return Region::kStick;
}

bool has_offset(const FrictionSet& f, int j) {
  return !f.has_offset.empty() && f.has_offset[static_cast<std::size_t>(j)];
}

/// runtime_friction on sanitized parameters `p`. Without terms, the base model's own formula
/// (the results of models without terms stay bit for bit as they were).
double model_friction(FrictionModelType type, const FrictionTerms& terms,
                      const JointFrictionParameters& p, bool offset, double eps, double dq,
                      double dq_des, double& hold_sign, double temperature, double load_torque) {
  const Region region = runtime_region(eps, dq, dq_des, hold_sign);
  if (!terms.any()) return friction_torque(type, p, offset, region, dq, hold_sign);
  FrictionInput in;
  in.region = region;
  in.dq = dq;
  in.hold_sign = hold_sign;
  in.temperature = temperature;
  in.load_torque = load_torque;
  return friction_torque(type, terms, p, offset, in);
}

}  // namespace

HoldBand hold_band(const FrictionSet& f, int j, double temperature) noexcept {
  const JointFrictionParameters& p = f.joints[static_cast<std::size_t>(j)];
  const double dT =
      f.terms.temperature && std::isfinite(temperature) && std::isfinite(p.reference_temperature)
          ? temperature - p.reference_temperature
          : 0.0;
  const auto at = [dT](const FrictionSide& s) {
    return std::max(0.0, finite_or_zero(s.static_friction) +
                             finite_or_zero(s.temperature.static_friction) * dT);
  };
  const bool asym = f.model == FrictionModelType::kAsymmetric;
  return {at(asym ? p.negative : p.positive), at(p.positive)};
}

double runtime_friction(const FrictionSet& f, int j, double dq, double dq_des,
                        double& hold_sign) noexcept {
  return runtime_friction(f, j, dq, dq_des, hold_sign, std::numeric_limits<double>::quiet_NaN(),
                          0.0);
}

double runtime_friction(const FrictionSet& f, int j, double dq, double dq_des, double& hold_sign,
                        double temperature, double load_torque) noexcept {
  JointFrictionParameters p = f.joints[static_cast<std::size_t>(j)];
  sanitize(p);
  return model_friction(f.model, f.terms, p, has_offset(f, j), f.velocity_deadband[j], dq, dq_des,
                        hold_sign, temperature, load_torque);
}

Detector::Detector(const RobotModel& model, const FrictionSet& friction,
                   const DetectorConfig& config)
    // Joint-torque mode: tau_J acts after the gear, on the links alone, so the observer's model is
    // the link side, M(q) without the armature (the rotor's B q'' is on the motor side of tau_J).
    : n_(model.dof()),
      friction_(friction),
      config_(config),
      observer_(config.mode == DetectorMode::kJointTorque ? model.without_armature() : model,
                observer_options(config)) {
  const int n = n_;
  if (config.mode == DetectorMode::kMotorTorque) {
    if (static_cast<int>(friction.joints.size()) != n)
      throw_size_mismatch("friction joints", static_cast<std::size_t>(n), friction.joints.size());
    require_size("friction velocity_deadband", friction.velocity_deadband.size(), n);
  } else {
    friction_.joints.assign(static_cast<std::size_t>(n), JointFrictionParameters{});
    friction_.terms = FrictionTerms{};
    friction_.velocity_deadband = Eigen::VectorXd::Constant(n, 1e-3);
  }
  for (JointFrictionParameters& p : friction_.joints) sanitize(p);
  if (friction_.velocity_deadband.size() == 0)
    friction_.velocity_deadband = Eigen::VectorXd::Constant(n, 1e-3);
  require_size("thresholds.rest", config.thresholds.rest.size(), n);
  require_size("thresholds.moving", config.thresholds.moving.size(), n);
  if (config_.thresholds.slope.size() == 0) config_.thresholds.slope = Eigen::VectorXd::Zero(n);
  require_size("thresholds.slope", config_.thresholds.slope.size(), n);
  if (config.input_is_current) require_size("current_gain", config.current_gain.size(), n);
  if (config.drive_limit.size() != 0) require_size("drive_limit", config.drive_limit.size(), n);
  if (config.velocity_limit.size() != 0) {
    require_size("velocity_limit", config.velocity_limit.size(), n);
  }
  const double margin = config.velocity_margin;
  if (margin != 0.0 && !(margin >= 1.0 && std::isfinite(margin))) {
    throw std::invalid_argument("detector: velocity_margin must be >= 1 (or 0: no check)");
  }
  if (!std::isfinite(config.position_slack) || config.position_slack < 0.0) {
    throw std::invalid_argument("detector: position_slack must be finite and >= 0");
  }
  // The plausibility bound per joint, margin x v_max; +inf where there is nothing to check.
  const double inf = std::numeric_limits<double>::infinity();
  v_max_ = Eigen::VectorXd::Constant(n, inf);
  for (int j = 0; j < n; ++j) {
    const auto& urdf = model.bodies()[static_cast<std::size_t>(j)].velocity_limit;
    const double v =
        config.velocity_limit.size() == n ? config.velocity_limit[j] : urdf.value_or(inf);
    if (margin > 0.0 && v > 0.0 && std::isfinite(v)) v_max_[j] = margin * v;
  }
  q_ref_ = Eigen::VectorXd::Zero(n);
  q_cand_ = Eigen::VectorXd::Zero(n);
  out_.r = Eigen::VectorXd::Zero(n);
  out_.tau_f = Eigen::VectorXd::Zero(n);
  out_.tau_ext = Eigen::VectorXd::Zero(n);
  out_.threshold = Eigen::VectorXd::Zero(n);
  out_.over = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1>::Zero(n);
  out_.at_rest = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1>::Zero(n);
  out_.settled = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1>::Zero(n);
  if (!std::isfinite(config.rest_settle))
    throw std::invalid_argument("detector: rest_settle must be finite");
  settle_ = Eigen::VectorXd(n);
  for (int j = 0; j < n; ++j)
    settle_[j] = config.rest_settle >= 0.0 ? config.rest_settle : 3.0 / observer_.gains()[j];
  rest_since_ = Eigen::VectorXd::Constant(n, kNaN);
  tau_m_ = Eigen::VectorXd::Zero(n);
  hold_sign_ = Eigen::VectorXd::Zero(n);
  tf_raw_ = Eigen::VectorXd::Zero(n);
  tf_filtered_ = Eigen::VectorXd::Zero(n);
}

void Detector::reset() noexcept {
  observer_.reset();
  started_ = false;
  chain_ = 0;
  hold_sign_.setZero();
  rest_since_.setConstant(kNaN);
}

bool Detector::continues(double t0, const Eigen::VectorXd& q0, double t,
                         const VectorCRef& q) const noexcept {
  const double h = t - t0;
  if (!(h > 0.0 && h <= config_.max_step)) return false;
  for (int j = 0; j < n_; ++j) {
    // v_max_ = inf (unchecked) gives inf here, and inf * h with h > 0 stays inf.
    if (std::abs(q[j] - q0[j]) > v_max_[j] * h + config_.position_slack) return false;
  }
  return true;
}

const DetectorOutput& Detector::update(double t, const VectorCRef& q, const VectorCRef& dq,
                                       const VectorCRef& drive, const VectorCRef& dq_des) noexcept {
  return step(t, q, dq, drive, dq_des, nullptr);
}

const DetectorOutput& Detector::update(double t, const VectorCRef& q, const VectorCRef& dq,
                                       const VectorCRef& drive, const VectorCRef& dq_des,
                                       const VectorCRef& temperature) noexcept {
  return step(t, q, dq, drive, dq_des, &temperature);
}

const DetectorOutput& Detector::step(double t, const VectorCRef& q, const VectorCRef& dq,
                                     const VectorCRef& drive, const VectorCRef& dq_des,
                                     const VectorCRef* temperature) noexcept {
  const int n = n_;
  out_.t = t;
  out_.faults = kFaultNone;
  out_.collision = false;
  out_.isolated = 0;
  out_.over.setZero();
  out_.restarted = false;
  if (q.size() != n || dq.size() != n || drive.size() != n || dq_des.size() != n ||
      (temperature != nullptr && temperature->size() != n)) {
    out_.faults |= kFaultSize;
    out_.valid = false;
    return out_;
  }
  if (!std::isfinite(t) || !q.allFinite() || !dq.allFinite() || !drive.allFinite() ||
      !dq_des.allFinite())
    out_.faults |= kFaultNonFinite;
  if (config_.drive_limit.size() == n) {
    for (int j = 0; j < n; ++j) {
      if (std::abs(drive[j]) >= config_.drive_limit[j]) out_.faults |= kFaultSaturated;
    }
  }
  for (int j = 0; j < n; ++j) {
    if (std::isfinite(dq[j]) && std::abs(dq[j]) > v_max_[j]) out_.faults |= kFaultVelocity;
  }
  if (out_.faults != kFaultNone) {
    // A value fault says nothing about time or position: the reference and any chain stay.
    out_.valid = false;
    return out_;
  }
  // Continuity (header comment): against the reference first, then against a pending chain.
  if (started_ && !continues(t_ref_, q_ref_, t, q)) {
    const bool confirmed = chain_ > 0 && continues(t_cand_, q_cand_, t, q);
    if (confirmed && chain_ >= kConfirmSamples) {
      observer_.reset();  // a real discontinuity: the integral cannot be trusted across it
      started_ = false;
    } else {
      const double h = t - t_ref_;
      out_.faults |= !(h > 0.0)             ? kFaultTimeBackwards
                     : h > config_.max_step ? kFaultTimeJump
                                            : kFaultPosition;
      chain_ = confirmed ? chain_ + 1 : 1;
      t_cand_ = t;
      q_cand_ = q;
      out_.valid = false;
      return out_;
    }
  }
  chain_ = 0;
  out_.restarted = !started_;
  if (config_.input_is_current) {
    tau_m_ = drive.cwiseProduct(config_.current_gain);
  } else {
    tau_m_ = drive;
  }
  // Inputs are checked above: MomentumObserver::update cannot throw here (sizes and time order).
  const bool first = !started_;
  const double h = first ? 0.0 : t - t_ref_;
  observer_.update(t, q, dq, tau_m_);
  started_ = true;
  t_ref_ = t;
  q_ref_ = q;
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
    const JointFrictionParameters& p = friction_.joints[static_cast<std::size_t>(j)];
    const double temp = temperature != nullptr ? (*temperature)[j] : kNaN;
    // tau_l = tau_m - r: the torque the gear transmits (header comment).
    const double x =
        motor ? model_friction(friction_.model, friction_.terms, p, has_offset(friction_, j), eps,
                               dq[j], dq_des[j], hs, temp, tau_m_[j] - out_.r[j])
              : 0.0;
    hold_sign_[j] = hs;
    if (!motor) {
      tf_filtered_[j] = 0.0;
    } else if (rest) {
      // Not slipping: the friction is whatever it holds, up to the breakaway torque (at this
      // temperature). Estimate it as r clipped to that band; the filtered model continues from
      // here when slip starts.
      const HoldBand band = hold_band(friction_, j, temp);
      tf_filtered_[j] = std::clamp(out_.r[j], -band.down, band.up);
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
    // The rest threshold once the joint has stayed in its deadband for settle_ s (a reversal
    // crosses it in a few samples, and the observer still carries the motion's lag error).
    if (!rest || first)
      rest_since_[j] = rest ? t : kNaN;
    else if (std::isnan(rest_since_[j]))
      rest_since_[j] = t;
    const bool settled = rest && t - rest_since_[j] >= settle_[j] - 1e-9;
    out_.settled[j] = settled ? 1 : 0;
    out_.threshold[j] = settled ? th.rest[j] : th.moving[j] + th.slope[j] * std::abs(dq[j]);
    if (out_.valid && std::abs(out_.tau_ext[j]) > out_.threshold[j]) {
      out_.over[j] = 1;
      out_.collision = true;
      out_.isolated = j + 1;
    }
  }
  if (out_.valid && config_.energy_threshold > 0.0 &&
      std::abs(out_.sigma) > config_.energy_threshold)
    out_.collision = true;
  return out_;
}

}  // namespace ident::runtime
