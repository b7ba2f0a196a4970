#pragma once
// Synthetic payload logs from ident's own dynamics, for the fast tests (no MuJoCo):
//
// RestToRest: quintic rest-to-rest moves through a list of poses, with a rest at each, and an
//   optional extra motion added to every joint (for dynamic excitation).
// inverse_dynamics_log: tau = M q'' + C dq + g of the TRUTH model (the robot with the payload
//   folded in, RobotModel::with_payload) + friction: the slip law while a joint moves; while it
//   rests, a holding torque drawn once per rest and joint, uniform in +-hold_fraction tau_s (a
//   real joint at rest holds whatever the drive leaves it, up to tau_s). Optional Gaussian torque
//   noise. Exact at the samples; sample steps h (1 +- jitter), fixed seeds. Through the shared
//   generator tests/support/synthetic_log.hpp.
// friction_file: the friction.yaml contents for that friction (what `ident friction` would give
//   with perfect data), K = 25 1/s, eps 1e-3 rad/s, fit.rms = the noise sigma (or 1 % of the
//   rating).

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "ident/io/log.hpp"
#include "ident/model/dynamics.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/friction_model.hpp"
#include "ident/observe/friction_yaml.hpp"
#include "../support/synthetic_log.hpp"

namespace ident::test {

/// Odd-law friction per joint, a fixed fraction of each joint's rating (like the simulator's
/// defaults): tau_c 3 %, tau_s 1.4 tau_c, b3 1.5 % per rad/s, small b1, b2.
inline std::vector<JointFrictionParameters> synthetic_friction(const RobotModel& model) {
  std::vector<JointFrictionParameters> out;
  for (int j = 0; j < model.dof(); ++j) {
    const auto& lim = model.drives()[static_cast<std::size_t>(j)].torque_limit;
    const double r = lim ? *lim : 50.0;
    JointFrictionParameters p;
    p.positive.coulomb = 0.03 * r * (1.0 + 0.1 * j);
    p.positive.static_friction = 1.4 * p.positive.coulomb;
    p.positive.viscous = {0.0008 * r, 0.0005 * r, 0.015 * r};
    p.negative = p.positive;
    out.push_back(p);
  }
  return out;
}

/// Torque noise like the simulator's default current noise: 0.2 % of each joint's rating.
inline Eigen::VectorXd default_noise(const RobotModel& model) {
  Eigen::VectorXd s(model.dof());
  for (int j = 0; j < model.dof(); ++j)
    s[j] = 0.002 * model.drives()[static_cast<std::size_t>(j)].torque_limit.value_or(50.0);
  return s;
}

inline FrictionFile friction_file(const RobotModel& model,
                                  const std::vector<JointFrictionParameters>& fr,
                                  const Eigen::VectorXd& sigma) {
  FrictionFile f;
  f.robot = model.robot_yaml_path();
  f.model = FrictionModelType::kOdd;
  f.velocity_deadband = Eigen::VectorXd::Constant(model.dof(), 1e-3);
  f.observer_gain = Eigen::VectorXd::Constant(model.dof(), 25.0);
  f.regressor = RegressorKind::kFiltered;
  f.discretization = Discretization::kExact;
  for (int j = 0; j < model.dof(); ++j) {
    JointFriction jf;
    jf.name = model.drives()[static_cast<std::size_t>(j)].name;
    jf.params = fr[static_cast<std::size_t>(j)];
    jf.fit.rms =
        sigma.size() == model.dof() && sigma[j] > 0.0
            ? sigma[j]
            : 0.01 * model.drives()[static_cast<std::size_t>(j)].torque_limit.value_or(50.0);
    f.joints.push_back(jf);
  }
  return f;
}

/// Quintic rest-to-rest moves through `poses` (rest first at poses[0], then move, rest, ...).
struct RestToRest {
  std::vector<Eigen::VectorXd> poses;
  double move = 2.5;  ///< s per move
  double rest = 1.0;  ///< s per rest
  /// Optional extra motion added on top (e.g. sines for dynamic excitation): q += extra(t).
  std::function<void(double, Eigen::VectorXd&, Eigen::VectorXd&, Eigen::VectorXd&)> extra;

  [[nodiscard]] double duration() const {
    return static_cast<double>(poses.size() - 1) * (rest + move) + rest;
  }

  /// q, dq, ddq at t; `rest_index` = index of the rest (pose) when resting, -1 when moving.
  void eval(double t, Eigen::VectorXd& q, Eigen::VectorXd& dq, Eigen::VectorXd& ddq,
            int& rest_index) const {
    const double period = rest + move;
    int i = static_cast<int>(std::floor(t / period));
    i = std::max(0, std::min(i, static_cast<int>(poses.size()) - 1));
    const double tau = t - i * period;
    dq.setZero();
    ddq.setZero();
    if (tau < rest || i + 1 >= static_cast<int>(poses.size())) {
      q = poses[static_cast<std::size_t>(i)];
      rest_index = i;
    } else {
      const double s = (tau - rest) / move;
      const double p = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
      const double v = 30.0 * s * s * (1.0 - s) * (1.0 - s) / move;
      const double a = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (move * move);
      const Eigen::VectorXd d =
          poses[static_cast<std::size_t>(i) + 1] - poses[static_cast<std::size_t>(i)];
      q = poses[static_cast<std::size_t>(i)] + p * d;
      dq = v * d;
      ddq = a * d;
      rest_index = -1;
    }
    if (extra) {
      Eigen::VectorXd eq(q.size()), edq(q.size()), eddq(q.size());
      extra(t, eq, edq, eddq);
      q += eq;
      dq += edq;
      ddq += eddq;
      if (edq.cwiseAbs().maxCoeff() > 0.0) rest_index = -1;
    }
  }
};

struct SyntheticOptions {
  double h = 0.002;            ///< s, nominal sample step
  double jitter = 0.2;         ///< relative step jitter
  double hold_fraction = 0.8;  ///< holding torques at rest uniform in +-this x tau_s
  Eigen::VectorXd noise;       ///< torque noise sigma per joint (N·m); empty: none
  unsigned seed = 1;
};

/// See the file comment. `truth` is the robot WITH the payload; friction as synthetic_friction.
inline Log inverse_dynamics_log(const RobotModel& truth, const RestToRest& motion,
                                const std::vector<JointFrictionParameters>& fr,
                                const SyntheticOptions& o) {
  const int n = truth.dof();
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> hold(-o.hold_fraction, o.hold_fraction);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<double> t = jittered_times(motion.duration(), o.h, o.jitter, rng);
  // Holding torque per rest and joint.
  Eigen::MatrixXd holds(n, static_cast<Eigen::Index>(motion.poses.size()));
  for (Eigen::Index i = 0; i < holds.cols(); ++i) {
    for (int j = 0; j < n; ++j)
      holds(j, i) = hold(rng) * fr[static_cast<std::size_t>(j)].positive.static_friction;
  }
  int rest_index = -1;
  auto move = [&](double tk, Eigen::VectorXd& q, Eigen::VectorXd& dq, Eigen::VectorXd& ddq) {
    motion.eval(tk, q, dq, ddq, rest_index);
  };
  // Called right after move() at the same sample: rest_index is this sample's.
  auto add_u = [&](double, const Eigen::VectorXd&, const Eigen::VectorXd& dq,
                   Eigen::VectorXd& tau) {
    for (int j = 0; j < n; ++j) {
      const double f =
          dq[j] != 0.0 ? friction_torque(FrictionModelType::kOdd, fr[static_cast<std::size_t>(j)],
                                         false, Region::kSlip, dq[j], 0.0)
                       : (rest_index >= 0 ? holds(j, rest_index) : 0.0);
      tau[j] += f;
      if (o.noise.size() == n) tau[j] += o.noise[j] * gauss(rng);
    }
  };
  return inverse_dynamics_log(truth, std::move(t), move, add_u);
}

}  // namespace ident::test
