#pragma once
// Synthetic friction data for the fit tests, generated through the real dynamics:
//
// inverse_dynamics_log: a prescribed smooth motion q(t) (sums of sines), drive torque
//   tau = M(q) q'' + C(q,dq) dq + g(q) + tau_f(dq) with tau_f from the friction model itself
//   (slip law at every sample), through the shared generator tests/support/synthetic_log.hpp.
//   Noise-free and exact at the samples: the recovery benchmark.
//
// simulate_pd: forward dynamics (compute_mass_matrix/coriolis/gravity, semi-implicit Euler at
//   dt_sim) of a PD + gravity-compensation controller tracking rest-to-rest cosine moves, with
//   Karnopp stick-slip friction per joint: a joint at rest stays locked (q'' = 0) while the
//   torque it must hold is below tau_s, and slips with tau_c sgn(dq) + viscous(dq) otherwise.
//   The log is decimated to dt_log with dq_des optional. What a real position-controlled joint
//   does at breakaway, including holding torques below tau_s at rest.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "ident/io/log.hpp"
#include "ident/model/dynamics.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/friction_model.hpp"
#include "../support/synthetic_log.hpp"

namespace ident::test {

/// A random excitation for n joints: 3 harmonics each, amplitudes such that |dq| reaches ~1 rad/s.
inline SineMotion random_motion(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> amp(0.15, 0.35), freq(0.4, 1.6), ph(0.0, 6.28);
  SineMotion m;
  for (int j = 0; j < n; ++j) {
    m.q0.push_back(0.3 * (j % 2 == 0 ? 1.0 : -1.0));
    m.a.emplace_back();
    m.w.emplace_back();
    m.phi.emplace_back();
    for (int i = 0; i < 3; ++i) {
      m.a.back().push_back(amp(rng));
      m.w.back().push_back(freq(rng) * (i + 1));
      m.phi.back().push_back(ph(rng));
    }
  }
  return m;
}

/// Per-joint friction law of the generator: the model's slip law (any region argument works).
struct TrueFriction {
  FrictionModelType type = FrictionModelType::kOdd;
  bool offset = false;
  std::vector<JointFrictionParameters> joints;
  [[nodiscard]] double slip(int j, double dq) const {
    return friction_torque(type, joints[static_cast<std::size_t>(j)], offset, Region::kSlip, dq,
                           0.0);
  }
};

/// Noise-free log from inverse dynamics (tests/support/synthetic_log.hpp) plus fr's slip law on
/// every joint; sample steps h (1 +- jitter) with a fixed seed.
inline Log inverse_dynamics_log(const RobotModel& model, const SineMotion& motion,
                                const TrueFriction& fr, double T, double h, double jitter = 0.0,
                                unsigned seed = 1) {
  std::mt19937 rng(seed);
  auto add_u = [&fr](double, const Eigen::VectorXd&, const Eigen::VectorXd& dq,
                     Eigen::VectorXd& tau) {
    for (Eigen::Index j = 0; j < tau.size(); ++j) tau[j] += fr.slip(static_cast<int>(j), dq[j]);
  };
  return inverse_dynamics_log(model, jittered_times(T, h, jitter, rng), motion, add_u);
}

/// Rest-to-rest move of joint j: from t0 over duration T by amplitude A (cosine velocity profile).
struct Move {
  int joint = 0;
  double t0 = 0.0, T = 1.0, A = 0.5;
};

struct PdOptions {
  double T = 10.0;       ///< s simulated
  double dt_sim = 1e-4;  ///< s, integration step
  int decimate = 10;     ///< log every decimate-th step
  std::vector<double> kp, kd;
  bool log_dq_des = false;
  double stick_speed = 1e-6;  ///< rad/s: |dq| below this after a sign change locks the joint
};

/// Karnopp stick-slip simulation (see the header comment). fr.joints[j].positive.static_friction
/// is tau_s, coulomb is tau_c, viscous the slip law's.
inline Log simulate_pd(const RobotModel& model, const std::vector<Move>& moves,
                       const Eigen::VectorXd& q_start, const TrueFriction& fr, const PdOptions& o) {
  const int n = model.dof();
  DynamicsWorkspace ws(model);
  Eigen::VectorXd q = q_start, dq = Eigen::VectorXd::Zero(n), qd(n), dqd(n), tau(n), f(n), a(n),
                  qdd(n);
  std::vector<bool> stuck(static_cast<std::size_t>(n), true);
  Log log;
  log.n_joints = n;
  const int steps = static_cast<int>(o.T / o.dt_sim);
  const Eigen::Index N = steps / o.decimate + 1;
  log.q.resize(n, N);
  log.dq.resize(n, N);
  log.tau.resize(n, N);
  if (o.log_dq_des) {
    log.has_dq_des = true;
    log.dq_des.resize(n, N);
  }
  auto desired = [&](double t) {
    qd = q_start;
    dqd.setZero();
    for (const Move& m : moves) {
      const double s = (t - m.t0) / m.T;
      if (s <= 0.0) continue;
      if (s >= 1.0) {
        qd[m.joint] += m.A;
        continue;
      }
      qd[m.joint] += m.A * 0.5 * (1.0 - std::cos(M_PI * s));
      dqd[m.joint] += m.A * 0.5 * M_PI / m.T * std::sin(M_PI * s);
    }
  };
  Eigen::Index row = 0;
  for (int step = 0; step <= steps; ++step) {
    const double t = step * o.dt_sim;
    desired(t);
    compute_mass_matrix(model, ws, q);
    compute_coriolis(model, ws, q, dq);
    compute_gravity(model, ws, q);
    for (int j = 0; j < n; ++j) {
      tau[j] = ws.g[j] + o.kp[static_cast<std::size_t>(j)] * (qd[j] - q[j]) +
               o.kd[static_cast<std::size_t>(j)] * (dqd[j] - dq[j]);
    }
    a = tau - ws.c - ws.g;  // = M qdd + f
    // Solve with the stuck joints locked; release any whose holding torque exceeds tau_s.
    for (int iter = 0; iter <= n; ++iter) {
      std::vector<int> freej;
      for (int j = 0; j < n; ++j) {
        if (!stuck[static_cast<std::size_t>(j)]) freej.push_back(j);
      }
      const Eigen::Index nf = static_cast<Eigen::Index>(freej.size());
      Eigen::MatrixXd Mff(nf, nf);
      Eigen::VectorXd rhs(nf);
      for (Eigen::Index x = 0; x < nf; ++x) {
        const int j = freej[static_cast<std::size_t>(x)];
        // A free joint at exactly zero speed (just released) slips in the direction it is pushed.
        const double dir = dq[j] != 0.0 ? dq[j] : a[j];
        f[j] = fr.slip(j, dq[j] != 0.0 ? dq[j] : 0.0);
        if (dq[j] == 0.0)
          f[j] = fr.joints[static_cast<std::size_t>(j)].positive.coulomb * sign_of(dir);
        rhs[x] = a[j] - f[j];
        for (Eigen::Index y = 0; y < nf; ++y)
          Mff(x, y) = ws.M(j, freej[static_cast<std::size_t>(y)]);
      }
      const Eigen::VectorXd qdd_f =
          nf > 0 ? Eigen::VectorXd(Mff.ldlt().solve(rhs)) : Eigen::VectorXd();
      qdd.setZero();
      for (Eigen::Index x = 0; x < nf; ++x) qdd[freej[static_cast<std::size_t>(x)]] = qdd_f[x];
      bool released = false;
      for (int j = 0; j < n; ++j) {
        if (!stuck[static_cast<std::size_t>(j)]) continue;
        f[j] = a[j] - ws.M.row(j).dot(qdd);  // holding torque
        if (std::abs(f[j]) > fr.joints[static_cast<std::size_t>(j)].positive.static_friction) {
          stuck[static_cast<std::size_t>(j)] = false;
          released = true;
        }
      }
      if (!released) break;
    }
    if (step % o.decimate == 0 && row < N) {
      log.t.push_back(t);
      log.q.col(row) = q;
      log.dq.col(row) = dq;
      log.tau.col(row) = tau;
      if (o.log_dq_des) log.dq_des.col(row) = dqd;
      ++row;
    }
    // Semi-implicit Euler; a free joint whose velocity changes sign (or reaches ~0) locks.
    for (int j = 0; j < n; ++j) {
      if (stuck[static_cast<std::size_t>(j)]) {
        dq[j] = 0.0;
        continue;
      }
      const double v = dq[j] + o.dt_sim * qdd[j];
      if (dq[j] != 0.0 && (v * dq[j] < 0.0 || std::abs(v) < o.stick_speed)) {
        dq[j] = 0.0;
        stuck[static_cast<std::size_t>(j)] = true;
      } else {
        dq[j] = v;
      }
    }
    q += o.dt_sim * dq;
  }
  log.q.conservativeResize(n, row);
  log.dq.conservativeResize(n, row);
  log.tau.conservativeResize(n, row);
  if (o.log_dq_des) log.dq_des.conservativeResize(n, row);
  update_time_steps(log);
  return log;
}

}  // namespace ident::test
