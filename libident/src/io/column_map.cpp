#include "ident/io/column_map.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "ident/core/error.hpp"
#include "ident/io/column_names.hpp"
#include "yaml/strict_yaml.hpp"

namespace ident {

namespace {

constexpr std::string_view kFormat = "ident-columns/1";

bool looks_numeric(const std::string& s) {
  double v = 0.0;
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  const auto res = std::from_chars(b, e, v);
  return res.ec == std::errc{} && res.ptr == e;
}

// A 1-based index (plain integer scalar) or a header name (any other string).
void read_source(const yaml::Node& node, bool header, ColumnSource& src) {
  if (!node.is_scalar()) node.fail("expected their header name or a 1-based column index");
  const std::string& s = node.scalar();
  if (node.is_plain() && looks_numeric(s)) {
    long index = 0;
    const auto res = std::from_chars(s.data(), s.data() + s.size(), index);
    if (res.ec != std::errc{} || res.ptr != s.data() + s.size() || index < 1 || index > 1000000) {
      node.fail("a column index must be an integer >= 1, got '" + s + "'");
    }
    src.index = static_cast<int>(index);
    return;
  }
  if (s.empty()) node.fail("empty column name");
  if (!header) {
    node.fail("the map says 'header: false', so columns must be 1-based indices, got the name '" +
              s + "'");
  }
  src.name = s;
}

// A finite, non-zero number written plainly (from_chars: no hex, no ".inf").
double read_scale(const yaml::Node& node) {
  double v = 0.0;
  bool ok = node.is_plain();
  if (ok) {
    const std::string& s = node.scalar();
    const char* b = s.data();
    const char* e = b + s.size();
    if (b != e && *b == '+') ++b;
    const auto res = std::from_chars(b, e, v);
    ok = res.ec == std::errc{} && res.ptr == e && std::isfinite(v) && v != 0.0;
  }
  if (!ok) node.fail("expected a finite, non-zero number, got '" + node.scalar() + "'");
  return v;
}

ColumnSource read_entry(const yaml::Node& value, bool header) {
  ColumnSource src;
  src.line = value.line();
  src.column = value.column();
  if (!value.is_map()) {
    read_source(value, header, src);
    return src;
  }
  value.check_keys({"column", "scale"});
  read_source(value.get("column"), header, src);
  if (const auto scale = value.find("scale")) src.scale = read_scale(*scale);
  return src;
}

ColumnMap read_root(const yaml::Node& root, const std::string& path) {
  if (root.is_null()) root.fail("empty column map");
  if (!root.is_map()) root.fail("expected a mapping with the keys format, header, columns");
  root.check_keys({"format", "header", "columns"});
  ColumnMap map;
  map.path = path;
  const auto format = root.find("format");
  if (!format) {
    throw_input_error(path, 1, 1,
                      "key 'format': missing (expected '" + std::string(kFormat) + "')");
  }
  if (!format->is_scalar() || format->scalar() != kFormat) {
    format->fail("expected '" + std::string(kFormat) + "', got '" + format->scalar() + "'");
  }
  if (const auto header = root.find("header")) {
    const std::string& v = header->scalar();
    if (v != "true" && v != "false") header->fail("expected true or false, got '" + v + "'");
    map.header = v == "true";
  }
  const auto columns = root.find("columns");
  if (!columns) throw_input_error(path, 1, 1, "key 'columns': missing");
  for (const auto& [k, v] : root.entries()) {
    if (k.scalar() != "columns") continue;
    map.line = k.line();
    map.column = k.column();
  }
  if (!columns->is_map() || columns->size() == 0) {
    columns->fail("expected a mapping of our column names to theirs");
  }
  columns->check_keys([](const std::string& ours) { return parse_column_name(ours).has_value(); },
                      "unknown column name (ours are t, q<j>, dq<j>, tau<j>, i<j>, dq_des<j>, "
                      "q_des<j>, tau_j<j>, temp<j>, contact)");
  for (const auto& [k, v] : columns->entries()) {
    const ColumnSource src = read_entry(v, map.header);
    // One log column feeds one of ours: a second reader of it is a mistake in the map.
    for (const auto& [ours, other] : map.columns) {
      if (other.index != src.index || other.name != src.name) continue;
      const std::string theirs = src.index > 0 ? std::to_string(src.index) : "'" + src.name + "'";
      v.fail(fmt::format("log column {} is already mapped to {} ({}:{})", theirs, ours, other.line,
                         other.column));
    }
    map.columns.emplace(k.scalar(), src);
  }
  return map;
}

}  // namespace

ColumnMap parse_column_map(std::string_view text, const std::string& path) {
  return read_root(yaml::parse(text, path, kFormat), path);
}

ColumnMap load_column_map(const std::string& path) {
  return read_root(yaml::load_file(path, kFormat), path);
}

}  // namespace ident
