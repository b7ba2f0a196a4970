#pragma once
// Model selection help for the optional friction terms (`ident friction --terms ... --validate`,
// docs/identification.md "Friction that changes"): how much each term lowers the held-out error.
//
// Candidates, each fitted on the same logs with the same options except the terms: the base
// model (no term), the base model plus each requested term alone, and (with more than one term)
// all the requested terms (the caller's own fit, not refitted). Each is scored on the held-out
// logs by evaluate_friction: per joint the pooled moving rms, sqrt(sum e^2 / n) over the moving
// samples of every held-out log (at rest no friction law predicts the holding torque). Cost:
// one fit per term plus one, each as expensive as the main fit.

#include <cstddef>
#include <string>
#include <vector>

#include "ident/fit/friction_fit.hpp"
#include "ident/io/log.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/friction_yaml.hpp"

namespace ident {

struct TermCandidate {
  std::string label;  ///< "base", "+stribeck", "+temperature", "+load", "all"
  FrictionTerms terms;
  std::vector<double> rms;           ///< per joint, N·m (NaN: no moving held-out sample)
  std::vector<std::size_t> samples;  ///< per joint, moving held-out samples scored
};

struct TermSelection {
  std::vector<TermCandidate> candidates;  ///< in the order of the header
};

/// @pre full was fitted with `options` (its terms) on `logs`; heldout not empty.
[[nodiscard]] TermSelection compare_terms(const RobotModel& model, const std::vector<Log>& logs,
                                          const std::vector<const Log*>& heldout,
                                          const FrictionFitOptions& options,
                                          const FrictionFile& full);

}  // namespace ident
