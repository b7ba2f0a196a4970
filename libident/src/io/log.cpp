#include "ident/io/log.hpp"

#include <algorithm>
#include <cctype>
#include <limits>
#include <stdexcept>

#include "ident/core/error.hpp"

namespace ident {

std::string_view to_string(DropReason reason) {
  switch (reason) {
    case DropReason::kNonFinite:
      return "NaN/inf cell";
    case DropReason::kImplausible:
      return "implausible value";
    case DropReason::kTimeOrder:
      return "time not increasing";
    case DropReason::kPositionJump:
      return "position jump";
    case DropReason::kIncomplete:
      return "incomplete last line";
  }
  return "?";
}

bool parse_metadata_comment(std::string_view comment, std::string& key, std::string& value) {
  auto is_key_char = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '.' || c == '-';
  };
  if (comment.empty() || std::isalpha(static_cast<unsigned char>(comment[0])) == 0) return false;
  std::size_t k = 1;
  while (k < comment.size() && is_key_char(comment[k])) ++k;
  if (k == comment.size() || comment[k] != ':') return false;
  std::size_t b = k + 1;
  std::size_t e = comment.size();
  while (b < e && (comment[b] == ' ' || comment[b] == '\t')) ++b;
  while (e > b && (comment[e - 1] == ' ' || comment[e - 1] == '\t')) --e;
  key.assign(comment.substr(0, k));
  value.assign(comment.substr(b, e - b));
  return true;
}

void update_time_steps(Log& log) {
  const std::vector<double>& t = log.t;
  log.gaps.clear();
  if (t.size() < 2) {
    log.dt_median = log.dt_min = log.dt_max = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  // One scratch vector of the steps, reordered by nth_element for the median; the gaps are then
  // found from t again.
  std::vector<double> dt(t.size() - 1);
  for (std::size_t k = 1; k < t.size(); ++k) dt[k - 1] = t[k] - t[k - 1];
  const auto [lo, hi] = std::minmax_element(dt.begin(), dt.end());
  log.dt_min = *lo;
  log.dt_max = *hi;
  const auto mid = dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2);
  std::nth_element(dt.begin(), mid, dt.end());
  double median = *mid;
  if (dt.size() % 2 == 0) median = 0.5 * (median + *std::max_element(dt.begin(), mid));
  log.dt_median = median;
  const double limit = kGapFactor * median;
  for (std::size_t k = 1; k < t.size(); ++k) {
    const double step = t[k] - t[k - 1];
    if (step > limit) log.gaps.push_back(Gap{k, t[k], step, 0});
  }
}

void differentiate_columns(const std::vector<double>& t, const Eigen::MatrixXd& x, Eigen::Index k0,
                           Eigen::Index nb, Eigen::MatrixXd& dx) {
  const Eigen::Index n = static_cast<Eigen::Index>(t.size());
  if (x.cols() != n)
    throw_size_mismatch("differentiate: columns of x (one per sample)", t.size(), x.cols());
  if (n < 2)
    throw std::invalid_argument("differentiate: needs at least 2 samples, got " +
                                std::to_string(n));
  dx.resize(x.rows(), nb);
  for (Eigen::Index k = k0; k < k0 + nb; ++k) {
    auto out = dx.col(k - k0);
    if (n == 2) {
      const double h = t[1] - t[0];
      out = (x.col(1) - x.col(0)) / h;
    } else if (k == 0) {  // one-sided at the start: nodes t0, t1, t2
      const double h1 = t[1] - t[0];
      const double h2 = t[2] - t[1];
      const double a = -(2.0 * h1 + h2) / (h1 * (h1 + h2));
      const double b = (h1 + h2) / (h1 * h2);
      const double c = -h1 / (h2 * (h1 + h2));
      out = a * x.col(0) + b * x.col(1) + c * x.col(2);
    } else if (k + 1 < n) {
      const auto ku = static_cast<std::size_t>(k);
      const double h1 = t[ku] - t[ku - 1];
      const double h2 = t[ku + 1] - t[ku];
      const double a = -h2 / (h1 * (h1 + h2));
      const double b = (h2 - h1) / (h1 * h2);
      const double c = h1 / (h2 * (h1 + h2));
      out = a * x.col(k - 1) + b * x.col(k) + c * x.col(k + 1);
    } else {  // one-sided at the end: nodes t_{n-3}, t_{n-2}, t_{n-1}
      const auto nu = static_cast<std::size_t>(n);
      const double h1 = t[nu - 2] - t[nu - 3];
      const double h2 = t[nu - 1] - t[nu - 2];
      const double a = h2 / (h1 * (h1 + h2));
      const double b = -(h1 + h2) / (h1 * h2);
      const double c = (h1 + 2.0 * h2) / (h2 * (h1 + h2));
      out = a * x.col(n - 3) + b * x.col(n - 2) + c * x.col(n - 1);
    }
  }
}

Eigen::MatrixXd differentiate(const std::vector<double>& t, const Eigen::MatrixXd& x) {
  Eigen::MatrixXd dx;
  differentiate_columns(t, x, 0, static_cast<Eigen::Index>(t.size()), dx);
  return dx;
}

}  // namespace ident
