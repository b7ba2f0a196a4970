// The per-joint metrics summary `ident friction` and `ident validate` print (metrics.hpp).

#include "ident/report/metrics.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iterator>

namespace ident::report {

std::string format_metrics_summary(const FrictionFile& friction,
                                   const std::vector<LogEvaluation>& evaluations) {
  std::string o;
  auto out = std::back_inserter(o);
  auto c = [](double v, int w) {
    return std::isfinite(v) ? fmt::format("{:>{}.3g}", v, w) : fmt::format("{:>{}}", "-", w);
  };
  for (const auto& e : evaluations) {
    fmt::format_to(out, "{} ({}):\n", e.path, e.fitted ? "fit" : "held out");
    fmt::format_to(out, "{:>3} {:<16} {:>8} {:>7} {:>7} {:>8} | {:>8} {:>7} | {:>8}\n", "j", "name",
                   "rms", "nrmse", "r2", "max", "mov rms", "mov r2", "rest rms");
    std::string flags;
    for (std::size_t j = 0; j < e.evaluation.joints.size(); ++j) {
      const JointMetrics& m = e.evaluation.joints[j];
      const std::string name = j < friction.joints.size() ? friction.joints[j].name : "";
      const bool still = j < e.trust.size() && e.trust[j].has(TrustCheck::kNoMotion);
      fmt::format_to(out, "{:>3} {:<16} {} {} {} {} | {} {} | {}\n", j + 1, name, c(m.all.rms, 8),
                     c(m.all.nrmse, 7), c(still ? NAN : m.all.r2, 7), c(m.all.max_error, 8),
                     c(m.moving.rms, 8), c(still ? NAN : m.moving.r2, 7), c(m.rest.rms, 8));
      if (j < e.trust.size()) {
        for (const TrustFlag& f : e.trust[j].flags)
          fmt::format_to(std::back_inserter(flags), "  j{} {}: {}\n", j + 1, name, f.message);
      }
    }
    o += flags;
  }
  return o;
}

std::string format_trust_summary(const FrictionFile& friction, const std::vector<JointTrust>& trust,
                                 const std::string& over) {
  std::size_t flagged = 0;
  for (const JointTrust& t : trust) flagged += t.trusted() ? 0 : 1;
  if (flagged == 0)
    return fmt::format("trust: no flags over {} (checks: docs/identification.md \"Trust\")\n",
                       over);
  std::string o = fmt::format(
      "trust: {} of {} joints flagged over {} (docs/identification.md \"Trust\"; "
      "'identifiable' is the rank sense):\n",
      flagged, trust.size(), over);
  for (std::size_t j = 0; j < trust.size(); ++j) {
    const std::string name = j < friction.joints.size() ? friction.joints[j].name : "";
    for (const TrustFlag& f : trust[j].flags)
      fmt::format_to(std::back_inserter(o), "  j{} {}: {}\n", j + 1, name, f.message);
  }
  return o;
}

}  // namespace ident::report
