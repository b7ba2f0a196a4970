#pragma once
// `ident excite --report r.html` (docs/excite.md): one self-contained page (inline SVG, no
// scripts) with the design's summary, per joint the trajectory q, q', q'' and the model's torque
// against their limits, the expected standard deviation of every parameter (designed and best
// random start), the criterion of every optimizer start before and after optimization, and the
// provenance. Uses the report part's SvgPlot and page pieces (ident_report).

#include <string>

#include "ident/excite/design.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/report/common.hpp"

namespace ident::excite {

struct ExciteReportInputs {
  const RobotModel* model = nullptr;
  const Limits* limits = nullptr;
  const DesignResult* result = nullptr;
  std::string for_set;  ///< "friction,payload", as printed
  double noise = 0.01;  ///< the criterion's torque noise, fraction of torque_limit
  double rate = 500.0;  ///< Hz of traj.csv
  report::Provenance provenance;
};

/// The page. @pre model, limits and result set.
[[nodiscard]] std::string format_excite_report(const ExciteReportInputs& in);

}  // namespace ident::excite
