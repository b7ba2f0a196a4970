#include "synthetic_log.hpp"

#include <cmath>

#include "ident/model/dynamics.hpp"

namespace ident::test {

void SineMotion::eval(double t, Eigen::VectorXd& q, Eigen::VectorXd& dq,
                      Eigen::VectorXd& ddq) const {
  for (std::size_t j = 0; j < q0.size(); ++j) {
    double x = q0[j], v = 0.0, acc = 0.0;
    for (std::size_t i = 0; i < a[j].size(); ++i) {
      const double arg = w[j][i] * t + phi[j][i];
      x += a[j][i] * std::sin(arg);
      v += a[j][i] * w[j][i] * std::cos(arg);
      acc -= a[j][i] * w[j][i] * w[j][i] * std::sin(arg);
    }
    const Eigen::Index e = static_cast<Eigen::Index>(j);
    q[e] = x;
    dq[e] = v;
    ddq[e] = acc;
  }
}

MotionFn at_rest(Eigen::VectorXd q) {
  return [q = std::move(q)](double, Eigen::VectorXd& q_out, Eigen::VectorXd& dq,
                            Eigen::VectorXd& ddq) {
    q_out = q;
    dq.setZero();
    ddq.setZero();
  };
}

std::vector<double> regular_times(Eigen::Index n, double h) {
  std::vector<double> t(static_cast<std::size_t>(n));
  for (Eigen::Index k = 0; k < n; ++k) t[static_cast<std::size_t>(k)] = static_cast<double>(k) * h;
  return t;
}

std::vector<double> jittered_times(double T, double h, double jitter, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(1.0 - jitter, 1.0 + jitter);
  std::vector<double> t = {0.0};
  while (t.back() < T) t.push_back(t.back() + h * u(rng));
  return t;
}

Log inverse_dynamics_log(const RobotModel& model, std::vector<double> t, const MotionFn& motion,
                         const TorqueFn& add_u) {
  const int n = model.dof();
  const Eigen::Index N = static_cast<Eigen::Index>(t.size());
  Log log;
  log.n_joints = n;
  log.t = std::move(t);
  log.q.resize(n, N);
  log.dq.resize(n, N);
  log.tau.resize(n, N);
  DynamicsWorkspace ws(model);
  Eigen::VectorXd q(n), dq(n), ddq(n), tau(n);
  for (Eigen::Index k = 0; k < N; ++k) {
    const double tk = log.t[static_cast<std::size_t>(k)];
    motion(tk, q, dq, ddq);
    compute_inverse_dynamics(model, ws, q, dq, ddq);
    tau = ws.tau;
    if (add_u) add_u(tk, q, dq, tau);
    log.q.col(k) = q;
    log.dq.col(k) = dq;
    log.tau.col(k) = tau;
  }
  update_time_steps(log);
  return log;
}

}  // namespace ident::test
