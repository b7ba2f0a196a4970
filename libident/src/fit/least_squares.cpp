// Streaming least squares by block Householder QR of [W | y] (header: the method).

#include "ident/fit/least_squares.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "ident/core/error.hpp"

namespace ident {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

StreamingLeastSquares::StreamingLeastSquares(int m, int block_rows)
    : m_(m), block_(block_rows), support_(static_cast<std::size_t>(std::max(m, 0)), 0) {
  if (m < 1)
    throw std::invalid_argument("StreamingLeastSquares: m must be >= 1, got " + std::to_string(m));
  if (block_rows < 1) throw std::invalid_argument("StreamingLeastSquares: block_rows must be >= 1");
  R_ = Eigen::MatrixXd::Zero(m + 1, m + 1);
  buffer_ = Eigen::MatrixXd::Zero(block_, m + 1);
  stack_ = Eigen::MatrixXd::Zero(m + 1 + block_, m + 1);
}

void StreamingLeastSquares::add(const double* w, double y) {
  for (int i = 0; i < m_; ++i) {
    buffer_(buffered_, i) = w[i];
    if (w[i] != 0.0) ++support_[static_cast<std::size_t>(i)];
  }
  buffer_(buffered_, m_) = y;
  ++buffered_;
  ++rows_;
  sum_y_ += y;
  sum_y2_ += y * y;
  if (buffered_ == block_) flush();
}

void StreamingLeastSquares::add(const Eigen::Ref<const Eigen::VectorXd>& w, double y) {
  if (w.size() != m_)
    throw_size_mismatch("StreamingLeastSquares::add: row", static_cast<std::size_t>(m_),
                        static_cast<std::size_t>(w.size()));
  // Ref may be strided; copy through a loop.
  for (int i = 0; i < m_; ++i) {
    buffer_(buffered_, i) = w[i];
    if (w[i] != 0.0) ++support_[static_cast<std::size_t>(i)];
  }
  buffer_(buffered_, m_) = y;
  ++buffered_;
  ++rows_;
  sum_y_ += y;
  sum_y2_ += y * y;
  if (buffered_ == block_) flush();
}

void StreamingLeastSquares::flush() const {
  if (buffered_ == 0) return;
  const int p = m_ + 1;
  stack_.topRows(p) = R_;
  stack_.middleRows(p, buffered_) = buffer_.topRows(buffered_);
  if (buffered_ < block_)
    stack_.bottomRows(block_ - buffered_).setZero();             // zero rows leave R alone
  Eigen::HouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(stack_);  // in place
  R_ = stack_.topRows(p).triangularView<Eigen::Upper>();
  buffered_ = 0;
}

void StreamingLeastSquares::merge(const StreamingLeastSquares& other) {
  if (other.m_ != m_)
    throw_size_mismatch("StreamingLeastSquares::merge: unknowns", static_cast<std::size_t>(m_),
                        static_cast<std::size_t>(other.m_));
  other.flush();
  flush();
  Eigen::MatrixXd both(2 * (m_ + 1), m_ + 1);
  both << R_, other.R_;
  Eigen::HouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(both);
  R_ = both.topRows(m_ + 1).triangularView<Eigen::Upper>();
  rows_ += other.rows_;
  sum_y_ += other.sum_y_;
  sum_y2_ += other.sum_y2_;
  for (std::size_t i = 0; i < support_.size(); ++i) support_[i] += other.support_[i];
}

LeastSquaresSolution StreamingLeastSquares::solve(const std::vector<bool>& select_in,
                                                  double rank_tolerance) const {
  flush();
  if (!select_in.empty() && select_in.size() != static_cast<std::size_t>(m_)) {
    throw_size_mismatch("StreamingLeastSquares::solve: select", static_cast<std::size_t>(m_),
                        select_in.size());
  }
  std::vector<bool> select =
      select_in.empty() ? std::vector<bool>(static_cast<std::size_t>(m_), true) : select_in;

  LeastSquaresSolution sol;
  sol.theta = Eigen::VectorXd::Constant(m_, kNaN);
  sol.standard_error = Eigen::VectorXd::Constant(m_, kNaN);
  sol.covariance = Eigen::MatrixXd::Constant(m_, m_, kNaN);
  sol.dropped.assign(static_cast<std::size_t>(m_), false);
  sol.rows = rows_;
  const double N = static_cast<double>(rows_);
  sol.y_rms = rows_ > 0 ? std::sqrt(sum_y2_ / N) : kNaN;
  const double tss = rows_ > 0 ? sum_y2_ - sum_y_ * sum_y_ / N : 0.0;

  for (;;) {
    std::vector<int> cols;
    for (int i = 0; i < m_; ++i) {
      if (select[static_cast<std::size_t>(i)]) cols.push_back(i);
    }
    const int s = static_cast<int>(cols.size());
    // Re-triangularise the selected columns with y: QR of [R(:, cols) | R(:, m)].
    Eigen::MatrixXd A(m_ + 1, s + 1);
    for (int c = 0; c < s; ++c) A.col(c) = R_.col(cols[static_cast<std::size_t>(c)]);
    A.col(s) = R_.col(m_);
    Eigen::HouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(A);
    const Eigen::MatrixXd T = A.topRows(std::min(m_ + 1, s + 1)).triangularView<Eigen::Upper>();
    const double rho = s < m_ + 1 ? T(s, s) : 0.0;
    sol.rss = rho * rho;
    if (s == 0) {
      sol.rank = 0;
      sol.condition = kNaN;
      break;
    }
    const Eigen::MatrixXd Rs = T.topLeftCorner(s, s);
    const Eigen::VectorXd z = T.col(s).head(s);
    // Column scaling: D = column norms of W (= of R).
    Eigen::VectorXd D(s);
    bool zero_column = false;
    for (int c = 0; c < s; ++c) {
      D[c] = Rs.col(c).norm();
      if (!(D[c] > 0.0)) {
        select[static_cast<std::size_t>(cols[static_cast<std::size_t>(c)])] = false;
        sol.dropped[static_cast<std::size_t>(cols[static_cast<std::size_t>(c)])] = true;
        zero_column = true;
      }
    }
    if (zero_column) continue;
    const Eigen::MatrixXd Rsc = Rs * D.cwiseInverse().asDiagonal();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Rsc);
    const Eigen::VectorXd sv = svd.singularValues();
    sol.condition = sv[s - 1] > 0.0 ? sv[0] / sv[s - 1] : std::numeric_limits<double>::infinity();
    int rank = 0;
    for (int i = 0; i < s; ++i) rank += sv[i] > rank_tolerance * sv[0] ? 1 : 0;
    if (rank < s) {
      Eigen::ColPivHouseholderQR<Eigen::MatrixXd> cp(Rsc);
      cp.setThreshold(rank_tolerance);
      const Eigen::Index keep = cp.rank();
      for (Eigen::Index i = keep; i < s; ++i) {
        const int c = cols[static_cast<std::size_t>(cp.colsPermutation().indices()[i])];
        select[static_cast<std::size_t>(c)] = false;
        sol.dropped[static_cast<std::size_t>(c)] = true;
      }
      if (keep == s) {  // SVD and pivoted QR disagree at the threshold: drop the last pivot
        const int c = cols[static_cast<std::size_t>(cp.colsPermutation().indices()[s - 1])];
        select[static_cast<std::size_t>(c)] = false;
        sol.dropped[static_cast<std::size_t>(c)] = true;
      }
      continue;
    }
    sol.rank = rank;
    const Eigen::VectorXd th = Rs.triangularView<Eigen::Upper>().solve(z);
    const Eigen::MatrixXd Rinv =
        Rs.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(s, s));
    const double dof = N - static_cast<double>(s);
    const double sigma2 = dof > 0.0 ? sol.rss / dof : kNaN;
    const Eigen::MatrixXd cov = sigma2 * Rinv * Rinv.transpose();
    for (int a = 0; a < s; ++a) {
      const Eigen::Index ia = cols[static_cast<std::size_t>(a)];
      sol.theta[ia] = th[a];
      sol.standard_error[ia] = std::sqrt(cov(a, a));
      for (int b = 0; b < s; ++b) sol.covariance(ia, cols[static_cast<std::size_t>(b)]) = cov(a, b);
    }
    break;
  }
  sol.rms = rows_ > 0 ? std::sqrt(sol.rss / N) : kNaN;
  sol.r2 = tss > 0.0 ? 1.0 - sol.rss / tss : kNaN;
  return sol;
}

}  // namespace ident
