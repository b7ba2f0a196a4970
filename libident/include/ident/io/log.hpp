#pragma once
// A trajectory log in memory (docs/formats.md), as read by read_log() or built by a simulator.
//
// Layout: every per-joint quantity is an n×N Eigen matrix (n = n_joints rows, N = samples
// columns), column k = sample k, so one sample's n values are contiguous (Eigen is column-major):
// `log.q.col(k)` is q at t[k]. Units SI: rad, rad/s, N·m, s.

#include <Eigen/Core>
#include <cstddef>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace ident {

/// A time step longer than kGapFactor × the median step: sample `index` arrived `dt` s after
/// sample index-1.
struct Gap {
  std::size_t index = 0;  ///< sample after the gap (>= 1)
  double t = 0.0;         ///< t[index], s
  double dt = 0.0;        ///< t[index] - t[index-1], s
  std::size_t line = 0;   ///< 1-based line of sample `index` in the file; 0 for in-memory logs
};

/// Why read_log() dropped a row (see log_reader.hpp, "Dropped rows").
enum class DropReason {
  kNonFinite,     ///< a NaN/±inf cell (LogOptions::allow_nan)
  kImplausible,   ///< a cell beyond the plausibility limits (LogOptions::drop_invalid_rows)
  kTimeOrder,     ///< t not after the previous kept row (drop_invalid_rows)
  kPositionJump,  ///< q too far from the neighbouring rows for the time between (drop_invalid_rows)
  kIncomplete,    ///< the file's last line, cut short (no line end; always dropped)
};

/// "NaN/inf cell", "implausible value", "time not increasing", "position jump",
/// "incomplete last line".
[[nodiscard]] std::string_view to_string(DropReason reason);

/// A row that read_log() dropped instead of failing.
struct DroppedRow {
  std::size_t line = 0;  ///< 1-based physical line in the file
  std::string field;     ///< our name of the offending cell ("dq3"); "" for kIncomplete
  DropReason reason = DropReason::kNonFinite;
  double value = 0.0;  ///< that cell's value (scaled; ±inf beyond a double's range); 0 for
                       ///< kIncomplete
};

/// A step counts as a gap when dt > kGapFactor * median dt.
inline constexpr double kGapFactor = 1.5;

struct Log {
  std::string path;  ///< where it was read from (empty for an in-memory log)
  int n_joints = 0;  ///< n

  std::vector<double> t;  ///< N sample times, s, strictly increasing
  Eigen::MatrixXd q;      ///< n×N joint positions, rad
  Eigen::MatrixXd dq;     ///< n×N joint velocities, rad/s (see dq_differentiated)
  Eigen::MatrixXd tau;    ///< n×N joint-side drive torque, N·m (see tau_from_current)

  bool has_dq_des = false;
  bool has_q_des = false;
  bool has_tau_j = false;
  bool has_temperature = false;
  Eigen::MatrixXd dq_des;  ///< n×N desired velocity, rad/s; 0×0 unless has_dq_des
  Eigen::MatrixXd q_des;   ///< n×N desired position, rad; 0×0 unless has_q_des
  Eigen::MatrixXd tau_j;   ///< n×N joint torque sensor, N·m; 0×0 unless has_tau_j
  /// n×N joint temperatures (columns temp<j>), °C; 0×0 unless has_temperature. A cell may be NaN
  /// (not measured at that sample): friction is then taken at its reference temperature.
  Eigen::MatrixXd temperature;
  std::vector<double> contact;  ///< N ground-truth contact labels (0/1); empty when absent

  /// True when the log had no dq columns and dq was computed from q by differentiate().
  bool dq_differentiated = false;
  /// True when the log had motor currents i<j> and tau = drive_gain_j * i_j.
  bool tau_from_current = false;

  /// Every `#` comment line, in file order, without the '#' and surrounding blanks.
  std::vector<std::string> comments;
  /// Comments of the form `# key: value` (key: a letter, then letters, digits, '_', '.', '-'),
  /// value trimmed; a later line with the same key wins.
  std::map<std::string, std::string> metadata;

  /// Time-step statistics over the N-1 steps (NaN when N < 2); see update_time_steps().
  double dt_median = 0.0;
  double dt_min = 0.0;
  double dt_max = 0.0;
  std::vector<Gap> gaps;  ///< steps > kGapFactor * dt_median, in time order

  std::vector<DroppedRow> dropped_rows;  ///< rows read_log() dropped, in line order
  std::size_t skipped_rows = 0;          ///< data rows ignored by LogOptions::skip_rows

  [[nodiscard]] std::size_t n_samples() const { return t.size(); }
};

/// Splits a comment (text after '#', trimmed) of the form "key: value" as read_log() does for
/// Log::metadata: key = a letter, then letters, digits, '_', '.', '-', directly followed by ':';
/// value = the rest, trimmed. Returns false (and leaves key, value alone) for any other comment.
bool parse_metadata_comment(std::string_view comment, std::string& key, std::string& value);

/// Recomputes dt_median, dt_min, dt_max and gaps from log.t (Gap::line = 0).
/// For logs built in memory; read_log() fills them itself (with line numbers).
void update_time_steps(Log& log);

/// Time derivative of the rows of `x` (n×N, column k at t[k]) on the non-uniform grid t (N >= 2,
/// strictly increasing); returns n×N.
///
/// Interior samples use the three-point central difference (h1 = t_k - t_{k-1}, h2 = t_{k+1} - t_k)
///   dx_k = [-h2/(h1(h1+h2))] x_{k-1} + [(h2-h1)/(h1 h2)] x_k + [h1/(h2(h1+h2))] x_{k+1},
/// exact for quadratics, truncation error -(h1 h2 / 6) x'''(ξ). The two end samples use the
/// one-sided three-point formulas over the first/last three samples, error (h1 (h1+h2) / 6) x'''
/// (h1 the step next to the end sample); with N = 2 both samples get (x_1 - x_0)/(t_1 - t_0).
/// @throws std::invalid_argument when sizes differ or N < 2.
[[nodiscard]] Eigen::MatrixXd differentiate(const std::vector<double>& t, const Eigen::MatrixXd& x);
/// Columns [k0, k0 + nb) of differentiate(t, x) into dx (resized to x.rows() x nb), the same
/// numbers without the whole matrix. @throws as differentiate.
void differentiate_columns(const std::vector<double>& t, const Eigen::MatrixXd& x, Eigen::Index k0,
                           Eigen::Index nb, Eigen::MatrixXd& dx);

}  // namespace ident
