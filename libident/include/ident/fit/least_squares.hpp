#pragma once
// Streaming linear least squares  min_theta || W theta - y ||  without the matrix W in memory
// (docs/theory.md §8, Lee & Song Eq. 23 solved stably).
//
// Rows are buffered in blocks; each full block is folded into the triangular factor of a QR
// decomposition of the augmented matrix [W | y] (Householder, block by block):
//
//   [R_old ; W_block | z_old ; y_block] = Q [R_new | z_new ; 0 | rho]
//
// so that at any time W^T W = R^T R, W^T y = R^T z and ||W theta - y||^2 = ||R theta - z||^2 +
// rho^2. Memory: (m+1)^2 + block_rows (m+1) doubles, independent of the number of rows.
//
// solve(): on the selected columns, re-triangularise, scale every column to unit norm
// (D = column norms, R_s = R D^-1), take the SVD of R_s: condition number (of the column-scaled
// problem) = s_max / s_min, rank = #{s_i > rank_tolerance s_max}. Columns that make the scaled
// problem rank-deficient are found by column-pivoted QR and dropped (reported in `dropped`,
// their theta set to NaN), then the rest is solved. Standard errors: sigma^2 (W^T W)^-1 with
// sigma^2 = RSS / (N - m); they assume independent residuals (see docs/identification.md on
// filtered residuals).

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace ident {

struct LeastSquaresSolution {
  Eigen::VectorXd theta;           ///< size m; NaN for columns not selected or dropped
  Eigen::VectorXd standard_error;  ///< 1-sigma, size m; NaN likewise
  Eigen::MatrixXd covariance;      ///< m×m; NaN rows/columns likewise
  std::vector<bool> dropped;       ///< selected but dropped as linearly dependent
  int rank = 0;                    ///< number of columns solved for (selected minus dropped)
  double condition = 0.0;          ///< of those columns, column-scaled
  std::size_t rows = 0;            ///< N
  double rss = 0.0;                ///< sum of squared residuals, (unit of y)^2
  double rms = 0.0;                ///< sqrt(RSS / N)
  double r2 = 0.0;                 ///< 1 - RSS / sum (y - mean y)^2 (NaN when y is constant)
  double y_rms = 0.0;              ///< sqrt(sum y^2 / N)
};

class StreamingLeastSquares {
 public:
  /// m unknowns (>= 1), rows buffered `block_rows` at a time (>= 1).
  explicit StreamingLeastSquares(int m, int block_rows = 256);

  /// Adds one row w (size m) with observation y. Allocation-free except that a full block
  /// triggers its QR (Eigen allocates its Householder workspace there).
  void add(const double* w, double y);
  void add(const Eigen::Ref<const Eigen::VectorXd>& w, double y);

  /// Merges another accumulator's rows (same m) into this one.
  void merge(const StreamingLeastSquares& other);

  [[nodiscard]] int size() const { return m_; }
  [[nodiscard]] std::size_t rows() const { return rows_; }
  /// Number of rows whose entry in column i is non-zero (support of the column).
  [[nodiscard]] std::size_t support(int i) const { return support_[static_cast<std::size_t>(i)]; }

  /// Solves on the columns with select[i] true (empty: all). rank_tolerance is relative to the
  /// largest singular value of the column-scaled problem. A column with zero norm is dropped.
  [[nodiscard]] LeastSquaresSolution solve(const std::vector<bool>& select = {},
                                           double rank_tolerance = 1e-9) const;

 private:
  void flush() const;
  int m_;
  int block_;
  mutable Eigen::MatrixXd R_;       // (m+1)×(m+1) upper triangular factor of [W | y]
  mutable Eigen::MatrixXd buffer_;  // block×(m+1)
  mutable int buffered_ = 0;
  mutable Eigen::MatrixXd stack_;  // (m+1+block)×(m+1)
  std::size_t rows_ = 0;
  double sum_y_ = 0.0, sum_y2_ = 0.0;
  std::vector<std::size_t> support_;
};

}  // namespace ident
