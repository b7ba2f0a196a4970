#pragma once
// The collision-detection report of `ident detect --report`: one self-contained HTML file
// (inline CSS and SVG, no scripts), deterministic, its size independent of the log length.
// docs/report.md shows what it contains.

#include <optional>
#include <string>
#include <vector>

#include "ident/io/log.hpp"
#include "ident/report/common.hpp"
#include "ident/runtime/detector_config.hpp"

namespace ident::report {

struct DetectionReportInputs {
  std::vector<std::string> joint_names;  ///< size n
  const Log* log = nullptr;              ///< the replayed log (t, contact labels)
  const runtime::ReplayResult* result = nullptr;
  std::string thresholds_source;                    ///< where the thresholds come from (one line)
  const runtime::Thresholds* thresholds = nullptr;  ///< optional: the thresholds table
  /// optional: per joint, the smallest torque and tip force caught (detection_sensitivity)
  const std::vector<runtime::JointSensitivity>* sensitivity = nullptr;
  std::optional<std::size_t> false_alarms;  ///< events on the calibration logs, when given
  std::size_t calibration_logs = 0;
  std::string title = "Collision detection";
  Provenance provenance;
  PlotOptions plot;
};

/// Per joint: tau_ext over time (min/max per pixel column) with +-threshold and the events
/// (vertical lines; ground-truth contact intervals shaded when the log has `contact`); the event
/// table; where the thresholds come from, the thresholds with the sensitivity (smallest torque
/// and tip force caught) and the false alarms on the calibration logs, when given; provenance.
/// @throws std::invalid_argument on null pointers or size mismatch.
[[nodiscard]] std::string format_detection_report(const DetectionReportInputs& in);
void write_detection_report(const std::string& path, const DetectionReportInputs& in,
                            const std::vector<std::string>& inputs = {});

}  // namespace ident::report
