// Static friction for fit_friction (friction_fit_steps.hpp; the rule: friction_fit.hpp's header):
// per side, a robust location of the breakaway events' holding torques at the end of their ramps.

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "friction_fit_steps.hpp"

namespace ident::friction_steps {
namespace {

/// Huber location of `peaks` (scale: 1.4826 MAD, tuning 1.345; at most 20 reweighting steps;
/// the mean for fewer than 3 values), so that one event hit by a contact or a current spike
/// cannot move the estimate far; equals the mean when the events agree.
double huber_location(const std::vector<double>& peaks) {
  double mean = 0.0;
  for (double p : peaks) mean += p;
  mean /= static_cast<double>(peaks.size());
  if (peaks.size() >= 3) {
    std::vector<double> dev(peaks.size());
    for (int iter = 0; iter < 20; ++iter) {
      for (std::size_t i = 0; i < peaks.size(); ++i) dev[i] = std::abs(peaks[i] - mean);
      std::nth_element(dev.begin(), dev.begin() + static_cast<std::ptrdiff_t>(dev.size() / 2),
                       dev.end());
      const double scale = 1.4826 * dev[dev.size() / 2];
      if (!(scale > 0.0)) break;
      double sw = 0.0, swx = 0.0;
      for (double p : peaks) {
        const double u = std::abs(p - mean) / (1.345 * scale);
        const double w = u <= 1.0 ? 1.0 : 1.0 / u;
        sw += w;
        swx += w * p;
      }
      const double next = swx / sw;
      const bool done = std::abs(next - mean) <= 1e-9 * (1.0 + std::abs(mean));
      mean = next;
      if (done) break;
    }
  }
  return mean;
}

}  // namespace

std::size_t static_friction(int j, const FrictionFitOptions& opt, const JointAccumulator& a,
                            JointFitDetail& d, ColumnSelection& columns,
                            std::vector<std::string>& notes) {
  const bool asym = opt.model == FrictionModelType::kAsymmetric;
  const bool measured = opt.rest == RestSamples::kMeasured;
  const int sides = asym ? 2 : 1;
  const std::vector<std::string>& names = columns.names;
  d.static_ls = Eigen::VectorXd::Constant(sides, kNaN);
  std::size_t used_events = 0;
  for (int side = 0; side < sides; ++side) {
    const int col = 5 * side + 1;
    d.static_ls[side] = measured ? (a.hold_count[side] > 0
                                        ? a.hold_sum[side] / static_cast<double>(a.hold_count[side])
                                        : kNaN)
                                 : d.theta[col];
    std::vector<double> peaks;
    std::size_t unresolved = 0;
    for (const BreakawayEvent& ev : a.events) {
      if (asym && !(side == 0 ? ev.direction > 0.0 : ev.direction < 0.0)) continue;
      // The holding torque must point along the motion that starts; if it never did before
      // the first slip sample, the breakaway fell between samples: no estimate from it.
      // (hold_ramp, the robust end-of-ramp fit: regions.hpp; NaN when the rest is too short.)
      if (ev.hold_ramp > 0.0)
        peaks.push_back(ev.hold_ramp);
      else
        ++unresolved;
    }
    used_events += peaks.size();
    if (unresolved > 0) {
      notes.push_back(fmt::format(
          "joint {}: {} of {} breakaway event{} not used for static friction: no holding torque "
          "along the motion before it started (the breakaway fell between samples)",
          j + 1, unresolved, unresolved + peaks.size(), unresolved + peaks.size() == 1 ? "" : "s"));
    }
    if (peaks.empty()) {
      d.theta[col] = kNaN;
      d.standard_error[col] = kNaN;
      columns.select[static_cast<std::size_t>(col)] = false;
      columns.reasons[names[static_cast<std::size_t>(col)]] =
          unresolved > 0 ? fmt::format(
                               "no usable breakaway event ({} found, none with a holding torque "
                               "along the motion before it started: "
                               "the breakaway fell between samples)",
                               unresolved)
          : asym
              ? fmt::format(
                    "no breakaway events with dq {} 0 (motion starting after >= {:.3g} s at rest)",
                    side == 0 ? ">" : "<", opt.breakaway.min_rest)
              : fmt::format(
                    "no breakaway events (the joint never started moving after >= {:.3g} s at "
                    "rest)",
                    opt.breakaway.min_rest);
      continue;
    }
    const double mean = huber_location(peaks);
    double var = 0.0;
    for (double p : peaks) var += (p - mean) * (p - mean);
    d.theta[col] = mean;
    d.standard_error[col] = peaks.size() > 1
                                ? std::sqrt(var / static_cast<double>(peaks.size() - 1) /
                                            static_cast<double>(peaks.size()))
                                : kNaN;
    columns.reasons.erase(
        names[static_cast<std::size_t>(col)]);  // events identify it even without LS support
  }
  return used_events;
}

}  // namespace ident::friction_steps
