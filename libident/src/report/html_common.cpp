// Pieces every report shares (html_common.hpp): the page head with the common style sheet, the
// provenance section, YAML scalars for the metrics files; Provenance::add_input.

#include "html_common.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iterator>

#include "ident/report/svg.hpp"

namespace ident::report {
namespace {

constexpr const char* kCss =
    R"(body{font:14px/1.4 system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;color:#222;max-width:1060px;margin:24px auto;padding:0 16px}
h1{font-size:22px;margin:0 0 4px}h2{font-size:18px;margin:28px 0 8px;border-bottom:1px solid #ccc}h3{font-size:15px;margin:16px 0 6px}
table{border-collapse:collapse;margin:6px 0 12px;font-size:12.5px}th,td{border:1px solid #ddd;padding:2px 6px;text-align:right}
th{background:#f3f3f3}td.l,th.l{text-align:left}.bad{color:#b00}.sub{color:#555;margin:0 0 12px}
pre{background:#f6f6f6;padding:8px;white-space:pre-wrap;word-break:break-all;font-size:12px}
svg.plot{display:block;max-width:100%;height:auto;font:11px sans-serif}svg .ttl{font-weight:600;font-size:12px}
.row{display:flex;flex-wrap:wrap;gap:12px;align-items:flex-start}.row>div{flex:1 1 300px;min-width:300px}.joint{break-inside:avoid-page}
@media print{body{max-width:none;margin:0}.joint{break-before:page}h2{break-after:avoid}svg.plot{break-inside:avoid}}
)";

}  // namespace

namespace detail {

std::string html_page_begin(const std::string& title) {
  return fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta "
      "charset=\"utf-8\">\n<title>{}</title>\n<style>\n{}</style>\n</head>\n<body>\n",
      esc(title), kCss);
}

std::string html_provenance(const Provenance& p) {
  std::string o = "<h2 id=\"provenance\">Provenance</h2>\n";
  fmt::format_to(std::back_inserter(o), "<p>ident {}</p>\n",
                 esc(p.version.empty() ? "(version unknown)" : p.version));
  if (!p.command.empty()) fmt::format_to(std::back_inserter(o), "<pre>{}</pre>\n", esc(p.command));
  if (!p.inputs.empty()) {
    o += "<table><tr><th class=\"l\">input</th><th class=\"l\">path</th><th>bytes</th><th "
         "class=\"l\">FNV-1a 64</th></tr>\n";
    for (const auto& in : p.inputs) {
      fmt::format_to(std::back_inserter(o),
                     "<tr><td class=\"l\">{}</td><td class=\"l\">{}</td><td>{}</td><td "
                     "class=\"l\"><code>{}</code></td></tr>\n",
                     esc(in.role), esc(in.file.path), in.file.bytes, in.file.fnv1a64);
    }
    o += "</table>\n";
  }
  return o;
}

}  // namespace detail

void Provenance::add_input(const std::string& role, const std::string& path) {
  inputs.push_back({role, checksum_file(path)});
}

}  // namespace ident::report
