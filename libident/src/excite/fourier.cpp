// Fourier trajectories: the closed form of fourier.hpp and the free-coefficient parametrization.

#include "ident/excite/fourier.hpp"

#include <cmath>
#include <stdexcept>

#include "ident/core/error.hpp"

namespace ident::excite {

namespace {
constexpr double kTwoPi = 6.283185307179586;

void check_shape(const FourierTrajectory& traj) {
  if (traj.b.rows() != traj.a.rows() || traj.b.cols() != traj.a.cols())
    throw_size_mismatch("FourierTrajectory b", static_cast<std::size_t>(traj.a.size()),
                        static_cast<std::size_t>(traj.b.size()));
  if (traj.start.size() != traj.a.rows())
    throw_size_mismatch("FourierTrajectory start", static_cast<std::size_t>(traj.a.rows()),
                        static_cast<std::size_t>(traj.start.size()));
  if (traj.a.cols() < 2) throw std::invalid_argument("FourierTrajectory: at least 2 harmonics");
}
}  // namespace

Eigen::VectorXd FourierTrajectory::offset() const {
  const double w = kTwoPi * base_frequency;
  Eigen::VectorXd q0 = start;
  for (int l = 1; l <= harmonics(); ++l) q0 += b.col(l - 1) / (w * l);
  return q0;
}

int fourier_free_count(int harmonics) {
  if (harmonics < 2) throw std::invalid_argument("fourier_free_count: at least 2 harmonics");
  return 2 * harmonics - 2;
}

void fourier_from_free(const Eigen::VectorXd& x, FourierTrajectory& traj) {
  check_shape(traj);
  const int n = traj.dof(), N = traj.harmonics(), m = fourier_free_count(N);
  if (x.size() != n * m)
    throw_size_mismatch("fourier_from_free x", static_cast<std::size_t>(n * m),
                        static_cast<std::size_t>(x.size()));
  for (int j = 0; j < n; ++j) {
    const auto xj = x.segment(j * m, m);
    double sum_a = 0.0, sum_lb = 0.0;
    for (int l = 1; l < N; ++l) {
      traj.a(j, l - 1) = xj[l - 1];
      sum_a += xj[l - 1];
    }
    traj.a(j, N - 1) = -sum_a;
    for (int l = 2; l <= N; ++l) {
      traj.b(j, l - 1) = xj[N - 1 + (l - 2)];
      sum_lb += l * xj[N - 1 + (l - 2)];
    }
    traj.b(j, 0) = -sum_lb;
  }
}

Eigen::VectorXd fourier_free(const FourierTrajectory& traj) {
  check_shape(traj);
  const int n = traj.dof(), N = traj.harmonics(), m = fourier_free_count(N);
  Eigen::VectorXd x(n * m);
  for (int j = 0; j < n; ++j) {
    for (int l = 1; l < N; ++l) x[j * m + l - 1] = traj.a(j, l - 1);
    for (int l = 2; l <= N; ++l) x[j * m + N - 1 + (l - 2)] = traj.b(j, l - 1);
  }
  return x;
}

void evaluate(const FourierTrajectory& traj, double t, Eigen::Ref<Eigen::VectorXd> q,
              Eigen::Ref<Eigen::VectorXd> dq, Eigen::Ref<Eigen::VectorXd> ddq) {
  const int n = traj.dof();
  if (q.size() != n || dq.size() != n || ddq.size() != n)
    throw_size_mismatch("evaluate q/dq/ddq", static_cast<std::size_t>(n),
                        static_cast<std::size_t>(q.size()));
  const double w = kTwoPi * traj.base_frequency;
  q = traj.start;
  dq.setZero();
  ddq.setZero();
  for (int l = 1; l <= traj.harmonics(); ++l) {
    const double wl = w * l, s = std::sin(wl * t), c = std::cos(wl * t);
    for (int j = 0; j < n; ++j) {
      const double a = traj.a(j, l - 1), b = traj.b(j, l - 1);
      q[j] += (a * s + b * (1.0 - c)) / wl;
      dq[j] += a * c + b * s;
      ddq[j] += wl * (-a * s + b * c);
    }
  }
}

FourierBasis fourier_basis(double base_frequency, int harmonics, const Eigen::VectorXd& times) {
  const int N = harmonics, m = fourier_free_count(N);
  const double w = kTwoPi * base_frequency;
  const Eigen::Index K = times.size();
  FourierBasis B{Eigen::MatrixXd(K, m), Eigen::MatrixXd(K, m), Eigen::MatrixXd(K, m)};
  for (Eigen::Index k = 0; k < K; ++k) {
    const double t = times[k];
    auto qa = [&](int l) { return std::sin(w * l * t) / (w * l); };
    auto da = [&](int l) { return std::cos(w * l * t); };
    auto aa = [&](int l) { return -w * l * std::sin(w * l * t); };
    auto qb = [&](int l) { return (1.0 - std::cos(w * l * t)) / (w * l); };
    auto db = [&](int l) { return std::sin(w * l * t); };
    auto ab = [&](int l) { return w * l * std::cos(w * l * t); };
    for (int l = 1; l < N; ++l) {  // a_l (+1), a_N (-1)
      B.Q(k, l - 1) = qa(l) - qa(N);
      B.D(k, l - 1) = da(l) - da(N);
      B.A(k, l - 1) = aa(l) - aa(N);
    }
    for (int l = 2; l <= N; ++l) {  // b_l (+1), b_1 (-l)
      const int i = N - 1 + (l - 2);
      B.Q(k, i) = qb(l) - l * qb(1);
      B.D(k, i) = db(l) - l * db(1);
      B.A(k, i) = ab(l) - l * ab(1);
    }
  }
  return B;
}

}  // namespace ident::excite
