// Excitation trajectory: Fourier part + rest-to-motion section, sampling and the two outputs.

#include "ident/excite/excitation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace ident::excite {

namespace {
constexpr double kPeakVelocity = 1.875;                  // max s'(tau)
constexpr double kPeakAcceleration = 5.773502691896258;  // max |s''(tau)| = 10 sqrt(3) / 3
constexpr double kMaxMove = 1.2;                         // s, longest move at the full plan

void min_jerk(double tau, double& s, double& ds, double& dds) {
  const double t2 = tau * tau, t3 = t2 * tau;
  s = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
  ds = 30.0 * t2 * (1.0 - 2.0 * tau + t2);
  dds = 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2);
}
}  // namespace

void Excitation::evaluate(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> dq,
                          Eigen::Ref<Eigen::VectorXd> ddq) const {
  t = std::clamp(t, 0.0, duration);
  if (t < fourier_duration() || moves.empty()) {
    excite::evaluate(fourier, std::min(t, fourier_duration()), q, dq, ddq);
    if (t >= fourier_duration()) {  // exactly at rest at the start pose
      q = fourier.start;
      dq.setZero();
      ddq.setZero();
    }
    return;
  }
  // The last move that started at or before t.
  auto it = std::upper_bound(moves.begin(), moves.end(), t,
                             [](double v, const RestToMotionMove& m) { return v < m.t0; });
  if (it == moves.begin()) {
    q = fourier.start;
    dq.setZero();
    ddq.setZero();
    return;
  }
  const RestToMotionMove& m = *(it - 1);
  const double tau = std::min((t - m.t0) / m.duration, 1.0);
  double s = 0, ds = 0, dds = 0;
  min_jerk(tau, s, ds, dds);
  if (tau >= 1.0) ds = dds = 0.0;
  q = m.from + s * m.displacement;
  dq = (ds / m.duration) * m.displacement;
  ddq = (dds / (m.duration * m.duration)) * m.displacement;
}

TrajectorySamples sample(const Excitation& traj, double rate) {
  const double dt = 1.0 / rate;
  const auto whole = static_cast<Eigen::Index>(std::floor(traj.duration * rate + 1e-9));
  const bool extra = traj.duration - static_cast<double>(whole) * dt > 1e-9;
  const Eigen::Index K = whole + 1 + (extra ? 1 : 0);
  const int n = traj.dof();
  TrajectorySamples s{Eigen::VectorXd(K), Eigen::MatrixXd(n, K), Eigen::MatrixXd(n, K),
                      Eigen::MatrixXd(n, K)};
  for (Eigen::Index k = 0; k < K; ++k) {
    s.t[k] = (extra && k == K - 1) ? traj.duration : static_cast<double>(k) * dt;
    traj.evaluate(s.t[k], s.q.col(k), s.dq.col(k), s.ddq.col(k));
  }
  return s;
}

std::vector<RestToMotionMove> plan_rest_to_motion(
    const Eigen::VectorXd& start, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
    const Eigen::VectorXd& velocity_limit, const Eigen::VectorXd& acceleration_limit,
    double t_begin, double rest, int pairs, double scale, double* end) {
  const Eigen::Index n = start.size();
  const double accel_cycle[3] = {1.0, 0.55, 0.3};
  std::vector<RestToMotionMove> moves;
  double t = t_begin + rest;
  for (int i = 0; i < pairs; ++i) {
    const double dir = (i % 2 == 0) ? 1.0 : -1.0;
    const double f_v = pairs > 1 ? 0.2 + 0.75 * i / (pairs - 1) : 0.6;
    const double f_a = accel_cycle[i % 3];
    Eigen::VectorXd d(n);
    double T = 0.3;
    for (Eigen::Index j = 0; j < n; ++j) {
      // A slow acceleration to a high speed takes long (T = 3.08 v / a): raise it so that no
      // move takes more than kMaxMove s, within the acceleration limit.
      const double v = f_v * velocity_limit[j];
      const double a = std::min(
          0.999 * acceleration_limit[j],
          std::max(f_a * acceleration_limit[j], kPeakAcceleration / kPeakVelocity * v / kMaxMove));
      const double room = 0.95 * std::max(0.0, dir > 0 ? upper[j] - start[j] : start[j] - lower[j]);
      const double dj =
          scale * std::min(kPeakAcceleration / (kPeakVelocity * kPeakVelocity) * v * v / a, room);
      d[j] = dir * dj;
      if (dj > 0.0)
        T = std::max({T, kPeakVelocity * dj / v, std::sqrt(kPeakAcceleration * dj / a)});
    }
    moves.push_back({t, T, start, d});
    t += T + rest;
    moves.push_back({t, T, start + d, -d});
    t += T + rest;
  }
  if (end) *end = t;
  return moves;
}

std::string format_trajectory_csv(const TrajectorySamples& s) {
  const Eigen::Index n = s.q.rows();
  std::string out = "t";
  for (const char* name : {"q", "dq", "ddq"})
    for (Eigen::Index j = 1; j <= n; ++j) out += fmt::format(",{}{}", name, j);
  out += '\n';
  out.reserve(out.size() + static_cast<std::size_t>(s.size()) * static_cast<std::size_t>(n) * 45);
  fmt::memory_buffer buf;
  for (Eigen::Index k = 0; k < s.size(); ++k) {
    fmt::format_to(std::back_inserter(buf), "{:.6f}", s.t[k]);
    for (const Eigen::MatrixXd* m : {&s.q, &s.dq, &s.ddq})
      for (Eigen::Index j = 0; j < n; ++j)
        fmt::format_to(std::back_inserter(buf), ",{:.9g}", (*m)(j, k));
    buf.push_back('\n');
  }
  out.append(buf.data(), buf.size());
  return out;
}

namespace {
std::string yaml_list(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += fmt::format("{}{:.12g}", i ? ", " : "", v[i]);
  return s + "]";
}
}  // namespace

std::string format_trajectory_yaml(const Excitation& traj, const std::string& extra) {
  std::string y = "format: ident-excite/1\n";
  y += "# q_j(t) = q0_j + sum_l [a_jl/(w l) sin(w l t) - b_jl/(w l) cos(w l t)], w = 2 pi f, on\n"
       "# [0, periods/f); then the rest-to-motion moves q = from + d s((t - t0)/T),\n"
       "# s = 10 tau^3 - 15 tau^4 + 6 tau^5 (docs/excite.md).\n";
  y += fmt::format("duration: {:.12g}\n", traj.duration);
  y += fmt::format("base_frequency: {:.12g}\n", traj.fourier.base_frequency);
  y += fmt::format("periods: {}\n", traj.periods);
  y += fmt::format("harmonics: {}\n", traj.fourier.harmonics());
  y += fmt::format("start: {}\n", yaml_list(traj.fourier.start));
  y += fmt::format("q0: {}\n", yaml_list(traj.fourier.offset()));
  y += "joints:\n";
  for (int j = 0; j < traj.dof(); ++j) {
    y += fmt::format("  - a: {}\n", yaml_list(traj.fourier.a.row(j).transpose()));
    y += fmt::format("    b: {}\n", yaml_list(traj.fourier.b.row(j).transpose()));
  }
  y += traj.moves.empty() ? "moves: []\n" : "moves:\n";
  for (const RestToMotionMove& m : traj.moves)
    y += fmt::format("  - {{t0: {:.12g}, duration: {:.12g}, from: {}, displacement: {}}}\n", m.t0,
                     m.duration, yaml_list(m.from), yaml_list(m.displacement));
  return y + extra;
}

}  // namespace ident::excite
