#include "ident/runtime/reaction.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ident::runtime {
namespace {

constexpr ReactionMode kModes[] = {ReactionMode::kNone,         ReactionMode::kStop,
                                   ReactionMode::kWithdraw,     ReactionMode::kReflex,
                                   ReactionMode::kFloat,        ReactionMode::kDamper,
                                   ReactionMode::kSpringDamper, ReactionMode::kAdmittance};

/// Expands a size-1 vector to n and checks every entry; an empty vector is an error when required.
Eigen::VectorXd per_joint(const char* mode, const char* what, const Eigen::VectorXd& v, int n,
                          bool required, bool allow_zero) {
  if (v.size() == 0) {
    if (required)
      throw std::invalid_argument(
          fmt::format("reaction {}: {}: required (1 or {} values)", mode, what, n));
    return {};
  }
  if (v.size() != 1 && v.size() != n)
    throw std::invalid_argument(
        fmt::format("reaction {}: {}: expected 1 or {} values, got {}", mode, what, n, v.size()));
  Eigen::VectorXd out = v.size() == 1 ? Eigen::VectorXd::Constant(n, v[0]) : v;
  for (int j = 0; j < n; ++j) {
    const double x = out[j];
    if (!std::isfinite(x) || x < 0.0 || (!allow_zero && x == 0.0)) {
      throw std::invalid_argument(fmt::format("reaction {}: {}[{}]: must be finite and {}, got {}",
                                              mode, what, v.size() == 1 ? 0 : j,
                                              allow_zero ? ">= 0" : "> 0", x));
    }
  }
  return out;
}

bool finite(const Eigen::Ref<const Eigen::VectorXd>& v) { return v.allFinite(); }

}  // namespace

const char* reaction_mode_name(ReactionMode mode) {
  switch (mode) {
    case ReactionMode::kNone:
      return "none";
    case ReactionMode::kStop:
      return "stop";
    case ReactionMode::kWithdraw:
      return "withdraw";
    case ReactionMode::kReflex:
      return "reflex";
    case ReactionMode::kFloat:
      return "float";
    case ReactionMode::kDamper:
      return "damper";
    case ReactionMode::kSpringDamper:
      return "spring-damper";
    case ReactionMode::kAdmittance:
      return "admittance";
  }
  return "?";
}

std::optional<ReactionMode> parse_reaction_mode(std::string_view name) {
  for (const ReactionMode m : kModes)
    if (name == reaction_mode_name(m)) return m;
  return std::nullopt;
}

std::string reaction_mode_names() {
  std::string s;
  for (const ReactionMode m : kModes) {
    if (!s.empty()) s += '|';
    s += reaction_mode_name(m);
  }
  return s;
}

ReactionParams default_reaction_params(ReactionMode mode, const Eigen::VectorXd& inertia) {
  if (inertia.size() == 0 || !inertia.allFinite() || (inertia.array() <= 0.0).any()) {
    throw std::invalid_argument(
        "default_reaction_params: the inertia diagonal must be non-empty, finite and positive");
  }
  ReactionParams p;
  p.mode = mode;
  const double time_constant = 0.05;      // s, damper and admittance
  const double omega = 2.0 * M_PI * 2.0;  // rad/s, spring-damper
  const double zeta = 0.3;
  p.damping = inertia / time_constant;
  if (mode == ReactionMode::kSpringDamper) {
    p.stiffness = inertia * omega * omega;
    p.damping = inertia * (2.0 * zeta * omega);
  }
  p.reflex_gain = Eigen::VectorXd::Constant(1, 1.0);
  p.admittance_gain = inertia.cwiseInverse() * time_constant;
  p.max_velocity = Eigen::VectorXd::Constant(1, 1.0);
  return p;
}

Reaction::Reaction(int n, const ReactionParams& params) : n_(n), params_(params) {
  const char* name = reaction_mode_name(params.mode);
  if (n < 1)
    throw std::invalid_argument(
        fmt::format("reaction {}: the robot needs at least one joint, got {}", name, n));
  const ReactionMode m = params.mode;
  params_.stiffness =
      per_joint(name, "stiffness", params.stiffness, n, m == ReactionMode::kSpringDamper, false);
  params_.damping = per_joint(name, "damping", params.damping, n,
                              m == ReactionMode::kDamper || m == ReactionMode::kSpringDamper,
                              m != ReactionMode::kDamper);
  params_.reflex_gain =
      per_joint(name, "reflex_gain", params.reflex_gain, n, m == ReactionMode::kReflex, false);
  params_.admittance_gain = per_joint(name, "admittance_gain", params.admittance_gain, n,
                                      m == ReactionMode::kAdmittance, false);
  params_.max_velocity = per_joint(name, "max_velocity", params.max_velocity, n, false, false);
  if (m == ReactionMode::kWithdraw) {
    if (!(std::isfinite(params.withdraw_distance) && params.withdraw_distance > 0.0)) {
      throw std::invalid_argument(
          fmt::format("reaction withdraw: withdraw_distance: must be finite and > 0 rad, got {}",
                      params.withdraw_distance));
    }
    if (!(std::isfinite(params.withdraw_time) && params.withdraw_time > 0.0)) {
      throw std::invalid_argument(
          fmt::format("reaction withdraw: withdraw_time: must be finite and > 0 s, got {}",
                      params.withdraw_time));
    }
  }
  if (m == ReactionMode::kStop &&
      !(std::isfinite(params.stop_gain_scale) && params.stop_gain_scale >= 1.0)) {
    throw std::invalid_argument(fmt::format(
        "reaction stop: stop_gain_scale: must be finite and >= 1, got {}", params.stop_gain_scale));
  }
  out_.q_detect = Eigen::VectorXd::Zero(n);
  out_.tau = Eigen::VectorXd::Zero(n);
  out_.q_ref = Eigen::VectorXd::Zero(n);
  out_.dq_ref = Eigen::VectorXd::Zero(n);
  out_.ddq_ref = Eigen::VectorXd::Zero(n);
  r_ = Eigen::VectorXd::Zero(n);
  direction_ = Eigen::VectorXd::Zero(n);
  reset();
}

void Reaction::reset() noexcept {
  out_.kind = ReactionKind::kNone;
  out_.active = false;
  out_.t_trigger = 0.0;
  out_.gain_scale = 1.0;
  out_.faults = kReactionFaultNone;
  out_.tau.setZero();
  out_.dq_ref.setZero();
  out_.ddq_ref.setZero();
}

void Reaction::trigger(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& r) noexcept {
  out_.active = true;
  out_.t_trigger = t;
  out_.q_detect = q;
  out_.q_ref = q;
  out_.dq_ref.setZero();
  out_.ddq_ref.setZero();
  t_prev_ = t;
  // Withdraw direction: against the residual, i.e. along the external torque on the arm.
  const double peak = r.cwiseAbs().maxCoeff();
  if (peak > 0.0) {
    direction_ = -r / peak;
  } else {
    direction_.setZero();  // nothing to go by (e.g. the energy channel fired): withdraw holds
  }
  switch (params_.mode) {
    case ReactionMode::kNone:
      out_.kind = ReactionKind::kNone;
      break;
    case ReactionMode::kStop:
    case ReactionMode::kWithdraw:
    case ReactionMode::kAdmittance:
      out_.kind = ReactionKind::kReference;
      break;
    case ReactionMode::kReflex:
    case ReactionMode::kFloat:
    case ReactionMode::kDamper:
    case ReactionMode::kSpringDamper:
      out_.kind = ReactionKind::kTorque;
      break;
  }
  out_.gain_scale = params_.mode == ReactionMode::kStop ? params_.stop_gain_scale : 1.0;
}

const ReactionOutput& Reaction::update(double t, bool collision,
                                       const Eigen::Ref<const Eigen::VectorXd>& q,
                                       const Eigen::Ref<const Eigen::VectorXd>& dq,
                                       const Eigen::Ref<const Eigen::VectorXd>& r,
                                       const Eigen::Ref<const Eigen::VectorXd>& g,
                                       const Eigen::Ref<const Eigen::VectorXd>& f) noexcept {
  out_.faults = kReactionFaultNone;
  if (q.size() != n_ || dq.size() != n_ || r.size() != n_ || g.size() != n_ || f.size() != n_) {
    out_.faults |= kReactionFaultSize;
    return out_;
  }
  for (int j = 0; j < n_; ++j) {
    const bool ok = std::isfinite(r[j]);
    r_[j] = ok ? r[j] : 0.0;
    if (!ok) out_.faults |= kReactionFaultResidual;
  }
  if (!finite(q) || !finite(dq) || !finite(g) || !finite(f) || !std::isfinite(t)) {
    out_.faults |= kReactionFaultState;
    return out_;
  }
  if (!out_.active) {
    if (!collision || params_.mode == ReactionMode::kNone) return out_;
    trigger(t, q, r_);
  } else if (!(t >= t_prev_)) {
    out_.faults |= kReactionFaultState;  // time went backwards: hold
    return out_;
  }
  const double h = t - t_prev_;
  t_prev_ = t;
  const double tau_rel = t - out_.t_trigger;
  const double fc = params_.friction_compensation ? 1.0 : 0.0;

  switch (params_.mode) {
    case ReactionMode::kNone:
      break;
    case ReactionMode::kStop:
      break;  // q_ref = q_d, dq_ref = 0 since the trigger
    case ReactionMode::kWithdraw: {
      const double T = params_.withdraw_time;
      const double L = params_.withdraw_distance;
      const double s = tau_rel < T ? 0.5 * (1.0 - std::cos(M_PI * tau_rel / T)) : 1.0;
      const double ds = tau_rel < T ? 0.5 * M_PI / T * std::sin(M_PI * tau_rel / T) : 0.0;
      const double dds =
          tau_rel < T ? 0.5 * (M_PI / T) * (M_PI / T) * std::cos(M_PI * tau_rel / T) : 0.0;
      for (int j = 0; j < n_; ++j) {
        out_.q_ref[j] = out_.q_detect[j] + s * L * direction_[j];
        out_.dq_ref[j] = ds * L * direction_[j];
        out_.ddq_ref[j] = dds * L * direction_[j];
      }
      break;
    }
    case ReactionMode::kAdmittance: {
      for (int j = 0; j < n_; ++j) {
        out_.q_ref[j] += h * out_.dq_ref[j];  // the previous cycle's velocity over its step
        double v = -params_.admittance_gain[j] * r_[j];
        if (params_.max_velocity.size() == n_)
          v = std::clamp(v, -params_.max_velocity[j], params_.max_velocity[j]);
        out_.dq_ref[j] = v;
      }
      break;
    }
    case ReactionMode::kReflex:
      for (int j = 0; j < n_; ++j) out_.tau[j] = g[j] + fc * f[j] - params_.reflex_gain[j] * r_[j];
      break;
    case ReactionMode::kFloat:
      for (int j = 0; j < n_; ++j) out_.tau[j] = g[j] + fc * f[j];
      break;
    case ReactionMode::kDamper:
      for (int j = 0; j < n_; ++j) out_.tau[j] = g[j] + fc * f[j] - params_.damping[j] * dq[j];
      break;
    case ReactionMode::kSpringDamper:
      for (int j = 0; j < n_; ++j) {
        out_.tau[j] = g[j] + fc * f[j] + params_.stiffness[j] * (out_.q_detect[j] - q[j]) -
                      params_.damping[j] * dq[j];
      }
      break;
  }
  return out_;
}

}  // namespace ident::runtime
