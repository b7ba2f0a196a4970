#pragma once
// Synthetic logs whose true friction has the optional terms (friction_model.hpp): a joint
// temperature that warms up over the log, Coulomb friction growing with the transmitted torque,
// a Stribeck curve at low speed. Through the real dynamics (tests/support/synthetic_log.hpp):
//   tau = M q'' + C dq + g + tau_f(dq, T(t), tau_l),   tau_l = M q'' + C dq + g (the rigid-body
// torque, what the transmission carries besides friction), slip law at every sample,
// plus white noise on tau (fixed seed). log.temperature holds T(t) for every joint.

#include <cmath>
#include <random>
#include <vector>

#include "ident/io/log.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/friction_model.hpp"
#include "../support/synthetic_log.hpp"

namespace ident::test {

/// Warm-up T(t) = T0 + rise (1 - exp(-t / tau)) / (1 - exp(-T_end / tau)): T0 at t = 0, T0 + rise
/// at t = T_end (°C).
struct WarmUp {
  double T0 = 25.0, rise = 20.0, tau = 8.0, T_end = 20.0;
  [[nodiscard]] double at(double t) const {
    return T0 + rise * (1.0 - std::exp(-t / tau)) / (1.0 - std::exp(-T_end / tau));
  }
};

struct TermsTruth {
  FrictionModelType type = FrictionModelType::kOdd;
  FrictionTerms terms;
  std::vector<JointFrictionParameters> joints;  ///< with the terms' members (and T_ref)
};

/// The log (see the header), T samples every h s, noise sigma (N·m) on tau.
inline Log terms_log(const RobotModel& model, const SineMotion& motion, const TermsTruth& truth,
                     const WarmUp& warm, double T, double h, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> white(0.0, 1.0);
  auto add_u = [&](double t, const Eigen::VectorXd&, const Eigen::VectorXd& dq,
                   Eigen::VectorXd& tau) {
    for (Eigen::Index j = 0; j < tau.size(); ++j) {
      FrictionInput in;
      in.region = Region::kSlip;
      in.dq = dq[j];
      in.temperature = warm.at(t);
      in.load_torque = tau[j];
      tau[j] += friction_torque(truth.type, truth.terms, truth.joints[static_cast<std::size_t>(j)],
                                false, in) +
                noise * white(rng);
    }
  };
  std::mt19937 trng(seed + 1000);
  Log log = inverse_dynamics_log(model, jittered_times(T, h, 0.0, trng), motion, add_u);
  log.has_temperature = true;
  log.temperature.resize(log.n_joints, static_cast<Eigen::Index>(log.n_samples()));
  for (std::size_t k = 0; k < log.n_samples(); ++k)
    log.temperature.col(static_cast<Eigen::Index>(k)).setConstant(warm.at(log.t[k]));
  return log;
}

}  // namespace ident::test
