#pragma once
// Pieces every HTML report shares (defined in friction_report.cpp): the page head with the common
// CSS, the provenance section, and YAML number / string formatting for the metrics files.
// Internal to ident_report.

#include <string>

#include "ident/report/friction_report.hpp"

namespace ident::report::detail {

/// "<!DOCTYPE html> ... <body>" with the title and the shared style sheet.
[[nodiscard]] std::string html_page_begin(const std::string& title);
/// The "Provenance" section: version, command, inputs with sizes and checksums.
[[nodiscard]] std::string html_provenance(const Provenance& provenance);
/// Shortest round-trip number; .nan / .inf / -.inf.
[[nodiscard]] std::string yaml_number(double v);
/// A plain YAML scalar when safe, else double-quoted.
[[nodiscard]] std::string yaml_quote(const std::string& s);

}  // namespace ident::report::detail
