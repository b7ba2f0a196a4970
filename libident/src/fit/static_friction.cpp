// Static friction for fit_friction (friction_fit_steps.hpp; the rule: friction_fit.hpp's header):
// per side, a robust location of the breakaway events' holding torques at the end of their ramps.

#include <algorithm>
#include <array>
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

namespace {

/// Ordinary LS of the events' holding torques on their temperature, peaks = s0 + s_T (T - T_ref):
/// {s0, s_T, se(s0), se(s_T)}; NaN when fewer than 3 events or a spread below `min_spread`.
std::array<double, 4> static_temperature_line(const std::vector<double>& peaks,
                                              const std::vector<double>& temps, double t_ref,
                                              double min_spread, double* spread) {
  std::array<double, 4> out{kNaN, kNaN, kNaN, kNaN};
  double lo = kNaN, hi = kNaN;
  for (double t : temps) {
    lo = std::isnan(lo) ? t : std::min(lo, t);
    hi = std::isnan(hi) ? t : std::max(hi, t);
  }
  *spread = hi - lo;
  const std::size_t n = peaks.size();
  if (n < 3 || !(hi - lo >= min_spread)) return out;
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += temps[i] - t_ref;
    my += peaks[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += (temps[i] - t_ref - mx) * (temps[i] - t_ref - mx);
    sxy += (temps[i] - t_ref - mx) * (peaks[i] - my);
  }
  const double slope = sxy / sxx, icept = my - slope * mx;
  double rss = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = peaks[i] - icept - slope * (temps[i] - t_ref);
    rss += e * e;
  }
  const double s2 = rss / static_cast<double>(n - 2);
  out = {icept, slope, std::sqrt(s2 * (1.0 / static_cast<double>(n) + mx * mx / sxx)),
         std::sqrt(s2 / sxx)};
  return out;
}

/// The temperature coefficient of static friction on one side (column tcol; tau_s is column
/// col): the events' holding torques `peaks` regressed on their temperatures, or Coulomb's
/// relative slope where the events do not contradict it (header of friction_fit.hpp).
void static_temperature(int j, int side, int col, int tcol, const FrictionFitOptions& opt,
                        const JointAccumulator& a, const ColumnLayout& lay,
                        const std::vector<double>& peaks, const std::vector<double>& temps,
                        JointFitDetail& d, ColumnSelection& columns,
                        std::vector<std::string>& notes) {
  const bool asym = opt.model == FrictionModelType::kAsymmetric;
  const std::vector<std::string>& names = columns.names;
  // Temperature coefficient of static friction: the events' holding torques regressed on
  // their temperatures (ordinary LS: too few events for a robust line); the intercept is
  // tau_s at T_ref.
  std::vector<double> pk, tk;
  for (std::size_t i = 0; i < peaks.size(); ++i) {
    if (!std::isfinite(temps[i])) continue;
    pk.push_back(peaks[i]);
    tk.push_back(temps[i]);
  }
  double spread = kNaN;
  const auto line = static_temperature_line(pk, tk, a.shape.reference_temperature,
                                            opt.min_temperature_spread, &spread);
  const std::string& tname = names[static_cast<std::size_t>(tcol)];
  // The slope Coulomb friction has, relative to its value (k_c / tau_c from the slip rows,
  // far better determined than the events' own slope): the events' line is kept only where
  // it contradicts that relative slope by more than 2 of its standard errors.
  const double tau_c = d.theta[lay.base(side, 0)], k_c = d.theta[lay.temperature(side, 0)];
  const double se_kc = d.standard_error[lay.temperature(side, 0)];
  const bool tie = std::isfinite(line[1]) && std::isfinite(tau_c) && tau_c > 0.0 &&
                   std::isfinite(k_c) && std::isfinite(line[0]) && line[0] > 0.0 &&
                   std::abs(line[1] - line[0] * k_c / tau_c) <= 2.0 * line[3];
  if (tie) {
    // tau_s(T) = s0 (1 + (k_c / tau_c)(T - T_ref)): s0 by LS over the events with that
    // shape, its stderr from their scatter about it.
    const double rel = k_c / tau_c;
    double num = 0.0, den = 0.0;
    for (std::size_t i = 0; i < pk.size(); ++i) {
      const double x = 1.0 + rel * (tk[i] - a.shape.reference_temperature);
      num += x * pk[i];
      den += x * x;
    }
    const double s0 = num / den;
    double rss = 0.0;
    for (std::size_t i = 0; i < pk.size(); ++i) {
      const double e = pk[i] - s0 * (1.0 + rel * (tk[i] - a.shape.reference_temperature));
      rss += e * e;
    }
    d.theta[col] = s0;
    d.standard_error[col] = std::sqrt(rss / static_cast<double>(pk.size() - 1) / den);
    d.theta[tcol] = s0 * rel;
    d.standard_error[tcol] = std::isfinite(se_kc) ? s0 * se_kc / tau_c : kNaN;
    columns.reasons.erase(tname);
    notes.push_back(fmt::format(
        "joint {}: static friction{} takes Coulomb's relative temperature slope ({:+.3g} "
        "%/°C): "
        "the {} breakaway events' own slope, {:.3g} ± {:.2g} N·m/°C, does not contradict it",
        j + 1, asym ? (side == 0 ? " (+)" : " (-)") : "", 100.0 * rel, pk.size(), line[1],
        line[3]));
  } else if (std::isfinite(line[1])) {
    d.theta[col] = line[0];
    d.standard_error[col] = line[2];
    d.theta[tcol] = line[1];
    d.standard_error[tcol] = line[3];
    columns.reasons.erase(tname);
  } else {
    d.theta[tcol] = kNaN;
    d.standard_error[tcol] = kNaN;
    columns.select[static_cast<std::size_t>(tcol)] = false;
    columns.reasons[tname] =
        pk.size() < 3
            ? fmt::format("{} breakaway event{} with a temperature (3 needed for a slope)",
                          pk.size(), pk.size() == 1 ? "" : "s")
            : fmt::format("the breakaway events span {:.2g} °C ({} °C needed)", spread,
                          opt.min_temperature_spread);
  }
}

}  // namespace

std::size_t static_friction(int j, const FrictionFitOptions& opt, const JointAccumulator& a,
                            JointFitDetail& d, ColumnSelection& columns,
                            std::vector<std::string>& notes) {
  const bool asym = opt.model == FrictionModelType::kAsymmetric;
  const bool measured = opt.rest == RestSamples::kMeasured;
  const ColumnLayout lay(opt.model, opt.terms, opt.offset);
  const int sides = lay.sides;
  const std::vector<std::string>& names = columns.names;
  // With the Stribeck term (and a v_s found) the static friction is the curve's peak, fitted
  // from the slip rows with the rest; the events only give the comparison.
  const bool from_slip = opt.terms.stribeck && a.shape.positive.stribeck_velocity > 0.0;
  d.static_ls = Eigen::VectorXd::Constant(sides, kNaN);
  d.static_events = Eigen::VectorXd::Constant(sides, kNaN);
  std::size_t used_events = 0;
  for (int side = 0; side < sides; ++side) {
    const int col = lay.base(side, 1);
    const int tcol = lay.temperature(side, 1);
    d.static_ls[side] = measured ? (a.hold_count[side] > 0
                                        ? a.hold_sum[side] / static_cast<double>(a.hold_count[side])
                                        : kNaN)
                                 : d.theta[col];
    std::vector<double> peaks, temps;
    std::size_t unresolved = 0;
    for (std::size_t e = 0; e < a.events.size(); ++e) {
      const BreakawayEvent& ev = a.events[e];
      if (asym && !(side == 0 ? ev.direction > 0.0 : ev.direction < 0.0)) continue;
      // The holding torque must point along the motion that starts; if it never did before
      // the first slip sample, the breakaway fell between samples: no estimate from it.
      // (hold_ramp, the robust end-of-ramp fit: regions.hpp; NaN when the rest is too short.)
      if (ev.hold_ramp > 0.0) {
        peaks.push_back(ev.hold_ramp);
        temps.push_back(e < a.event_temperature.size() ? a.event_temperature[e] : kNaN);
      } else {
        ++unresolved;
      }
    }
    used_events += peaks.size();
    if (!peaks.empty()) d.static_events[side] = huber_location(peaks);
    if (from_slip) {
      if (!peaks.empty() && std::isfinite(d.theta[col])) {
        notes.push_back(fmt::format(
            "joint {}: static friction{} {:.4g} N·m is the Stribeck peak fitted from slip; the {} "
            "breakaway event{} give {:.4g} N·m",
            j + 1, asym ? (side == 0 ? " (+)" : " (-)") : "", d.theta[col], peaks.size(),
            peaks.size() == 1 ? "" : "s", d.static_events[side]));
      }
      continue;
    }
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
      if (tcol >= 0) {
        d.theta[tcol] = kNaN;
        d.standard_error[tcol] = kNaN;
        columns.reasons[names[static_cast<std::size_t>(tcol)]] = "no breakaway events";
      }
      continue;
    }
    const double mean = d.static_events[side];
    double var = 0.0;
    for (double p : peaks) var += (p - mean) * (p - mean);
    d.theta[col] = mean;
    d.standard_error[col] = peaks.size() > 1
                                ? std::sqrt(var / static_cast<double>(peaks.size() - 1) /
                                            static_cast<double>(peaks.size()))
                                : kNaN;
    columns.reasons.erase(
        names[static_cast<std::size_t>(col)]);  // events identify it even without LS support
    if (tcol >= 0)
      static_temperature(j, side, col, tcol, opt, a, lay, peaks, temps, d, columns, notes);
  }
  return used_events;
}

}  // namespace ident::friction_steps
