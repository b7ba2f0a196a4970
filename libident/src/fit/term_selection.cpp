// Held-out comparison of the friction terms (header: the candidates and the score).

#include "ident/fit/term_selection.hpp"

#include <cmath>
#include <limits>

#include "ident/fit/evaluate.hpp"

namespace ident {
namespace {

TermCandidate score(const RobotModel& model, const FrictionFile& file,
                    const std::vector<const Log*>& heldout, std::string label,
                    const FrictionTerms& terms) {
  const auto n = static_cast<std::size_t>(model.dof());
  TermCandidate c;
  c.label = std::move(label);
  c.terms = terms;
  std::vector<double> se(n, 0.0);
  c.samples.assign(n, 0);
  for (const Log* log : heldout) {
    const FrictionEvaluation ev = evaluate_friction(model, file, *log);
    for (std::size_t j = 0; j < n; ++j) {
      const ResidualMetrics& m = ev.joints[j].moving;
      if (m.samples == 0 || !std::isfinite(m.rms)) continue;
      se[j] += static_cast<double>(m.samples) * m.rms * m.rms;
      c.samples[j] += m.samples;
    }
  }
  for (std::size_t j = 0; j < n; ++j)
    c.rms.push_back(c.samples[j] > 0 ? std::sqrt(se[j] / static_cast<double>(c.samples[j]))
                                     : std::numeric_limits<double>::quiet_NaN());
  return c;
}

}  // namespace

TermSelection compare_terms(const RobotModel& model, const std::vector<Log>& logs,
                            const std::vector<const Log*>& heldout,
                            const FrictionFitOptions& options, const FrictionFile& full) {
  TermSelection out;
  FrictionFitOptions o = options;
  o.terms = FrictionTerms{};
  out.candidates.push_back(score(model, fit_friction(model, logs, o).file, heldout, "base", {}));
  const std::vector<std::string> names = friction_term_names(options.terms);
  for (const std::string& name : names) {
    FrictionTerms one;
    one.stribeck = name == "stribeck";
    one.temperature = name == "temperature";
    one.load = name == "load";
    if (names.size() == 1) {
      out.candidates.push_back(score(model, full, heldout, "+" + name, one));
      continue;
    }
    o.terms = one;
    out.candidates.push_back(
        score(model, fit_friction(model, logs, o).file, heldout, "+" + name, one));
  }
  if (names.size() > 1) out.candidates.push_back(score(model, full, heldout, "all", options.terms));
  return out;
}

}  // namespace ident
