// read_log on bad input: every error is one InputError line "path:line:column: what", naming our
// column and theirs. Each message is checked whole.
#include <fmt/format.h>

#include <catch2/catch.hpp>
#include <fstream>

#include "../support/paths.hpp"
#include "ident/core/error.hpp"
#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"

using namespace ident;

namespace {

std::string error_of(const std::string& path, const LogOptions& opts) {
  try {
    (void)read_log(path, opts);
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no InputError>";
}

struct Fixture {
  std::filesystem::path dir = test::scratch_dir("io_errors");
  int counter = 0;
  std::string file(const std::string& text) {
    const auto p = dir / ("log" + std::to_string(++counter) + ".csv");
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
  // The message for `text` read as a 2-joint log (with `opts` otherwise), the file's path
  // replaced by "LOG".
  std::string error(const std::string& text, LogOptions opts = {}) {
    path = file(text);
    if (opts.n_joints == 0) opts.n_joints = 2;
    std::string message = error_of(path, opts);
    if (message.rfind(path, 0) == 0) message.replace(0, path.size(), "LOG");
    return message;
  }
  std::string path;  // of the last file
};

const std::string kHeader = "t,q1,q2,tau1,tau2\n";

}  // namespace

TEST_CASE("read_log errors: empty, header only, no header", "[io]") {
  Fixture f;
  CHECK(f.error("") == "LOG:1:1: empty file");
  CHECK(f.error("\n\n  \n") == "LOG:3:1: empty file (no header, no data rows)");
  CHECK(f.error("# a\n# b\n") == "LOG:2:1: no header line (only comments)");
  CHECK(f.error(kHeader) == "LOG:1:1: header only, no data rows");
  CHECK(f.error("# c\n" + kHeader + "\n# d\n\n") == "LOG:2:1: header only, no data rows");
  LogOptions skip;
  skip.skip_rows = 2;
  CHECK(f.error(kHeader + "0,1,2,3,4\n0.1,1,2,3,4\n", skip) ==
        "LOG:1:1: header only, no data rows (all 2 were skipped by skip_rows)");
  LogOptions two;
  two.n_joints = 2;
  CHECK(error_of(f.dir.string() + "/missing.csv", two) ==
        f.dir.string() + "/missing.csv: cannot open: No such file or directory");
}

TEST_CASE("read_log errors: ragged rows", "[io]") {
  Fixture f;
  CHECK(f.error(kHeader + "0,1,2,3,4\n0.1,1,2,3\n") ==
        "LOG:3:10: ragged row: 4 fields, expected 5 (as the header at line 1)");
  CHECK(f.error(kHeader + "0,1,2,3,4\r\n0.1,1,2,3,4,5\r\n") ==
        "LOG:3:13: ragged row: 6 fields, expected 5 (as the header at line 1)");
}

TEST_CASE("read_log errors: bad cells", "[io]") {
  Fixture f;
  const std::string row1 = "0,1,2,3,4\n";
  CHECK(f.error(kHeader + row1 + "0.1,1,abc,3,4\n") ==
        "LOG:3:7: q2 (field 3): cannot parse 'abc' as a number");
  CHECK(f.error(kHeader + row1 + "0.1,1,  1.5x ,3,4\n") ==
        "LOG:3:9: q2 (field 3): cannot parse '1.5x' as a number");
  CHECK(f.error(kHeader + row1 + "0.1,1,,3,4\n") == "LOG:3:7: q2 (field 3): empty cell");
  CHECK(f.error(kHeader + row1 + "0.1,1,2,+-3,4\n") ==
        "LOG:3:9: tau1 (field 4): cannot parse '+-3' as a number");
  CHECK(f.error(kHeader + row1 + "0.1,1,2,3,1e999\n") ==
        "LOG:3:11: tau2 (field 5): '1e999' is out of the range of a double");
  CHECK(f.error(kHeader + row1 + "0.1,1,nan,3,4\n") ==
        "LOG:3:7: q2 (field 3) is 'nan' (not a finite number); allow_nan (--allow-nan) "
        "drops such rows");
  CHECK(f.error(kHeader + row1 + "0.1,1,2,3,-Inf\n") ==
        "LOG:3:11: tau2 (field 5) is '-Inf' (not a finite number); allow_nan (--allow-nan) "
        "drops such rows");
  // Non-numeric cells stay errors with allow_nan.
  LogOptions nan_ok;
  nan_ok.allow_nan = true;
  CHECK(f.error(kHeader + row1 + "0.1,x,2,3,4\n", nan_ok) ==
        "LOG:3:5: q1 (field 2): cannot parse 'x' as a number");
  CHECK(f.error(kHeader + "0,nan,2,3,4\n0.1,1,2,3,inf\n", nan_ok) ==
        "LOG:2:1: no data rows left: all 2 rows were dropped (this one: NaN/inf cell)");
}

TEST_CASE("read_log errors: junk values beyond the plausibility limits", "[io]") {
  Fixture f;
  CHECK(f.error(kHeader + "0,1,2,3,4\n0.1,253,2,3,4\n") ==
        "LOG:3:5: q1 (field 2) = 253 is not plausible (|q| > 100 rad): the row looks like "
        "junk; drop_invalid_rows (--drop-invalid-rows) drops such rows");
  CHECK(f.error(kHeader + "0,1,2,3,-1.6e184\n") ==
        "LOG:2:9: tau2 (field 5) = -1.6e+184 is not plausible (|tau| > 100000 N·m): the row "
        "looks like junk; drop_invalid_rows (--drop-invalid-rows) drops such rows");
  LogOptions wide;
  wide.limits.q = 1000.0;
  f.path = f.file(kHeader + "0,1,2,3,4\n0.1,253,2,3,4\n");
  wide.n_joints = 2;
  CHECK(read_log(f.path, wide).q(0, 1) == 253.0);
}

TEST_CASE("read_log errors: time not strictly increasing", "[io]") {
  Fixture f;
  CHECK(f.error(kHeader + "0,1,2,3,4\n0.2,1,2,3,4\n0.1,1,2,3,4\n") ==
        "LOG:4:1: time not strictly increasing: t (field 1) = 0.1 here, after t = 0.2 at "
        "line 3; drop_invalid_rows (--drop-invalid-rows) drops such rows");
  CHECK(f.error("q1,q2,tau1,tau2, t\n1,2,3,4, 0.2\n# c\n1,2,3,4,  0.2\n") ==
        "LOG:4:11: duplicate timestamp: t (field 5) = 0.2 here and at line 2; "
        "drop_invalid_rows (--drop-invalid-rows) drops such rows");
}

TEST_CASE("read_log errors: with drop_invalid_rows", "[io]") {
  Fixture f;
  LogOptions drop;
  drop.drop_invalid_rows = true;
  // Non-numeric cells, NaN (without allow_nan) and ragged rows are still errors.
  CHECK(f.error(kHeader + "0,1,2,3,4\n0.1,x,2,3,4\n0.2,1,2,3,4\n", drop) ==
        "LOG:3:5: q1 (field 2): cannot parse 'x' as a number");
  CHECK(f.error(kHeader + "0,1,2,3,4\n0.1,nan,2,3,4\n0.2,1,2,3,4\n", drop) ==
        "LOG:3:5: q1 (field 2) is 'nan' (not a finite number); allow_nan (--allow-nan) drops "
        "such rows");
  CHECK(f.error(kHeader + "0,1,2,3,4\n0.1,1,2,3\n0.2,1,2,3,4\n", drop) ==
        "LOG:3:10: ragged row: 4 fields, expected 5 (as the header at line 1)");
  // Every row dropped.
  CHECK(f.error(kHeader + "0,253,2,3,4\n0.1,1,2,3,1e999\n", drop) ==
        "LOG:2:1: no data rows left: all 2 rows were dropped (this one: implausible value)");
  // A clock that goes back for good: more than kMaxTimeOrderRun rows behind the last kept one.
  std::string text = kHeader + "10,1,2,3,4\n";
  for (std::size_t k = 0; k <= kMaxTimeOrderRun; ++k) {
    text += fmt::format("{},1,2,3,4\n", 0.01 * static_cast<double>(k));
  }
  CHECK(f.error(text, drop) ==
        "LOG:3:1: time not strictly increasing: t = 0 here, after t = 10 at line 2, and still "
        "not past it 100 rows later: the clock was reset, or line 2 is junk "
        "(drop_invalid_rows drops only up to 100 such rows in a row)");
}

TEST_CASE("read_log errors: a short or cut row that is not the file's last line", "[io]") {
  Fixture f;
  // With a line end it is complete as written: an error, not an incomplete last line.
  CHECK(f.error(kHeader + "0,1,2,3,4\n0.1,1,2\n") ==
        "LOG:3:8: ragged row: 3 fields, expected 5 (as the header at line 1)");
  CHECK(f.error(kHeader + "0,1,2,3,4\n0.1,1,2,3,4.5e\n") ==
        "LOG:3:11: tau2 (field 5): cannot parse '4.5e' as a number");
  // Only one line, and it is cut.
  CHECK(f.error(kHeader + "0,1,2") ==
        "LOG:2:1: no data rows left: all 1 rows were dropped (this one: incomplete last line)");
}

TEST_CASE("read_log errors: missing, extra, duplicate and mixed columns", "[io]") {
  Fixture f;
  const std::string row = "0,1,2,3,4\n0.1,1,2,3,4\n";
  CHECK(f.error("time,q1,q2,tau1,tau2\n" + row) == "LOG:1:1: missing required column 't'");
  CHECK(f.error("t,q1,tau1,tau2,x\n" + row) ==
        "LOG:1:1: missing required column(s) q2 (the robot has 2 joints)");
  CHECK(f.error("t,q1,q2,x,y\n" + row) ==
        "LOG:1:1: missing required columns tau1..tau2 (drive torque, N·m) or i1..i2 (motor "
        "current, A)");
  CHECK(f.error("t,q1,q2,tau1,x\n" + row) ==
        "LOG:1:1: missing required column(s) tau2 (the robot has 2 joints)");
  CHECK(f.error("t,q1,q2,tau1,i2\n" + row) ==
        "LOG:1:1: both drive torques tau<j> and motor currents i<j> are present: give one of "
        "the two (a column map chooses)");
  CHECK(f.error("t,q1,q2,dq1,tau1,tau2\n0,1,2,3,4,5\n") ==
        "LOG:1:1: dq<j> columns are given for some joints only: missing dq2 (give all 2 or "
        "none)");
  CHECK(f.error("t,q1,q2,q3,tau1,tau2\n0,1,2,3,4,5\n") ==
        "LOG:1:9: column 'q3' (field 4) is for joint 3, but the robot has 2 joints");
  CHECK(f.error("t,q1,q2,q1,tau1,tau2\n0,1,2,3,4,5\n") ==
        "LOG:1:9: column 'q1' appears twice in the header (fields 2 and 4)");
  LogOptions six;
  six.n_joints = 6;
  CHECK(f.error("t,q1,q2,q3,q4,q5,tau1,tau2,tau3,tau4,tau5,tau6\n0,1,2,3,4,5,6,7,8,9,10,11\n",
                six) == "LOG:1:1: missing required column(s) q6 (the robot has 6 joints)");
  // A log without a header, read without a column map.
  CHECK(f.error(row) ==
        "LOG:1:1: missing required column 't'; line 1 looks like data: a "
        "log without a header needs a column map with 'header: false'");
}

TEST_CASE("read_log errors: currents without a drive gain, too few samples to differentiate",
          "[io]") {
  Fixture f;
  LogOptions gain;
  gain.n_joints = 2;
  gain.current_gain = Eigen::Vector2d(1.0, std::numeric_limits<double>::quiet_NaN());
  CHECK(f.error("t,q1,q2,i1,i2\n0,1,2,3,4\n", gain) ==
        "LOG:1:12: i2 (field 5) is a motor current, but the drive gain of joint 2 "
        "(gear_ratio * torque_constant, N·m/A) is not known");
  CHECK(f.error("t,q1,q2,i1,i2\n0,1,2,3,4\n") ==
        "LOG:1:9: i1 (field 4) is a motor current, but the drive gain of joint 1 "
        "(gear_ratio * torque_constant, N·m/A) is not known");
  CHECK(f.error(kHeader + "\n0,1,2,3,4\n") ==
        "LOG:3:1: dq must be differentiated from q (the log has no dq columns), which needs "
        "at least 2 samples; the log has 1");
}

TEST_CASE("read_log errors that involve a column map", "[io]") {
  Fixture f;
  const std::string headerless =
      "format: ident-columns/1\nheader: false\ncolumns:\n  t: 1\n  q1: 2\n  q2: 3\n  tau1: 4\n"
      "  tau2: 9\n";
  const ColumnMap beyond = parse_column_map(headerless, "m.yaml");
  LogOptions opts;
  opts.n_joints = 2;
  opts.columns = &beyond;
  CHECK(f.error("0.1,1,2,3,4\n0.2,1,2,3,4\n", opts) ==
        "LOG:1:12: the column map (m.yaml:8:9) reads tau2 from field 9, but the row has "
        "only 5 fields");
  // Headerless: a short row is ragged against the first data row.
  const ColumnMap ok = parse_column_map(
      "format: ident-columns/1\nheader: false\ncolumns: {t: 1, q1: 2, q2: 3, tau1: 4, tau2: 5}\n",
      "m.yaml");
  opts.columns = &ok;
  CHECK(f.error("0.1,1,2,3,4\n0.2,1,2,3\n", opts) ==
        "LOG:2:10: ragged row: 4 fields, expected 5 (as the first data row at line 1)");
  CHECK(f.error("0.1,1,2,3,4\n0.2,1,2,3,x\n", opts) ==
        "LOG:2:11: tau2 (field 5): cannot parse 'x' as a number");

  // With a header: names resolved against it, messages name their column too.
  const std::string named =
      "format: ident-columns/1\n"
      "columns:\n"
      "  t: Time\n"
      "  q1: Pos1\n"
      "  q2: Pos2\n"
      "  tau1: Torque1\n";
  const ColumnMap by_name = parse_column_map(named + "  tau2: Torque2\n", "m.yaml");
  opts.columns = &by_name;
  CHECK(f.error("Time,Pos1,Pos2,Torque1,Trq2\n0,1,2,3,4\n", opts) ==
        "LOG:1:1: no column 'Torque2' in the header (the column map m.yaml:7:9 reads tau2 "
        "from it)");
  CHECK(f.error("Time,Pos1,Pos2,Torque1,Torque2\n0,x,2,3,4\n", opts) ==
        "LOG:2:3: q1 (field 2 'Pos1'): cannot parse 'x' as a number");
  CHECK(f.error("Time,Pos1,Pos1,Torque1,Torque2\n0,1,2,3,4\n", opts) ==
        "LOG:1:11: column 'Pos1' (read as q1 by the column map m.yaml:4:7) appears twice "
        "in the header (fields 2 and 3)");
  const ColumnMap by_index = parse_column_map(named + "  tau2: 9\n", "m.yaml");
  opts.columns = &by_index;
  CHECK(f.error("Time,Pos1,Pos2,Torque1,Torque2\n0,1,2,3,4\n", opts) ==
        "LOG:1:1: the column map (m.yaml:7:9) reads tau2 from field 9, but the header has "
        "only 5 fields");
  const ColumnMap extra = parse_column_map(named + "  tau2: Torque2\n  q3: Pos3\n", "m.yaml");
  opts.columns = &extra;
  CHECK(f.error("Time,Pos1,Pos2,Torque1,Torque2,Pos3\n0,1,2,3,4,5\n", opts) ==
        "m.yaml:8:7: key 'columns.q3': joint 3, but the robot has 2 joints");
  const ColumnMap missing = parse_column_map(
      "format: ident-columns/1\ncolumns:\n  t: Time\n  q1: Pos1\n  tau1: Torque1\n"
      "  tau2: Torque2\n",
      "m.yaml");
  opts.columns = &missing;
  CHECK(f.error("Time,Pos1,Pos2,Torque1,Torque2\n0,1,2,3,4\n", opts) ==
        "m.yaml:2:1: key 'columns': missing required column(s) q2 (the robot has 2 joints)");
}

TEST_CASE("read_log: API misuse is std::invalid_argument, not InputError", "[io]") {
  Fixture f;
  const std::string path = f.file(kHeader + "0,1,2,3,4\n0.1,1,2,3,4\n");
  CHECK_THROWS_MATCHES(read_log(path, LogOptions{}), std::invalid_argument,
                       Catch::Message("read_log: n_joints must be >= 1, got 0"));
  LogOptions opts;
  opts.n_joints = 2;
  opts.current_gain = Eigen::Vector3d(1, 2, 3);
  CHECK_THROWS_MATCHES(read_log(path, opts), std::invalid_argument,
                       Catch::Message("read_log: current_gain (one per joint): expected 2, got 3"));
}

// Offline readers are linear in their input, header width included (splitting the header used to
// be quadratic in its field count: 5 s at 100k fields). No time is asserted: a 2M-field header
// must simply be rejected, and ctest's timeout catches a regression.
TEST_CASE("read_log errors: an absurdly wide header or first row fails at once", "[io]") {
  Fixture f;
  std::string wide;  // 2M fields, ~17 MB: a binary file or a transposed export
  wide.reserve(18u << 20);
  for (int k = 0; k < 2000000; ++k) wide += fmt::format("c{},", k);
  wide.back() = '\n';
  CHECK(f.error(wide + "0\n") ==
        "LOG:1:1: the header has 2000000 fields, more than the 100000 a log may have (a binary "
        "file, or a transposed export?)");
  std::string row(2 * 2000000, '0');  // "0,0,...,0"
  for (std::size_t k = 1; k < row.size(); k += 2) row[k] = ',';
  row.back() = '\n';
  const ColumnMap no_header = parse_column_map(
      "format: ident-columns/1\nheader: false\ncolumns: {t: 1, q1: 2, q2: 3, tau1: 4, tau2: 5}\n",
      "m.yaml");
  LogOptions opts;
  opts.columns = &no_header;
  CHECK(f.error("# one row\n" + row, opts) ==
        "LOG:2:1: the first data row has 2000000 fields, more than the 100000 a log may have (a "
        "binary file, or a transposed export?)");
}

TEST_CASE("read_log: a header of kMaxLogFields fields is read, with character columns", "[io]") {
  Fixture f;
  // kMaxLogFields - 6 ignored names with a 2-byte character each, then ours and a duplicate q1.
  std::string header;
  std::size_t chars = 0;  // characters before the duplicate
  for (std::size_t k = 0; k + 6 < kMaxLogFields; ++k) {
    const std::string name = fmt::format("\xC3\xA9{},", k);  // "é<k>,"
    header += name;
    chars += name.size() - 1;
  }
  header += "t,q1,q2,tau1,tau2,";
  chars += 18;
  std::string row;
  for (std::size_t k = 0; k + 1 < kMaxLogFields; ++k) row += "1,";
  CHECK(f.error(header + "q1\n" + row + "1\n") ==
        fmt::format("LOG:1:{}: column 'q1' appears twice in the header (fields {} and {})",
                    chars + 1, kMaxLogFields - 4, kMaxLogFields));
  // Two rows of ones, but t (field kMaxLogFields - 5) = 1, 2.
  std::string ok = header + "x\n";
  for (int r = 0; r < 2; ++r) {
    std::string line = row + "0\n";
    line[2 * (kMaxLogFields - 6)] = static_cast<char>('1' + r);
    ok += line;
  }
  LogOptions opts;
  opts.n_joints = 2;
  const Log log = read_log(f.file(ok), opts);
  REQUIRE(log.t.size() == 2);
  CHECK(log.t[0] == 1.0);
  CHECK(log.t[1] == 2.0);
  CHECK(log.q(0, 1) == 1.0);
}
