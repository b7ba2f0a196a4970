// Trust checks of a friction model (the rules and their reasons: ident/fit/trust.hpp and
// docs/identification.md "Trust").

#include "ident/fit/trust.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ident/core/parallel.hpp"

namespace ident {
namespace {

constexpr int kGrid = 400;  // points of the slip law on a speed range

// |tau_f| in slip at speed v > 0 in direction dir (+1 / -1) of the law of `p`.
double slip_magnitude(FrictionModelType type, const JointFrictionParameters& p, double dir,
                      double v) {
  return dir * friction_torque(type, p, false, Region::kSlip, dir * v, 0.0);
}

// The largest fall of the law over [a, b]: max over v1 < v2 of m(v1) - m(v2), with where it
// happens and the largest |m| on the range.
struct Fall {
  double drop = 0.0, from = 0.0, to = 0.0, largest = 0.0;
};

Fall largest_fall(FrictionModelType type, const JointFrictionParameters& p, double dir, double a,
                  double b) {
  Fall f;
  double peak = -HUGE_VAL, peak_at = a;
  for (int k = 0; k <= kGrid; ++k) {
    const double v = a + (b - a) * k / kGrid;
    const double m = slip_magnitude(type, p, dir, v);
    f.largest = std::max(f.largest, std::abs(m));
    if (m > peak) {
      peak = m;
      peak_at = v;
    }
    if (peak - m > f.drop) {
      f.drop = peak - m;
      f.from = peak_at;
      f.to = v;
    }
  }
  return f;
}

bool finite_side(const FrictionSide& s) {
  return std::isfinite(s.coulomb) && std::isfinite(s.viscous[0]) && std::isfinite(s.viscous[1]) &&
         std::isfinite(s.viscous[2]);
}

double or_zero(double v) { return std::isfinite(v) ? v : 0.0; }

void check_static(const FrictionSide& s, const FrictionSide* se, std::size_t events,
                  const std::string& prefix, const TrustOptions& o, JointTrust& out) {
  if (!std::isfinite(s.static_friction)) return;
  // The tolerance is k sigma of the difference; with fewer events than needed the static
  // sigma (standard deviation / sqrt(events)) is itself unknown, and the comparison is strict.
  const bool enough = events >= o.min_breakaway_events;
  const double sigma = se == nullptr || !enough
                           ? 0.0
                           : std::hypot(or_zero(se->static_friction), or_zero(se->coulomb));
  if (std::isfinite(s.coulomb) && s.static_friction < s.coulomb - o.static_sigma * sigma) {
    out.flags.push_back(
        {TrustCheck::kStaticBelowCoulomb, prefix + "static",
         fmt::format("static {:.4g} N·m below coulomb {:.4g} N·m{}: breakaway needs at least "
                     "the slip friction; not measured where the joint broke away",
                     s.static_friction, s.coulomb,
                     sigma > 0.0 ? fmt::format(" (by {:.2g} sigma)",
                                               (s.coulomb - s.static_friction) / sigma)
                                 : "")});
  }
  if (events < o.min_breakaway_events) {
    out.flags.push_back(
        {TrustCheck::kFewBreakawayEvents, prefix + "static",
         fmt::format("{} breakaway event{} behind static, {} needed for a 1-sigma of about 10 % "
                     "(event-to-event scatter ~0.3 tau_s): record more starts from rest",
                     events, events == 1 ? "" : "s", o.min_breakaway_events)});
  }
}

// "" for the odd model (the same law both ways), else the direction.
std::string dir_text(FrictionModelType type, double dir) {
  if (type == FrictionModelType::kOdd) return "";
  return dir > 0 ? " (dq > 0)" : " (dq < 0)";
}

void check_slip(FrictionModelType type, const JointFrictionParameters& p, double dir, double eps,
                double seen, double limit, const std::string& prefix, const TrustOptions& o,
                JointTrust& out) {
  if (!(seen > eps)) return;
  const Fall in = largest_fall(type, p, dir, eps, seen);
  if (in.drop > o.monotonic_tolerance * in.largest) {
    out.flags.push_back(
        {TrustCheck::kSlipNotMonotonic, prefix + "b1..b3",
         fmt::format("slip law{} falls by {:.3g} N·m from {:.3g} to {:.3g} rad/s, inside the "
                     "speeds of the data ({:.3g}..{:.3g} rad/s)",
                     dir_text(type, dir), in.drop, in.from, in.to, eps, seen)});
    return;  // the extrapolation of a law that already fails inside its data says nothing more
  }
  if (!(limit > 1.05 * seen)) return;
  const Fall out_fall = largest_fall(type, p, dir, seen, limit);
  const double h = 1e-3 * seen;
  const double m_seen = slip_magnitude(type, p, dir, seen);
  const double slope = (m_seen - slip_magnitude(type, p, dir, seen - h)) / h;
  const double tangent = m_seen + std::max(0.0, slope) * (limit - seen);
  const double m_limit = slip_magnitude(type, p, dir, limit);
  if (out_fall.drop > o.monotonic_tolerance * out_fall.largest) {
    out.flags.push_back(
        {TrustCheck::kBeyondData, prefix + "b1..b3",
         fmt::format("slip law{} bends over beyond the data: falls by {:.3g} N·m from {:.3g} "
                     "to {:.3g} rad/s (data up to {:.3g} rad/s, velocity limit {:.3g} rad/s)",
                     dir_text(type, dir), out_fall.drop, out_fall.from, out_fall.to, seen, limit)});
  } else if (m_limit > o.extrapolation_ratio * tangent) {
    out.flags.push_back(
        {TrustCheck::kBeyondData, prefix + "b1..b3",
         fmt::format("slip law{} grows beyond the data: {:.3g} N·m at the velocity limit "
                     "{:.3g} rad/s against {:.3g} N·m continued along its slope from the fastest "
                     "data ({:.3g} rad/s): the dq^3 / dq|dq| terms are set by the data's edge",
                     dir_text(type, dir), m_limit, limit, tangent, seen)});
  }
}

}  // namespace

const char* to_string(TrustCheck check) {
  switch (check) {
    case TrustCheck::kStaticBelowCoulomb:
      return "static_below_coulomb";
    case TrustCheck::kFewBreakawayEvents:
      return "few_breakaway_events";
    case TrustCheck::kSlipNotMonotonic:
      return "slip_not_monotonic";
    case TrustCheck::kBeyondData:
      return "beyond_data";
    case TrustCheck::kNoMotion:
      return "no_motion";
  }
  return "?";
}

bool JointTrust::has(TrustCheck check) const {
  return std::any_of(flags.begin(), flags.end(),
                     [&](const TrustFlag& f) { return f.check == check; });
}

Eigen::VectorXd speeds_seen(const std::vector<const Log*>& logs, double quantile) {
  if (logs.empty()) return {};
  const int n = logs.front()->n_joints;
  for (const Log* log : logs) {
    if (log->n_joints != n)
      throw std::invalid_argument(fmt::format(
          "speeds_seen: expected logs of {} joints, got {} ({})", n, log->n_joints, log->path));
  }
  Eigen::VectorXd out = Eigen::VectorXd::Zero(n);
  // The joints in parallel, each on its own (the same result on any thread count).
  parallel_for(
      n,
      [&](std::ptrdiff_t jb, std::ptrdiff_t je) {
        std::vector<double> speeds;
        std::size_t total = 0;
        for (const Log* log : logs) total += static_cast<std::size_t>(log->dq.cols());
        speeds.reserve(total);
        for (auto j = static_cast<Eigen::Index>(jb); j < je; ++j) {
          speeds.clear();
          for (const Log* log : logs) {
            for (Eigen::Index k = 0; k < log->dq.cols(); ++k) {
              const double v = std::abs(log->dq(j, k));
              if (std::isfinite(v)) speeds.push_back(v);
            }
          }
          if (speeds.empty()) continue;
          const auto at = static_cast<std::size_t>(
              std::min(static_cast<double>(speeds.size() - 1),
                       std::floor(quantile * static_cast<double>(speeds.size() - 1))));
          std::nth_element(speeds.begin(), speeds.begin() + static_cast<std::ptrdiff_t>(at),
                           speeds.end());
          out[j] = speeds[at];
        }
      },
      chunk_per_thread(n));
  return out;
}

Eigen::VectorXd velocity_limits(const RobotModel& model) {
  Eigen::VectorXd out(model.dof());
  for (int j = 0; j < model.dof(); ++j) {
    const auto& b = model.bodies()[static_cast<std::size_t>(j)];
    out[j] = b.velocity_limit && *b.velocity_limit > 0.0 ? *b.velocity_limit : NAN;
  }
  return out;
}

std::vector<JointTrust> assess_friction(const FrictionFile& file, const Eigen::VectorXd& speed_seen,
                                        const Eigen::VectorXd& speed_limit,
                                        const TrustOptions& options) {
  const auto n = static_cast<Eigen::Index>(file.joints.size());
  if (speed_seen.size() != n || (speed_limit.size() != 0 && speed_limit.size() != n))
    throw std::invalid_argument(fmt::format("assess_friction: expected {} speeds, got {} and {}", n,
                                            speed_seen.size(), speed_limit.size()));
  const bool asym = file.model == FrictionModelType::kAsymmetric;
  std::vector<JointTrust> out(file.joints.size());
  for (Eigen::Index j = 0; j < n; ++j) {
    const JointFriction& jf = file.joints[static_cast<std::size_t>(j)];
    JointTrust& t = out[static_cast<std::size_t>(j)];
    const double eps = j < file.velocity_deadband.size() ? file.velocity_deadband[j] : 0.0;
    const double limit = speed_limit.size() == n ? speed_limit[j] : NAN;
    for (int side = 0; side < (asym ? 2 : 1); ++side) {
      const FrictionSide& s = side == 0 ? jf.params.positive : jf.params.negative;
      const FrictionSide* se = nullptr;
      if (jf.standard_error)
        se = side == 0 ? &jf.standard_error->positive : &jf.standard_error->negative;
      const std::string prefix = asym ? (side == 0 ? "positive." : "negative.") : "";
      check_static(s, se, jf.fit.breakaway_events, prefix, options, t);
      if (!finite_side(s)) continue;
      for (double dir : {1.0, -1.0}) {
        if (asym && dir != (side == 0 ? 1.0 : -1.0)) continue;
        if (file.model == FrictionModelType::kOdd && dir < 0.0) continue;  // odd: same both ways
        check_slip(file.model, jf.params, dir, eps, speed_seen[j], limit, prefix, options, t);
      }
    }
  }
  return out;
}

std::vector<JointTrust> assess_metrics(const FrictionEvaluation& evaluation,
                                       const Eigen::VectorXd& log_speed,
                                       const Eigen::VectorXd& fit_speed,
                                       const TrustOptions& options) {
  std::vector<JointTrust> out(evaluation.joints.size());
  for (std::size_t j = 0; j < out.size(); ++j) {
    const JointMetrics& m = evaluation.joints[j];
    const auto jj = static_cast<Eigen::Index>(j);
    if (m.moving.samples < options.min_moving_samples) {
      out[j].flags.push_back(
          {TrustCheck::kNoMotion, "r2",
           fmt::format("R² not meaningful: {} moving sample{} ({} needed); at rest the friction "
                       "is an unknown holding torque",
                       m.moving.samples, m.moving.samples == 1 ? "" : "s",
                       options.min_moving_samples)});
    }
    if (jj < log_speed.size() && jj < fit_speed.size() && fit_speed[jj] > 0.0 &&
        log_speed[jj] > 1.1 * fit_speed[jj]) {
      out[j].flags.push_back(
          {TrustCheck::kBeyondData, "b1..b3",
           fmt::format("this log reaches {:.3g} rad/s, the fit's data {:.3g} rad/s: the slip law "
                       "is extrapolated here",
                       log_speed[jj], fit_speed[jj])});
    }
  }
  return out;
}

}  // namespace ident
