#pragma once
// Synthetic logs for the dynamics-fit tests: multi-sine motion, torque from the regressor with a
// "true" pi (inverse dynamics, independent of the fit's q'' estimate) plus odd friction and noise.

#include <cmath>
#include <random>

#include "ident/dynamics/regressor.hpp"
#include "ident/io/log.hpp"
#include "random_body.hpp"

namespace ident::test {

struct SyntheticFriction {
  Eigen::VectorXd coulomb, viscous;  // N·m, N·m·s/rad per joint
};

/// tau = Y(q, dq, ddq) pi_true + coulomb sgn(dq) + viscous dq + N(0, noise^2); q_j = sum of 4
/// sines per joint (amplitudes ~0.6 rad, 0.05-0.4 Hz), phases from `seed`; rate Hz, duration s.
inline Log synthetic_log(const RobotModel& model, const Eigen::VectorXd& pi_true,
                         const SyntheticFriction& fr, double duration, double rate, double noise,
                         unsigned seed) {
  const int n = model.dof();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * M_PI), amp(0.5, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double f0 = 0.05;
  const int harmonics = 4;
  Eigen::MatrixXd a(n, harmonics), ph(n, harmonics);
  for (int j = 0; j < n; ++j) {
    for (int h = 0; h < harmonics; ++h) {
      a(j, h) = amp(rng) * 0.6 / (h + 1);
      ph(j, h) = phase(rng);
    }
  }
  const auto N = static_cast<Eigen::Index>(duration * rate);
  Log log;
  log.n_joints = n;
  log.q.resize(n, N);
  log.dq.resize(n, N);
  log.tau.resize(n, N);
  RegressorWorkspace ws(model);
  Eigen::VectorXd q(n), dq(n), ddq(n);
  for (Eigen::Index k = 0; k < N; ++k) {
    const double t = static_cast<double>(k) / rate;
    log.t.push_back(t);
    for (int j = 0; j < n; ++j) {
      q[j] = dq[j] = ddq[j] = 0.0;
      for (int h = 0; h < harmonics; ++h) {
        const double w = 2.0 * M_PI * f0 * (h + 1 + 0.3 * j);
        q[j] += a(j, h) * std::sin(w * t + ph(j, h));
        dq[j] += a(j, h) * w * std::cos(w * t + ph(j, h));
        ddq[j] -= a(j, h) * w * w * std::sin(w * t + ph(j, h));
      }
    }
    compute_regressor(model, ws, q, dq, ddq);
    const Eigen::VectorXd tau = ws.Y * pi_true;
    for (int j = 0; j < n; ++j) {
      const double s = dq[j] > 0 ? 1.0 : (dq[j] < 0 ? -1.0 : 0.0);
      log.tau(j, k) = tau[j] + fr.coulomb[j] * s + fr.viscous[j] * dq[j] + noise * gauss(rng);
    }
    log.q.col(k) = q;
    log.dq.col(k) = dq;
  }
  update_time_steps(log);
  return log;
}

/// The wrong-URDF perturbation of every body: mass x[0.8, 1.25], CoM +-3 cm, inertia about
/// the CoM x[0.7, 1.4] (one factor per principal axis, kept realizable), armature x[0.6, 1.5].
inline Eigen::VectorXd perturbed_parameters(const RobotModel& model, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> mass(0.8, 1.25), com(-0.03, 0.03), inertia(0.7, 1.4),
      arm(0.6, 1.5);
  const int n = model.dof();
  Eigen::VectorXd pi(11 * n);
  for (int k = 0; k < n; ++k) {
    const BodyInfo& b = model.bodies()[static_cast<std::size_t>(k)];
    const double m = b.mass * mass(rng);
    const Eigen::Vector3d c = b.com + Eigen::Vector3d(com(rng), com(rng), com(rng));
    // Scale the second moments (S = 1/2 tr(I) - I, all >= 0 for a realizable body): stays
    // realizable.
    const Eigen::Matrix3d S =
        0.5 * b.inertia_com.trace() * Eigen::Matrix3d::Identity() - b.inertia_com;
    const Eigen::Vector3d f(inertia(rng), inertia(rng), inertia(rng));
    const Eigen::Matrix3d Sf = f.cwiseSqrt().asDiagonal() * S * f.cwiseSqrt().asDiagonal();
    const Eigen::Matrix3d ic = Sf.trace() * Eigen::Matrix3d::Identity() - Sf;
    pi.segment<10>(10 * k) = body_inertial_parameters(m, c, ic * (m / b.mass));
    pi[10 * n + k] = model.drives()[static_cast<std::size_t>(k)].armature * arm(rng);
  }
  return pi;
}

}  // namespace ident::test
