#pragma once
// Robust linear regression  min_theta sum_i rho( (w_i . theta - y_i)^2 )  with Ceres
// (docs/theory.md §8). The only part of ident that sees Ceres; its headers stay in robust.cpp.
//
// Losses (Ceres' definitions, s = squared residual, c = scale * tuning):
//   kHuber   rho(s) = s                      for s <= c^2,  2 c sqrt(s) - c^2   otherwise
//   kCauchy  rho(s) = c^2 log(1 + s / c^2)
// scale: given, or 1.4826 * MAD of the residuals at the starting point (the LS solution), the
// usual consistent estimate of a Gaussian sigma that outliers do not inflate. Default tunings
// 1.345 (Huber) and 2.385 (Cauchy) give 95 % efficiency on Gaussian noise.
// Standard errors: from the final IRLS weights w_i = rho'(e_i^2):
//   cov = [sum w_i e_i^2 / (N - m)] (sum w_i x_i x_i^T)^-1.

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

namespace ident {

enum class RobustLoss { kHuber, kCauchy };

/// Rows kept in memory for a robust fit: row i is w[i*m .. i*m+m-1], observation y[i].
struct RegressionRows {
  int m = 0;
  std::vector<double> w;
  std::vector<double> y;
  [[nodiscard]] std::size_t rows() const { return y.size(); }
  void add(const double* row, double yi) {
    w.insert(w.end(), row, row + m);
    y.push_back(yi);
  }
};

struct RobustOptions {
  RobustLoss loss = RobustLoss::kHuber;
  double scale = 0.0;   ///< residual scale (unit of y); <= 0: 1.4826 * MAD at theta0
  double tuning = 0.0;  ///< <= 0: 1.345 (Huber) or 2.385 (Cauchy)
  int max_iterations = 100;
};

struct RobustSolution {
  Eigen::VectorXd theta;           ///< size m; NaN for columns not selected
  Eigen::VectorXd standard_error;  ///< 1-sigma, NaN likewise
  double scale = 0.0;              ///< the scale used (MAD-based unless given)
  double rms = 0.0;                ///< sqrt(mean e_i^2) over all rows at theta
  double r2 = 0.0;                 ///< 1 - sum e^2 / sum (y - mean)^2
  double initial_cost = 0.0, final_cost = 0.0;
  int iterations = 0;
  bool converged = false;
  std::string message;  ///< Ceres' brief report
};

/// Fits the selected columns (select[i], empty = all) starting from theta0 (size m; only the
/// selected entries are used, and they must be finite).
/// @throws std::invalid_argument on size mismatch.
[[nodiscard]] RobustSolution fit_robust(const RegressionRows& rows, const std::vector<bool>& select,
                                        const Eigen::VectorXd& theta0,
                                        const RobustOptions& options);

/// 1.4826 * median |x - median x| (0 for an empty vector). Reorders nothing: copies.
[[nodiscard]] double mad_scale(const std::vector<double>& x);

}  // namespace ident
