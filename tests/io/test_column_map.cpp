// Column maps (column_map.hpp): what is accepted, and the located message for what is not.
#include <catch2/catch.hpp>
#include <fstream>

#include "../support/paths.hpp"
#include "ident/core/error.hpp"
#include "ident/io/column_map.hpp"
#include "ident/io/column_names.hpp"

using namespace ident;

namespace {

std::string map_error(const std::string& yaml) {
  try {
    (void)parse_column_map(yaml, "m.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no InputError>";
}

const std::string kFormat = "format: ident-columns/1\n";

}  // namespace

TEST_CASE("column names of the log contract", "[io]") {
  const auto dq_des = parse_column_name("dq_des12");
  REQUIRE(dq_des);
  CHECK(dq_des->kind == ColumnKind::kDqDes);
  CHECK(dq_des->joint == 12);
  CHECK(parse_column_name("tau_j3")->kind == ColumnKind::kTauJ);
  CHECK(parse_column_name("tau3")->kind == ColumnKind::kTau);
  CHECK(parse_column_name("i1")->kind == ColumnKind::kCurrent);
  CHECK(parse_column_name("t")->kind == ColumnKind::kTime);
  CHECK(parse_column_name("contact")->kind == ColumnKind::kContact);
  for (const char* bad : {"q", "q0", "q01", "Q1", "x1", "q1x", "dq_", "contact1", "t1", ""}) {
    INFO(bad);
    CHECK_FALSE(parse_column_name(bad));
  }
  CHECK(column_name(ColumnKind::kQDes, 4) == "q_des4");
  CHECK(column_name(ColumnKind::kTime, 4) == "t");
}

TEST_CASE("column map: indices, names, scales, defaults", "[io]") {
  const ColumnMap map = parse_column_map(kFormat +
                                             "columns:\n"
                                             "  t: {column: Time, scale: 0.001}  # comment\n"
                                             "  q1: 2\n"
                                             "  q2: \"3\"\n"
                                             "  dq1: {column: 8}\n",
                                         "m.yaml");
  CHECK(map.path == "m.yaml");
  CHECK(map.header);  // default
  CHECK(map.line == 2);
  REQUIRE(map.columns.size() == 4);
  const ColumnSource& t = map.columns.at("t");
  CHECK(t.name == "Time");
  CHECK(t.index == 0);
  CHECK(t.scale == 0.001);
  CHECK(t.line == 3);
  CHECK(t.column == 6);
  CHECK(map.columns.at("q1").index == 2);
  CHECK(map.columns.at("q1").name.empty());
  CHECK(map.columns.at("q2").name == "3");  // quoted: a header name, not an index
  CHECK(map.columns.at("q2").index == 0);
  CHECK(map.columns.at("dq1").index == 8);
  CHECK(map.columns.at("dq1").scale == 1.0);

  const ColumnMap raw = parse_column_map(kFormat + "header: false\ncolumns: {t: 1, q1: 2}\n", "r");
  CHECK_FALSE(raw.header);
}

TEST_CASE("column map errors name file, line, column and key", "[io]") {
  CHECK(map_error(kFormat + "colums:\n  t: 1\n") ==
        "m.yaml:2:1: key 'colums': unknown key (allowed: format, header, columns)");
  CHECK(map_error(kFormat + "columns:\n  q1: 2\n  foo: 3\n") ==
        "m.yaml:4:3: key 'columns.foo': unknown column name (ours are t, q<j>, dq<j>, tau<j>, "
        "i<j>, dq_des<j>, q_des<j>, tau_j<j>, temp<j>, contact)");
  CHECK(map_error(kFormat + "columns:\n  dq1: {column: 8, offset: 1}\n") ==
        "m.yaml:3:20: key 'columns.dq1.offset': unknown key (allowed: column, scale)");
  CHECK(map_error(kFormat + "header: false\ncolumns:\n  t: Time\n") ==
        "m.yaml:4:6: key 'columns.t': the map says 'header: false', so columns must be 1-based "
        "indices, got the name 'Time'");
  CHECK(map_error(kFormat + "columns:\n  t: 0\n") ==
        "m.yaml:3:6: key 'columns.t': a column index must be an integer >= 1, got '0'");
  CHECK(map_error(kFormat + "columns:\n  t: 2.5\n") ==
        "m.yaml:3:6: key 'columns.t': a column index must be an integer >= 1, got '2.5'");
  CHECK(map_error(kFormat + "columns:\n  t: {column: 1, scale: 0}\n") ==
        "m.yaml:3:25: key 'columns.t.scale': expected a finite, non-zero number, got '0'");
  CHECK(map_error(kFormat + "columns:\n  t: {column: 1, scale: fast}\n") ==
        "m.yaml:3:25: key 'columns.t.scale': expected a finite, non-zero number, got 'fast'");
  CHECK(map_error(kFormat + "columns:\n  t: {scale: 2}\n") ==
        "m.yaml:3:6: key 'columns.t.column': missing");
  CHECK(map_error(kFormat + "columns:\n  t: [1, 2]\n") ==
        "m.yaml:3:6: key 'columns.t': expected their header name or a 1-based column index");
  CHECK(map_error(kFormat + "columns:\n  q1: 2\n  q1: 3\n") ==
        "m.yaml:4:3: key 'columns.q1': duplicate key");
  CHECK(map_error("columns:\n  t: 1\n") ==
        "m.yaml:1:1: key 'format': missing (expected 'ident-columns/1')");
  CHECK(map_error("format: ident-columns/2\ncolumns:\n  t: 1\n") ==
        "m.yaml:1:9: key 'format': expected 'ident-columns/1', got 'ident-columns/2'");
  CHECK(map_error(kFormat + "header: maybe\ncolumns:\n  t: 1\n") ==
        "m.yaml:2:9: key 'header': expected true or false, got 'maybe'");
  CHECK(map_error(kFormat) == "m.yaml:1:1: key 'columns': missing");
  CHECK(map_error(kFormat + "columns: 3\n") ==
        "m.yaml:2:10: key 'columns': expected a mapping of our column names to theirs");
  CHECK(map_error("") == "m.yaml:1:1: empty column map");
  CHECK(map_error(kFormat + "columns:\n  t: [1\n") ==
        "m.yaml:4:1: YAML syntax error: end of sequence flow not found");
}

TEST_CASE("load_column_map reads a file and names it in errors", "[io]") {
  const auto dir = test::scratch_dir("io_map_file");
  const std::string path = (dir / "cols.yaml").string();
  std::ofstream(path) << kFormat << "columns:\n  t: 1\n  qq1: 2\n";
  CHECK_THROWS_MATCHES(load_column_map(path), InputError,
                       Catch::Message(path + ":4:3: key 'columns.qq1': unknown column name (ours "
                                             "are t, q<j>, dq<j>, tau<j>, i<j>, dq_des<j>, "
                                             "q_des<j>, tau_j<j>, temp<j>, contact)"));
  CHECK_THROWS_MATCHES(load_column_map(path + ".none"), InputError,
                       Catch::Message(path + ".none: no such file"));
}
