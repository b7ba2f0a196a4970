#pragma once
// Pieces every HTML report shares (defined in html_common.cpp): the page head with the common
// CSS, the provenance section, and YAML number / string formatting for the metrics files; the
// HTML escape and number format (svg.hpp) under short names. Internal to ident_report.

#include <string>

#include "ident/fit/evaluate.hpp"
#include "ident/report/common.hpp"
#include "ident/report/svg.hpp"

namespace ident::report::detail {

/// xml_escape (svg.hpp).
inline std::string esc(const std::string& s) { return xml_escape(s); }
/// format_number (svg.hpp), 4 significant digits unless told.
inline std::string num(double v, int digits = 4) { return format_number(v, digits); }

/// "<!DOCTYPE html> ... <body>" with the title and the shared style sheet.
[[nodiscard]] std::string html_page_begin(const std::string& title);
/// The "Provenance" section: version, command, inputs with sizes and checksums.
[[nodiscard]] std::string html_provenance(const Provenance& provenance);

/// metrics.yaml lines of one residual statistic, "<indent><name>: {samples: .., rms: .., ...}".
void append_residual_metrics(std::string& o, const char* indent, const char* name,
                             const ResidualMetrics& m);
/// metrics.yaml entry of one joint (name, the whole log's statistics, then moving and rest), at
/// the indentation of a log's `joints:` list.
void append_joint_metrics(std::string& o, const std::string& name, const JointMetrics& m);

}  // namespace ident::report::detail
