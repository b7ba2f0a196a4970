// What the friction does at low speed around velocity reversals, from the rigid-body residual
// without the observer's filter (docs/identification.md §10 "Real UR10e"):
//
//   u = tau_m - (M q'' + C q' + g),   q', q'' zero-phase differences of q (smoothed_velocity)
//
// Per joint, every reversal (q' changes sign and |q'| exceeds 0.1 rad/s within 0.4 s on both
// sides: motion through zero, not a start from rest) contributes its samples within 0.4 s of the
// zero crossing t0 (interpolated), with |q'| < 0.25 rad/s. f = u sgn(q') is the friction in the
// direction of motion. Printed, per joint (median f per bin, N·m, with the sample count):
//   - f against |q'|, before the crossing (decelerating into it: sliding since long) and after it
//     (accelerating out of it): one velocity law gives the same curve on both sides;
//   - after the crossing, f against the time since t0 and against the travel |q - q(t0)|, for the
//     reversals with |q''(t0)| below and above the joint's median: a delay between the torque and
//     the kinematics is a fixed time (the curves in time coincide), a pre-sliding (displacement)
//     effect a fixed travel (the curves in travel coincide), a velocity law a fixed |q'| (the
//     curves in |q'| coincide, both sides).
//   ident_low_speed_friction ROBOT COLUMNS WINDOW LOG...     (WINDOW: s, smoothed_velocity's span)

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/model/dynamics.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/velocity.hpp"

namespace {

struct Sample {
  double v;    // |q'|, rad/s
  double f;    // u sgn(q'), N·m
  double dt;   // s since the crossing (< 0 before it)
  double x;    // |q - q(t0)|, rad
  double a0;   // |q''| at the crossing, rad/s²
  bool after;  // after the crossing
};

/// Median of f per bin of key (edges e[0] < e[1] < ...), as "median(n)". The median, because a
/// few samples carry the current's transients (a braking stop, a junk row) of 100+ N·m.
template <class Key, class Pick>
std::string binned(const std::vector<Sample>& s, const std::vector<double>& e, Key key, Pick pick) {
  std::string out;
  for (std::size_t b = 0; b + 1 < e.size(); ++b) {
    std::vector<double> f;
    for (const Sample& x : s) {
      if (!pick(x)) continue;
      const double k = key(x);
      if (k >= e[b] && k < e[b + 1]) f.push_back(x.f);
    }
    if (f.empty()) {
      out += fmt::format(" {:>13}", "-");
      continue;
    }
    std::nth_element(f.begin(), f.begin() + static_cast<std::ptrdiff_t>(f.size() / 2), f.end());
    out += fmt::format(" {:7.3f}({:4d})", f[f.size() / 2], f.size());
  }
  return out;
}

std::string edges_text(const std::vector<double>& e, double scale) {
  std::string out;
  for (std::size_t b = 0; b + 1 < e.size(); ++b)
    out += fmt::format(" {:>13}", fmt::format("{:g}-{:g}", e[b] * scale, e[b + 1] * scale));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ident;
  if (argc < 5) {
    fmt::print(stderr, "usage: {} ROBOT COLUMNS WINDOW LOG...\n", argv[0]);
    return 2;
  }
  const RobotModel model = RobotModel::load(argv[1]);
  const ColumnMap map = load_column_map(argv[2]);
  const double window = std::stod(argv[3]);
  const int n = model.dof();
  LogOptions lo;
  lo.n_joints = n;
  lo.current_gain = model.current_gains();
  lo.allow_nan = true;
  lo.drop_invalid_rows = true;
  lo.columns = &map;
  lo.velocity_limit = Eigen::VectorXd::Constant(n, NAN);
  constexpr double kThrough = 0.1;  // rad/s reached on both sides: a reversal through motion
  constexpr double kSpan = 0.4;     // s on each side
  constexpr double kSlow = 0.25;    // rad/s: samples slower than this are kept
  std::vector<std::vector<Sample>> per_joint(static_cast<std::size_t>(n));
  DynamicsWorkspace ws(model);
  for (int a = 4; a < argc; ++a) {
    const Log log = read_log(argv[a], lo);
    const std::size_t N = log.n_samples();
    const Eigen::MatrixXd v = smoothed_velocity(log.t, log.q, window);
    const Eigen::MatrixXd acc = smoothed_velocity(log.t, v, window);
    Eigen::MatrixXd u(n, static_cast<Eigen::Index>(N));
    for (std::size_t k = 0; k < N; ++k) {
      const auto K = static_cast<Eigen::Index>(k);
      compute_inverse_dynamics(model, ws, log.q.col(K), v.col(K), acc.col(K));
      u.col(K) = log.tau.col(K) - ws.tau;
    }
    for (int j = 0; j < n; ++j) {
      for (std::size_t k = 1; k < N; ++k) {
        const double v0 = v(j, static_cast<Eigen::Index>(k - 1));
        const double v1 = v(j, static_cast<Eigen::Index>(k));
        if (!((v0 < 0.0 && v1 > 0.0) || (v0 > 0.0 && v1 < 0.0))) continue;
        const double w = v0 / (v0 - v1);  // crossing between k-1 and k
        const double t0 = log.t[k - 1] + w * (log.t[k] - log.t[k - 1]);
        const double q0 = log.q(j, static_cast<Eigen::Index>(k - 1)) +
                          w * (log.q(j, static_cast<Eigen::Index>(k)) -
                               log.q(j, static_cast<Eigen::Index>(k - 1)));
        const double a0 = std::abs(acc(j, static_cast<Eigen::Index>(k)));
        // Through motion on both sides within kSpan, with no other crossing in between.
        bool before_fast = false, after_fast = false, clean = true;
        std::size_t lo_k = k, hi_k = k;
        for (std::size_t m = k - 1; m + 1 > 0 && log.t[k - 1] - log.t[m] < kSpan; --m) {
          const double vm = v(j, static_cast<Eigen::Index>(m));
          if (vm * v0 <= 0.0) {
            clean = false;
            break;
          }
          lo_k = m;
          if (std::abs(vm) > kThrough) {
            before_fast = true;
            break;
          }
          if (m == 0) break;
        }
        for (std::size_t m = k; m < N && log.t[m] - log.t[k] < kSpan; ++m) {
          const double vm = v(j, static_cast<Eigen::Index>(m));
          if (vm * v1 <= 0.0) {
            clean = false;
            break;
          }
          hi_k = m;
          if (std::abs(vm) > kThrough) {
            after_fast = true;
            break;
          }
        }
        if (!clean || !before_fast || !after_fast) continue;
        for (std::size_t m = lo_k; m <= hi_k; ++m) {
          const auto M = static_cast<Eigen::Index>(m);
          const double vm = v(j, M);
          if (std::abs(vm) >= kSlow || !std::isfinite(u(j, M))) continue;
          per_joint[static_cast<std::size_t>(j)].push_back(
              {std::abs(vm), u(j, M) * (vm > 0 ? 1.0 : -1.0), log.t[m] - t0,
               std::abs(log.q(j, M) - q0), a0, m >= k});
        }
      }
    }
  }
  const std::vector<double> ve{0.0, 0.0075, 0.015, 0.03, 0.06, 0.12, 0.25};
  const std::vector<double> te{0.0, 0.01, 0.02, 0.04, 0.08, 0.16, 0.4};
  const std::vector<double> xe{0.0, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 1.0};
  for (int j = 0; j < n; ++j) {
    const auto& s = per_joint[static_cast<std::size_t>(j)];
    std::vector<double> a;
    for (const Sample& x : s)
      if (x.after && x.dt < 0.011) a.push_back(x.a0);
    std::sort(a.begin(), a.end());
    const double amed = a.empty() ? 0.0 : a[a.size() / 2];
    fmt::print("joint {}: {} samples, median |q''| at the crossing {:.3f} rad/s²\n", j + 1,
               s.size(), amed);
    fmt::print("  |dq| rad/s          {}\n", edges_text(ve, 1.0));
    fmt::print("  before              {}\n", binned(
                                                 s, ve, [](const Sample& x) { return x.v; },
                                                 [](const Sample& x) { return !x.after; }));
    fmt::print("  after               {}\n", binned(
                                                 s, ve, [](const Sample& x) { return x.v; },
                                                 [](const Sample& x) { return x.after; }));
    fmt::print("  after, low |q''|    {}\n",
               binned(
                   s, ve, [](const Sample& x) { return x.v; },
                   [&](const Sample& x) { return x.after && x.a0 < amed; }));
    fmt::print("  after, high |q''|   {}\n",
               binned(
                   s, ve, [](const Sample& x) { return x.v; },
                   [&](const Sample& x) { return x.after && x.a0 >= amed; }));
    fmt::print("  time since t0, ms   {}\n", edges_text(te, 1000.0));
    fmt::print("  after, low |q''|    {}\n",
               binned(
                   s, te, [](const Sample& x) { return x.dt; },
                   [&](const Sample& x) { return x.after && x.a0 < amed; }));
    fmt::print("  after, high |q''|   {}\n",
               binned(
                   s, te, [](const Sample& x) { return x.dt; },
                   [&](const Sample& x) { return x.after && x.a0 >= amed; }));
    fmt::print("  travel, mrad        {}\n", edges_text(xe, 1000.0));
    fmt::print("  after, low |q''|    {}\n",
               binned(
                   s, xe, [](const Sample& x) { return x.x; },
                   [&](const Sample& x) { return x.after && x.a0 < amed; }));
    fmt::print("  after, high |q''|   {}\n",
               binned(
                   s, xe, [](const Sample& x) { return x.x; },
                   [&](const Sample& x) { return x.after && x.a0 >= amed; }));
  }
  return 0;
}
