#include "ident/sim/trajectory_file.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <vector>

#include "ident/core/error.hpp"

namespace ident::sim {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  for (const char c : line) {
    if (c == ',') {
      out.push_back(cell);
      cell.clear();
    } else if (c != '\r' && c != ' ' && c != '\t') {
      cell += c;
    }
  }
  out.push_back(cell);
  return out;
}

// Column of the header: 0 = t, else (kind, joint) with kind 0 q, 1 dq, 2 ddq and joint 1-based.
struct Column {
  int kind = -1;
  int joint = 0;
};

bool parse_column(const std::string& name, Column& c) {
  if (name == "t") {
    c = {-1, 0};
    return true;
  }
  std::size_t digits = name.size();
  while (digits > 0 && name[digits - 1] >= '0' && name[digits - 1] <= '9') --digits;
  if (digits == name.size() || name[digits] == '0' || name.size() - digits > 3) return false;
  const std::string stem = name.substr(0, digits);
  c.kind = stem == "q" ? 0 : stem == "dq" ? 1 : stem == "ddq" ? 2 : -2;
  c.joint = std::atoi(name.c_str() + digits);
  return c.kind >= 0;
}

[[noreturn]] void fail(const std::string& path, std::size_t line, const std::string& what) {
  throw_input_error(path, line, 0, what);
}

// The checks on values, then the sampled trajectory. Row k is on line (*lines)[k], or k + 2.
Trajectory checked_trajectory(const std::string& what, const RobotModel& model,
                              const Eigen::VectorXd& t, const Eigen::MatrixXd& q,
                              const Eigen::MatrixXd& dq, const Eigen::MatrixXd& ddq,
                              const std::vector<std::size_t>* lines) {
  const int n = model.dof();
  const Eigen::Index k_rows = t.size();
  if (q.rows() != n || dq.rows() != n || ddq.rows() != n)
    fail(what, 0, fmt::format("the trajectory has {} joints, the robot has {}", q.rows(), n));
  if (k_rows < 2) fail(what, 0, fmt::format("expected at least 2 rows, got {}", k_rows));
  static const char* kNames[] = {"q", "dq", "ddq"};
  for (Eigen::Index k = 0; k < k_rows; ++k) {
    const std::size_t line =
        lines ? (*lines)[static_cast<std::size_t>(k)] : static_cast<std::size_t>(k) + 2;
    if (!std::isfinite(t[k])) fail(what, line, "field 't': not a finite number");
    for (int m = 0; m < 3; ++m) {
      const Eigen::MatrixXd& v = m == 0 ? q : m == 1 ? dq : ddq;
      for (int j = 0; j < n; ++j)
        if (!std::isfinite(v(j, k)))
          fail(what, line, fmt::format("field '{}{}': not a finite number", kNames[m], j + 1));
    }
    if (k > 0) {
      const double dt = t[k] - t[k - 1];
      if (!(dt > 0.0))
        fail(what, line,
             fmt::format("field 't': {:.9g} s does not increase (previous row {:.9g} s)", t[k],
                         t[k - 1]));
      if (dt > kMaxTrajectoryRowSpacing)
        fail(what, line,
             fmt::format("field 't': {:.6g} s after the previous row (rate {:.3g} Hz); rows must "
                         "be at most {:g} s apart",
                         dt, 1.0 / dt, kMaxTrajectoryRowSpacing));
    }
    for (int j = 0; j < n; ++j) {
      const BodyInfo& b = model.bodies()[static_cast<std::size_t>(j)];
      if ((b.lower && q(j, k) < *b.lower) || (b.upper && q(j, k) > *b.upper))
        fail(what, line,
             fmt::format("field 'q{}': {:.6g} rad is outside the range [{:.6g}, {:.6g}] of joint "
                         "'{}'",
                         j + 1, q(j, k), b.lower.value_or(-INFINITY), b.upper.value_or(INFINITY),
                         b.joint));
      if (b.velocity_limit && std::abs(dq(j, k)) > *b.velocity_limit)
        fail(what, line,
             fmt::format("field 'dq{}': |{:.6g}| rad/s is above the velocity limit {:.6g} rad/s "
                         "of joint '{}'",
                         j + 1, dq(j, k), *b.velocity_limit, b.joint));
    }
  }
  Trajectory tr(q.col(0));
  tr.sampled(t, q, dq, ddq);
  return tr;
}

}  // namespace

Trajectory trajectory_from_samples(const std::string& what, const RobotModel& model,
                                   const Eigen::VectorXd& t, const Eigen::MatrixXd& q,
                                   const Eigen::MatrixXd& dq, const Eigen::MatrixXd& ddq) {
  return checked_trajectory(what, model, t, q, dq, ddq, nullptr);
}

Trajectory read_trajectory_csv(const std::string& path, const RobotModel& model) {
  std::ifstream in(path);
  if (!in) fail(path, 0, "cannot open");
  const int n = model.dof();
  std::string line;
  std::size_t line_no = 0;
  // The header (comment lines starting with '#' are skipped everywhere).
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line[0] == '#') continue;
    header = split(line);
    break;
  }
  if (header.empty()) fail(path, 0, "empty file (expected the header t,q1..qn,dq1..dqn,...)");
  const std::size_t header_line = line_no;
  std::vector<Column> cols(header.size());
  std::map<std::string, std::size_t> seen;
  int max_joint = 0;
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (!parse_column(header[c], cols[c]))
      fail(path, header_line,
           fmt::format("column '{}': expected t, q<j>, dq<j> or ddq<j>", header[c]));
    if (!seen.emplace(header[c], c).second)
      fail(path, header_line, fmt::format("column '{}' appears twice", header[c]));
    max_joint = std::max(max_joint, cols[c].joint);
  }
  if (max_joint != n)
    fail(path, header_line,
         fmt::format("header has {} joints (q1..q{}), the robot has {}", max_joint, max_joint, n));
  if (!seen.count("t")) fail(path, header_line, "header has no column 't'");
  static const char* kNames[] = {"q", "dq", "ddq"};
  for (int m = 0; m < 3; ++m)
    for (int j = 1; j <= n; ++j)
      if (!seen.count(fmt::format("{}{}", kNames[m], j)))
        fail(path, header_line, fmt::format("header has no column '{}{}'", kNames[m], j));

  std::vector<double> t;
  std::vector<double> values;  // row-major, 3n per row: q, dq, ddq
  std::vector<std::size_t> lines;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r" || line[0] == '#') continue;
    const std::vector<std::string> cells = split(line);
    if (cells.size() != header.size())
      fail(path, line_no, fmt::format("expected {} fields, got {}", header.size(), cells.size()));
    const std::size_t base = values.size();
    values.resize(base + 3 * static_cast<std::size_t>(n));
    for (std::size_t c = 0; c < cells.size(); ++c) {
      char* end = nullptr;
      errno = 0;
      const double x = std::strtod(cells[c].c_str(), &end);
      if (cells[c].empty() || *end != '\0' || !std::isfinite(x))
        fail(path, line_no,
             fmt::format("field '{}': expected a finite number, got '{}'", header[c], cells[c]));
      if (cols[c].kind < 0)
        t.push_back(x);
      else
        values[base + static_cast<std::size_t>(cols[c].kind * n + cols[c].joint - 1)] = x;
    }
    lines.push_back(line_no);
  }
  const Eigen::Index k_rows = static_cast<Eigen::Index>(t.size());
  if (k_rows < 2) fail(path, line_no, fmt::format("expected at least 2 rows, got {}", k_rows));
  Eigen::VectorXd tv(k_rows);
  Eigen::MatrixXd q(n, k_rows), dq(n, k_rows), ddq(n, k_rows);
  for (Eigen::Index k = 0; k < k_rows; ++k) {
    tv[k] = t[static_cast<std::size_t>(k)];
    for (int j = 0; j < n; ++j) {
      const std::size_t b = static_cast<std::size_t>(k) * 3 * static_cast<std::size_t>(n);
      q(j, k) = values[b + static_cast<std::size_t>(j)];
      dq(j, k) = values[b + static_cast<std::size_t>(n + j)];
      ddq(j, k) = values[b + static_cast<std::size_t>(2 * n + j)];
    }
  }
  return checked_trajectory(path, model, tv, q, dq, ddq, &lines);
}

}  // namespace ident::sim
