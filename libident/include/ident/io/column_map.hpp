#pragma once
// Column map (`--columns map.yaml`, docs/formats.md): how to read a log whose columns have other
// names, other units or no header at all, without editing it.
//
//   format: ident-columns/1
//   header: false            # true (default): the first non-comment line names the columns
//   columns:                 # our name: their header name (string) or 1-based index (integer)
//     t: 1
//     q1: 2
//     dq1: {column: 8, scale: 1.0}   # value = scale * cell (e.g. 0.017453 for degrees)
//     i1: 14
//
// Strict: an unknown key (top level, a column name that is not ours, a key of an entry other than
// `column` and `scale`), a duplicate key, a wrong type, index < 1, a zero or non-finite scale, or a
// header name in a map with `header: false` is an InputError "map.yaml:line:col: key 'columns.q1':
// ...". A plain integer is an index; a quoted one (`t: "1"`) is a header name.
//
// Only the mapped columns are read; every other column of the log is ignored, whatever its name.
// The joint count is checked when the map is used (read_log), because it depends on the robot.

#include <cstddef>
#include <map>
#include <string>
#include <string_view>

namespace ident {

/// Where one of our columns comes from in their log.
struct ColumnSource {
  std::string name;      ///< their header name; empty when `index` is used
  int index = 0;         ///< their 1-based column index; 0 when `name` is used
  double scale = 1.0;    ///< our value = scale * cell (applied after parsing)
  std::size_t line = 0;  ///< 1-based place of the entry in the map file, for messages
  std::size_t column = 0;
};

struct ColumnMap {
  std::string path;                             ///< the map file (for messages)
  bool header = true;                           ///< the log's first non-comment line is a header
  std::map<std::string, ColumnSource> columns;  ///< our name ("q1") -> their column
  std::size_t line = 0;                         ///< place of the `columns:` key, for messages
  std::size_t column = 0;
};

/// Reads and checks a column map file.
/// @throws InputError "path:line:col: ..." on unreadable file, bad YAML or any of the cases above.
[[nodiscard]] ColumnMap load_column_map(const std::string& path);

/// As load_column_map, from text; `path` is only used in messages.
[[nodiscard]] ColumnMap parse_column_map(std::string_view yaml, const std::string& path);

}  // namespace ident
