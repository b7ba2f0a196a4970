#pragma once
// read_log(): the CSV trajectory log of docs/formats.md -> Log.
//
// File format accepted
// - UTF-8 text (a leading BOM is skipped), fields separated by ',', lines ended by "\n" or
//   "\r\n"; the last line may lack its end. Blank lines (only spaces/tabs) are skipped anywhere.
// - Lines whose first non-blank character is '#' are comments, anywhere in the file; all are kept
//   in Log::comments, `# key: value` ones also in Log::metadata.
// - The first other line is the header (unless the column map says `header: false`); header names
//   are trimmed of spaces/tabs and of one pair of surrounding double quotes.
// - Without a column map, the header names are matched exactly against ours (column_names.hpp);
//   other names are ignored. With a map, only its columns are read and every other one is ignored.
// - Every data row must have as many fields as the header (or, with `header: false`, as the first
//   data row). Only the cells that are read are parsed, so junk in ignored columns is harmless.
// - A cell is a decimal floating-point number (std::from_chars general format: "1", "-2.5",
//   "3e-4", ".5"), optionally surrounded by spaces/tabs; one leading '+' is accepted. "nan",
//   "inf" (any case, any sign) parse but are rejected as non-finite (see allow_nan). Empty cells,
//   hex, thousands separators, quotes are errors. Exception: a temp<j> cell may be NaN or empty
//   (kept as NaN, the row is not dropped; see read_log).
// - Scale (from the map) is applied after parsing; then the plausibility limits are checked.
//
// Errors: InputError with one line "path:line:column: what", line the 1-based physical line and
// column the 1-based character column of the offending cell, naming our column and theirs, e.g.
//   "log.csv:12:17: q2 (field 3 'Position2'): cannot parse 'abc' as a number".
// Nothing is returned unless the whole file was read.
//
// Dropped rows (Log::dropped_rows, each with its line, our column name, reason and value):
// - Always: the file's last line when it has no line end and is cut short (fewer fields than the
//   header, or a cell that does not parse, e.g. "-1.2e"): what a recorder killed mid-write leaves.
//   A cut that still leaves a well-formed row cannot be told from a complete one and is kept.
// - allow_nan: rows with a NaN/±inf cell in a column that is read.
// - drop_invalid_rows: rows that cannot be a sample of a real robot, in three ways:
//   1. implausible value: a cell beyond PlausibilityLimits (|q| > 100 rad, |dq| > 100 rad/s,
//      |tau| > 1e5 N·m, |i| > 1e4 A, |temp| > 1000 °C: orders of magnitude past any arm's range,
//      yet far below the 1e180-type numbers uninitialised memory prints as), |dq<j>| > 2 *
//      velocity_limit(j) where that is known, or a number beyond a double's range;
//   2. time not increasing: t not after the previous kept row (a duplicate or a step back);
//      more than kMaxTimeOrderRun such rows in a row are an error (a reset clock, or a junk
//      time stamp far ahead, would otherwise take the rest of the log with it);
//   3. position jump: a joint moved further than 2 * v_max * dt + 0.05 rad from its neighbour
//      (v_max = LogOptions::velocity_limit, or limits.dq where unknown; dt the time between the
//      two rows; 0.05 rad of slack for quantization and time-stamp jitter). The longest run of
//      mutually consistent rows is trusted; from its ends outwards, each row is kept when it is
//      consistent with the last row kept, so isolated junk rows that happen to hold plausible
//      numbers (0, -1.5708, ...) between real samples are dropped too.
//   Without drop_invalid_rows the first such cell or time stamp is an error that names it and
//   the option (position jumps are checked only with the option).
// Junk rows in practice: the UR10e log ur-19_09_27-11_32_02.csv has 19 rows of uninitialised
// memory (lines 2-20: q = 253.0, 1e+184, 0, ...) with a plausible time column; drop_invalid_rows
// drops exactly these (tests/io/test_log_real_data.cpp). skip_rows still ignores a known number
// of leading rows without parsing them.
//
// Performance: the file is mapped whole and parsed in one pass straight into the Log's buffers, no
// allocation per row or cell: ~250-450 MB/s on a 100 MB 6-DoF log (2-core VM, shared)
// (bench/bench_log.cpp, ReadLog_6dof_100MB).

#include <Eigen/Core>
#include <cstddef>
#include <string>

#include "ident/io/column_map.hpp"
#include "ident/io/log.hpp"

namespace ident {

/// |value| above which a cell (after scaling) is taken as junk and rejected. Set a member to
/// +infinity to switch that check off.
struct PlausibilityLimits {
  double q = 100.0;            ///< rad, for q<j> and q_des<j> (16 turns)
  double dq = 100.0;           ///< rad/s, for dq<j> and dq_des<j>
  double tau = 1.0e5;          ///< N·m, for tau<j> and tau_j<j>
  double current = 1.0e4;      ///< A, for i<j> (before the gain)
  double temperature = 1.0e3;  ///< °C, for temp<j> (NaN cells are allowed, see read_log)
};

/// With drop_invalid_rows: more consecutive rows than this whose time is not after the last kept
/// row are an error rather than dropped.
inline constexpr std::size_t kMaxTimeOrderRun = 100;

/// A header (or, without a header, the first data row) with more fields than this is an error:
/// a log has ~7 columns per joint plus a few of its recorder's own; a wider line is a binary file
/// or a transposed export. Checked before the line is split, so such a file fails at once.
inline constexpr std::size_t kMaxLogFields = 100000;

struct LogOptions {
  /// n, the robot's joint count (required, >= 1). q1..qn and tau1..taun (or i1..in) must all be
  /// present; a per-joint column of joint > n is an error.
  int n_joints = 0;
  /// Drive gain per joint, N·m/A (gear_ratio * torque_constant), NaN where unknown. Used only when
  /// the log carries i<j>; then it must be known for every joint. Size n, or empty (= all unknown).
  Eigen::VectorXd current_gain;
  /// Column map (`--columns`), or nullptr for a log whose header uses our names. Not owned.
  const ColumnMap* columns = nullptr;
  /// Drop rows with a NaN/±inf cell in a column that is read (reported in Log::dropped_rows)
  /// instead of failing. Non-numeric cells are errors regardless.
  bool allow_nan = false;
  /// Drop rows with implausible values, non-increasing time or position jumps (see "Dropped
  /// rows" above; reported in Log::dropped_rows) instead of failing.
  bool drop_invalid_rows = false;
  /// v_max per joint, rad/s (the URDF's velocity limits), for the position-jump check of
  /// drop_invalid_rows; size n or empty; NaN or <= 0 where unknown (then limits.dq).
  Eigen::VectorXd velocity_limit;
  /// Ignore this many data rows after the header (not parsed, counted in Log::skipped_rows).
  std::size_t skip_rows = 0;
  PlausibilityLimits limits;
  /// Files of at least this many bytes are read in chunks of at most an eighth of this (between
  /// 4 and 32 MB), each copied into a buffer of the thread that parses it, so that reading a 1.9
  /// GB log holds its matrices and a chunk per thread, not the file as well; on one thread too
  /// (docs/performance.md). If such a file takes the line-by-line pass instead (comments, dropped
  /// rows), that pass drops the pages it has read behind it. Smaller files are cut into a few
  /// chunks per thread, or read line by line on one thread. The result is the same bit for bit
  /// whatever this is.
  std::size_t stream_from_bytes = std::size_t{256} << 20;
};

/// Reads a trajectory log.
///
/// dq: when the log has no dq<j> columns, dq = differentiate(t, q) and dq_differentiated = true
/// (needs >= 2 samples). tau: from tau<j>, or tau(j-1, k) = current_gain(j-1) * i<j> at sample k
/// (tau_from_current).
/// The optional families (dq, dq_des, q_des, tau_j, temp) must be present for all joints or none.
/// Temperatures (temp<j>, Log::temperature): a cell that is NaN ("nan", any case or sign) or
/// empty is kept as NaN (a sensor that drops out; friction is then taken at its reference
/// temperature), with or without allow_nan; ±inf and implausible values are handled as in any
/// other column.
/// Time-step statistics and gaps (dt > kGapFactor * median) are filled in. `contact` is read as
/// any finite number (not checked to be 0/1).
///
/// @pre opts.n_joints >= 1, opts.current_gain.size() and opts.velocity_limit.size() 0 or n_joints
///      (else std::invalid_argument "expected N, got M").
/// @throws InputError "path:line:column: ..." on any bad input: unreadable or empty file, no data
///   rows (or none left after dropping), ragged row (other than an incomplete last line),
///   non-numeric / non-finite / implausible cell, time not strictly increasing or repeated (see
///   allow_nan, drop_invalid_rows), missing/extra/duplicate column, both or mixed tau<j>/i<j>,
///   current without a drive gain, fewer than 2 samples when dq must be differentiated, map index
///   beyond the row, map entry for a joint > n. Errors that lie in the column map are located in
///   the map file.
[[nodiscard]] Log read_log(const std::string& path, const LogOptions& opts);

}  // namespace ident
