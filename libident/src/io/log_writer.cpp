#include "ident/io/log_writer.hpp"

#include <charconv>
#include <map>

#include "ident/core/atomic_file.hpp"
#include "ident/core/error.hpp"
#include "ident/io/column_names.hpp"

namespace ident {

namespace {

void check_matrix(const char* what, const Eigen::MatrixXd& m, int n, std::size_t samples) {
  if (m.rows() != n) throw_size_mismatch(std::string("write_log: rows of ") + what, n, m.rows());
  if (static_cast<std::size_t>(m.cols()) != samples) {
    throw_size_mismatch(std::string("write_log: columns (samples) of ") + what, samples, m.cols());
  }
}

// One comment line; line breaks inside a comment would end it, so they become spaces.
void append_comment(std::string& out, std::string_view text) {
  out += "# ";
  for (char c : text) out += (c == '\n' || c == '\r') ? ' ' : c;
  out += '\n';
}

// Shortest decimal form that reads back to the same double (std::to_chars without precision).
inline void append_number(std::string& out, double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
}

}  // namespace

void write_log(const std::string& path, const Log& log) {
  const int n = log.n_joints;
  if (n < 1)
    throw std::invalid_argument("write_log: n_joints must be >= 1, got " + std::to_string(n));
  const std::size_t N = log.t.size();
  check_matrix("q", log.q, n, N);
  check_matrix("dq", log.dq, n, N);
  check_matrix("tau", log.tau, n, N);
  if (log.has_dq_des) check_matrix("dq_des", log.dq_des, n, N);
  if (log.has_q_des) check_matrix("q_des", log.q_des, n, N);
  if (log.has_tau_j) check_matrix("tau_j", log.tau_j, n, N);
  if (log.has_temperature) check_matrix("temperature", log.temperature, n, N);
  const bool has_contact = !log.contact.empty();
  if (has_contact && log.contact.size() != N) {
    throw_size_mismatch("write_log: contact (one per sample)", N, log.contact.size());
  }

  std::string out;
  const std::size_t per_row = 3 + (log.has_dq_des ? 1 : 0) + (log.has_q_des ? 1 : 0) +
                              (log.has_tau_j ? 1 : 0) + (log.has_temperature ? 1 : 0);
  out.reserve(256 + N * (static_cast<std::size_t>(n) * per_row + 2) * 14);

  // Comments, then metadata that no comment already carries ("key: value" as read_log parses it).
  std::map<std::string, std::string> carried;
  for (const std::string& c : log.comments) {
    append_comment(out, c);
    std::string key;
    std::string value;
    if (parse_metadata_comment(c, key, value)) carried[key] = std::move(value);
  }
  for (const auto& [key, value] : log.metadata) {
    const auto it = carried.find(key);
    if (it != carried.end() && it->second == value) continue;
    append_comment(out, key + ": " + value);  // written last, so it wins when read back
  }

  // Header.
  std::vector<std::pair<const Eigen::MatrixXd*, ColumnKind>> blocks{
      {&log.q, ColumnKind::kQ}, {&log.dq, ColumnKind::kDq}, {&log.tau, ColumnKind::kTau}};
  if (log.has_dq_des) blocks.emplace_back(&log.dq_des, ColumnKind::kDqDes);
  if (log.has_q_des) blocks.emplace_back(&log.q_des, ColumnKind::kQDes);
  if (log.has_tau_j) blocks.emplace_back(&log.tau_j, ColumnKind::kTauJ);
  if (log.has_temperature) blocks.emplace_back(&log.temperature, ColumnKind::kTemp);
  out += 't';
  for (const auto& [m, kind] : blocks) {
    for (int j = 1; j <= n; ++j) {
      out += ',';
      out += column_name(kind, j);
    }
  }
  if (has_contact) out += ",contact";
  out += '\n';

  // Rows.
  for (std::size_t k = 0; k < N; ++k) {
    append_number(out, log.t[k]);
    const Eigen::Index col = static_cast<Eigen::Index>(k);
    for (const auto& [m, kind] : blocks) {
      const double* v = m->data() + col * n;
      for (int j = 0; j < n; ++j) {
        out += ',';
        append_number(out, v[j]);
      }
    }
    if (has_contact) {
      out += ',';
      append_number(out, log.contact[k]);
    }
    out += '\n';
  }
  write_file_atomically(path, out);
}

}  // namespace ident
