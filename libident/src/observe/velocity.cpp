// Velocity estimates from a log's positions (header: the formulas).

#include "ident/observe/velocity.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <fmt/format.h>
#include <limits>

namespace ident {

std::size_t smoothing_half_width(const std::vector<double>& t, double window) {
  const std::size_t N = t.size();
  std::vector<double> steps(N - 1);
  for (std::size_t k = 0; k + 1 < N; ++k) steps[k] = t[k + 1] - t[k];
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2),
                   steps.end());
  const double h = steps[steps.size() / 2];
  return std::max<std::size_t>(1, static_cast<std::size_t>(std::floor(window / (2.0 * h) + 1e-9)));
}

void smoothed_velocity_columns(const std::vector<double>& t, const Eigen::MatrixXd& q,
                               std::size_t w, Eigen::Index k0, Eigen::Index nb,
                               Eigen::MatrixXd& v) {
  const std::size_t N = t.size();
  v.resize(q.rows(), nb);
  for (std::size_t k = static_cast<std::size_t>(k0); k < static_cast<std::size_t>(k0 + nb); ++k) {
    const std::size_t a = k >= w ? k - w : 0, b = std::min(N - 1, k + w);
    const auto K = static_cast<Eigen::Index>(k);
    auto out = v.col(K - k0);
    if (a == k || b == k) {  // an end: one-sided
      out = (q.col(static_cast<Eigen::Index>(b)) - q.col(static_cast<Eigen::Index>(a))) /
            (t[b] - t[a]);
      continue;
    }
    // The two one-sided slopes weighted by the other side's span: exact for a parabola on any
    // grid, (q_b - q_a) / (t_b - t_a) on a uniform one.
    const double ha = t[k] - t[a], hb = t[b] - t[k];
    out = ((q.col(static_cast<Eigen::Index>(b)) - q.col(K)) * (ha / hb) +
           (q.col(K) - q.col(static_cast<Eigen::Index>(a))) * (hb / ha)) /
          (ha + hb);
  }
}

// Zero-phase difference of q over k-w..k+w (header), w = max(1, floor(window / 2h)) with h the
// median step.
Eigen::MatrixXd smoothed_velocity(const std::vector<double>& t, const Eigen::MatrixXd& q,
                                  double window) {
  Eigen::MatrixXd v;
  smoothed_velocity_columns(t, q, smoothing_half_width(t, window), 0,
                            static_cast<Eigen::Index>(t.size()), v);
  return v;
}

Eigen::VectorXd velocity_resolution(const Log& log, double window) {
  const std::size_t N = log.n_samples();
  Eigen::VectorXd floor = Eigen::VectorXd::Zero(log.n_joints);
  if (N < 3) return floor;
  std::vector<double> steps(N - 1);
  for (std::size_t k = 0; k + 1 < N; ++k) steps[k] = log.t[k + 1] - log.t[k];
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2),
                   steps.end());
  const double h = steps[steps.size() / 2];
  const double span = 2.0 * std::max(1.0, std::floor(window / (2.0 * h) + 1e-9)) * h;
  for (Eigen::Index j = 0; j < log.q.rows(); ++j) {
    double step = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k + 1 < N; ++k) {
      const double d = std::abs(log.q(j, static_cast<Eigen::Index>(k + 1)) -
                                log.q(j, static_cast<Eigen::Index>(k)));
      if (d > 1e-12) step = std::min(step, d);
    }
    if (std::isfinite(step)) floor[j] = 1.5 * step / span;
  }
  return floor;
}

Log velocity_log(const Log& log, double window) {
  Log vel;
  vel.n_joints = log.n_joints;
  vel.t = log.t;
  vel.has_dq_des = log.has_dq_des;
  vel.dq_des = log.dq_des;
  vel.dq = smoothed_velocity(log.t, log.q, window);
  return vel;
}

Eigen::MatrixXd lag_corrected_velocity(const Log& log, std::string* note) {
  const Eigen::MatrixXd dq_cd = differentiate(log.t, log.q);
  // The logged velocity's lag, measured on the log itself: dq_cd(t) ~ dq(t + lag), so
  // dq_cd - dq ~ lag * q'' (first order); lag per joint by least squares, then dq + lag * q''.
  Eigen::MatrixXd v = log.dq;
  const Eigen::MatrixXd ddq = differentiate(log.t, log.dq);
  std::string lags;
  for (Eigen::Index j = 0; j < ddq.rows(); ++j) {
    const double den = ddq.row(j).squaredNorm();
    const double lag =
        den > 0.0 ? std::clamp((dq_cd.row(j) - log.dq.row(j)).dot(ddq.row(j)) / den, 0.0, 0.1)
                  : 0.0;
    v.row(j) += lag * ddq.row(j);
    lags += fmt::format("{}{:.3g}", j == 0 ? "" : " ", 1e3 * lag);
  }
  if (note)
    *note = fmt::format(
        "logged velocity lags the positions by {} ms (per joint); the observer uses it advanced by "
        "that",
        lags);
  return v;
}

}  // namespace ident
