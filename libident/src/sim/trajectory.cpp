#include "ident/sim/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

namespace ident::sim {
namespace {

// Quintic smoothstep s(x) = 10x³ - 15x⁴ + 6x⁵ on [0, 1] with its first two derivatives in x.
void smoothstep(double x, double& s, double& ds, double& dds) {
  x = std::clamp(x, 0.0, 1.0);
  const double x2 = x * x, x3 = x2 * x;
  s = x3 * (10.0 - 15.0 * x + 6.0 * x2);
  ds = 30.0 * x2 * (1.0 - x) * (1.0 - x);
  dds = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x);
}
// Integral of s from 0 to x: 2.5x⁴ - 3x⁵ + x⁶.
double smoothstep_integral(double x) {
  x = std::clamp(x, 0.0, 1.0);
  const double x4 = x * x * x * x;
  return x4 * (2.5 - 3.0 * x + x * x);
}

}  // namespace

Trajectory::Trajectory(const Eigen::VectorXd& q_start) : q_end_(q_start) {}

void Trajectory::hold(double duration) {
  segments_.push_back({Kind::kHold, t_end_, duration, q_end_, q_end_, {}, {}, 0.0, 0.0});
  t_end_ += duration;
  segments_.back().q_after = q_end_;
}

void Trajectory::move_to(const Eigen::VectorXd& q_goal, double duration) {
  segments_.push_back({Kind::kQuintic, t_end_, duration, q_end_, q_goal, {}, {}, 0.0, 0.0});
  t_end_ += duration;
  q_end_ = q_goal;
  segments_.back().q_after = q_end_;
}

void Trajectory::cruise(const Eigen::VectorXd& velocity, double duration, double ramp) {
  ramp = std::min(ramp, 0.5 * duration);
  segments_.push_back({Kind::kCruise, t_end_, duration, q_end_, velocity, {}, {}, 0.0, ramp});
  t_end_ += duration;
  q_end_ = q_end_ + velocity * (duration - ramp);
  segments_.back().q_after = q_end_;
}

void Trajectory::fourier(const Eigen::MatrixXd& amplitude, const Eigen::MatrixXd& phase,
                         double base_frequency_hz, double duration, double ramp) {
  segments_.push_back({Kind::kFourier, t_end_, duration, q_end_, q_end_, amplitude, phase,
                       2.0 * M_PI * base_frequency_hz, std::min(ramp, 0.5 * duration)});
  t_end_ += duration;
  segments_.back().q_after = q_end_;
}

void Trajectory::sampled(const Eigen::VectorXd& t, const Eigen::MatrixXd& q,
                         const Eigen::MatrixXd& dq, const Eigen::MatrixXd& ddq) {
  const Eigen::Index k = t.size();
  if (k < 2 || q.cols() != k || dq.cols() != k || ddq.cols() != k || q.rows() != dof() ||
      dq.rows() != dof() || ddq.rows() != dof())
    throw std::invalid_argument("Trajectory::sampled: expected n×K tables with K >= 2");
  Segment s{Kind::kSampled, t_end_, t[k - 1] - t[0], q.col(0), q.col(0), {}, {}, 0.0, 0.0};
  s.st = t.array() - t[0];
  s.sq = q;
  s.sdq = dq;
  s.sddq = ddq;
  s.q_after = q.col(k - 1);
  segments_.push_back(std::move(s));
  t_end_ += t[k - 1] - t[0];
  q_end_ = q.col(k - 1);
}

void Trajectory::truncate(double t_max) {
  std::optional<Segment> first_dropped;
  while (segments_.size() > 1 && segments_.back().t0 + segments_.back().length > t_max + 1e-9) {
    first_dropped = std::move(segments_.back());
    segments_.pop_back();
  }
  if (segments_.empty()) return;
  // A rest can be cut anywhere: the first dropped segment, when it is one, fills up to t_max.
  if (first_dropped && first_dropped->kind == Kind::kHold && first_dropped->t0 < t_max) {
    first_dropped->length = t_max - first_dropped->t0;
    segments_.push_back(std::move(*first_dropped));
  }
  t_end_ = segments_.back().t0 + segments_.back().length;
  q_end_ = segments_.back().q_after;
}

void Trajectory::eval_sampled(const Segment& s, double tau, Eigen::VectorXd& q, Eigen::VectorXd& dq,
                              Eigen::VectorXd& ddq) const {
  // Interval [st_i, st_i+1] holding tau; quintic Hermite p(x) = sum c_m x^m, x in [0, 1], with
  // p, p', p'' of both ends matched (p' = h dq, p'' = h^2 ddq for the interval's length h).
  const Eigen::Index last = s.st.size() - 1;
  const double* begin = s.st.data();
  Eigen::Index i = std::upper_bound(begin, begin + last + 1, tau) - begin - 1;
  i = std::clamp<Eigen::Index>(i, 0, last - 1);
  const double h = s.st[i + 1] - s.st[i];
  const double x = std::clamp((tau - s.st[i]) / h, 0.0, 1.0);
  for (int j = 0; j < dof(); ++j) {
    const double p0 = s.sq(j, i), p1 = s.sq(j, i + 1);
    const double v0 = h * s.sdq(j, i), v1 = h * s.sdq(j, i + 1);
    const double a0 = h * h * s.sddq(j, i), a1 = h * h * s.sddq(j, i + 1);
    const double d = p1 - p0;
    const double c2 = 0.5 * a0;
    const double c3 = 10.0 * d - 6.0 * v0 - 4.0 * v1 - 1.5 * a0 + 0.5 * a1;
    const double c4 = -15.0 * d + 8.0 * v0 + 7.0 * v1 + 1.5 * a0 - a1;
    const double c5 = 6.0 * d - 3.0 * v0 - 3.0 * v1 - 0.5 * a0 + 0.5 * a1;
    q[j] = p0 + x * (v0 + x * (c2 + x * (c3 + x * (c4 + x * c5))));
    dq[j] = (v0 + x * (2.0 * c2 + x * (3.0 * c3 + x * (4.0 * c4 + x * 5.0 * c5)))) / h;
    ddq[j] = (2.0 * c2 + x * (6.0 * c3 + x * (12.0 * c4 + x * 20.0 * c5))) / (h * h);
  }
}

std::vector<std::pair<double, double>> Trajectory::holds() const {
  std::vector<std::pair<double, double>> out;
  for (const auto& s : segments_) {
    if (s.kind == Kind::kHold) out.emplace_back(s.t0, s.t0 + s.length);
  }
  return out;
}

void Trajectory::eval(double t, Eigen::VectorXd& q, Eigen::VectorXd& dq,
                      Eigen::VectorXd& ddq) const {
  const int n = dof();
  q.resize(n);
  dq.resize(n);
  ddq.resize(n);
  if (segments_.empty()) {
    q = q_end_;
    dq.setZero();
    ddq.setZero();
    return;
  }
  t = std::clamp(t, 0.0, t_end_);
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                             [](double x, const Segment& s) { return x < s.t0; });
  const Segment& s = *(it == segments_.begin() ? it : std::prev(it));
  const double tau = std::clamp(t - s.t0, 0.0, s.length);
  switch (s.kind) {
    case Kind::kHold:
      q = s.q0;
      dq.setZero();
      ddq.setZero();
      return;
    case Kind::kQuintic: {
      double a, da, dda;
      smoothstep(tau / s.length, a, da, dda);
      const Eigen::VectorXd d = s.q1 - s.q0;
      q = s.q0 + a * d;
      dq = (da / s.length) * d;
      ddq = (dda / (s.length * s.length)) * d;
      return;
    }
    case Kind::kCruise: {
      // velocity profile v(tau) = V * shape(tau): ramp up over [0, r], flat, ramp down over [T - r,
      // T].
      const double r = s.ramp, T = s.length;
      double shape = 1.0, dshape = 0.0, disp = 0.0;  // disp = integral of shape over [0, tau]
      if (tau < r) {
        double a, da, dda;
        smoothstep(tau / r, a, da, dda);
        shape = a;
        dshape = da / r;
        disp = r * smoothstep_integral(tau / r);
      } else if (tau <= T - r) {
        disp = 0.5 * r + (tau - r);
      } else {
        const double x = (T - tau) / r;  // mirror of the ramp-up
        double a, da, dda;
        smoothstep(x, a, da, dda);
        shape = a;
        dshape = -da / r;
        disp = (T - r) - r * smoothstep_integral(x);  // total (T - r) minus the mirrored remainder
      }
      q = s.q0 + disp * s.q1;
      dq = shape * s.q1;
      ddq = dshape * s.q1;
      return;
    }
    case Kind::kSampled:
      eval_sampled(s, tau, q, dq, ddq);
      return;
    case Kind::kFourier: {
      double w, dw, ddw;
      const double r = s.ramp, T = s.length;
      if (tau < r) {
        smoothstep(tau / r, w, dw, ddw);
        dw /= r;
        ddw /= r * r;
      } else if (tau > T - r) {
        smoothstep((T - tau) / r, w, dw, ddw);
        dw = -dw / r;
        ddw /= r * r;
      } else {
        w = 1.0;
        dw = ddw = 0.0;
      }
      for (int j = 0; j < n; ++j) {
        double f = 0.0, df = 0.0, ddf = 0.0;
        for (Eigen::Index l = 0; l < s.amplitude.cols(); ++l) {
          const double wl = s.omega * static_cast<double>(l + 1);
          const double a = s.amplitude(j, l), ph = s.phase(j, l);
          f += a * (std::sin(wl * tau + ph) - std::sin(ph));
          df += a * wl * std::cos(wl * tau + ph);
          ddf -= a * wl * wl * std::sin(wl * tau + ph);
        }
        q[j] = s.q0[j] + w * f;
        dq[j] = dw * f + w * df;
        ddq[j] = ddw * f + 2.0 * dw * df + w * ddf;
      }
      return;
    }
  }
}

JointRange safe_ranges(const RobotModel& model) {
  const int n = model.dof();
  JointRange r{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Constant(n, 2.5),
               Eigen::VectorXd::Constant(n, 2.0)};
  for (int j = 0; j < n; ++j) {
    const BodyInfo& b = model.bodies()[static_cast<std::size_t>(j)];
    if (b.lower && b.upper) {
      r.center[j] = 0.5 * (*b.lower + *b.upper);
      r.half_width[j] = std::min(2.5, 0.4 * (*b.upper - *b.lower));
    }
    if (b.velocity_limit) r.velocity_limit[j] = *b.velocity_limit;
  }
  return r;
}

namespace {

double uniform(std::mt19937_64& rng, double lo, double hi) {
  // Deterministic across standard libraries: 53 random bits -> [0, 1).
  const double u = static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
  return lo + (hi - lo) * u;
}

Eigen::VectorXd random_pose(const JointRange& r, std::mt19937_64& rng, double fraction) {
  Eigen::VectorXd q(r.center.size());
  for (Eigen::Index j = 0; j < q.size(); ++j)
    q[j] = r.center[j] + fraction * r.half_width[j] * uniform(rng, -1.0, 1.0);
  return q;
}

// Quintic move with peak speed about v_peak on the joint that travels farthest.
void ptp(Trajectory& tr, const Eigen::VectorXd& goal, double v_peak) {
  const double d = (goal - tr.end_pose()).cwiseAbs().maxCoeff();
  tr.move_to(goal, std::max(0.4, 1.875 * d / v_peak));
}

void velocity_ladder(Trajectory& tr, const JointRange& r, std::mt19937_64& rng) {
  const int n = tr.dof();
  for (const double level : {0.01, 0.03, 0.1, 0.3, 0.7, 1.2, 2.0}) {
    for (const double dir : {1.0, -1.0}) {
      Eigen::VectorXd v(n);
      double duration = 0.0;
      const double ramp = std::max(0.15, level / 5.0);
      for (int j = 0; j < n; ++j) {
        const double sign = ((j % 2) ? -dir : dir);
        v[j] = sign * std::min(level, 0.9 * r.velocity_limit[j]);
      }
      // Travel min(0.45 rad, 3 s at this speed) on each joint.
      const double travel = std::min(0.45, level * 3.0);
      duration = travel / level + ramp;
      tr.cruise(v, duration, ramp);
      tr.hold(uniform(rng, 0.3, 0.6));
    }
  }
}

void fourier_block(Trajectory& tr, const JointRange& r, std::mt19937_64& rng, double duration) {
  const int n = tr.dof();
  const int harmonics = 5;
  const double f0 = 0.1;  // Hz: period 10 s
  Eigen::MatrixXd a(n, harmonics), ph(n, harmonics);
  for (int j = 0; j < n; ++j) {
    double vel_bound = 0.0, pos_bound = 0.0;
    for (int l = 0; l < harmonics; ++l) {
      a(j, l) = uniform(rng, 0.3, 1.0) / (l + 1);
      ph(j, l) = uniform(rng, -M_PI, M_PI);
      vel_bound += a(j, l) * 2.0 * M_PI * f0 * (l + 1);
      pos_bound += 2.0 * a(j, l);  // |sin(.) - sin(ph)| <= 2
    }
    const double v_max = std::min(1.8, 0.85 * r.velocity_limit[j]);
    const double q_room = r.half_width[j] - std::abs(tr.end_pose()[j] - r.center[j]);
    const double scale = std::min(v_max / vel_bound, std::max(0.05, q_room) / pos_bound);
    a.row(j) *= scale;
  }
  tr.fourier(a, ph, f0, duration, 1.0);
}

}  // namespace

Trajectory make_trajectory(const RobotModel& model, Excitation kind, double duration,
                           std::mt19937_64& rng, bool whole_patterns) {
  const JointRange r = safe_ranges(model);
  Trajectory tr(r.center);
  tr.hold(1.0);
  switch (kind) {
    case Excitation::kFriction: {
      // A cycle: ladder, Fourier, point-to-point moves with rests. Repeat until long enough.
      while (tr.duration() < duration) {
        ptp(tr, random_pose(r, rng, 0.3), 0.8);
        tr.hold(0.5);
        velocity_ladder(tr, r, rng);
        fourier_block(tr, r, rng, 20.0);
        tr.hold(0.5);
        for (int k = 0; k < 6 && tr.duration() < duration; ++k) {
          ptp(tr, random_pose(r, rng, 0.6), uniform(rng, 0.2, 1.5));
          tr.hold(uniform(rng, 0.4, 1.2));
        }
      }
      break;
    }
    case Excitation::kPayload: {
      while (tr.duration() < duration) {
        ptp(tr, random_pose(r, rng, 0.8), 0.4);
        tr.hold(2.0);
      }
      break;
    }
    case Excitation::kCollision: {
      while (tr.duration() < duration) {
        ptp(tr, random_pose(r, rng, 0.5), uniform(rng, 0.3, 1.0));
        tr.hold(uniform(rng, 0.5, 1.5));
      }
      break;
    }
    case Excitation::kFourier: {
      // Whole patterns: at least 10 s of Fourier motion (the length of earlier versions); else
      // the duration less the 1 s rest before and the 0.5 s after (at least the 2 s of ramps).
      fourier_block(
          tr, r, rng,
          whole_patterns ? std::max(duration - 1.0, 10.0) : std::max(duration - 1.5, 2.0));
      break;
    }
  }
  const double kFinalRest = 0.5;
  if (!whole_patterns) tr.truncate(duration - kFinalRest);
  tr.hold(kFinalRest);
  return tr;
}

}  // namespace ident::sim
