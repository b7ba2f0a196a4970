// Robust regression with Ceres: the only translation unit that includes Ceres.
//
// One residual block per row (Ceres applies the loss per residual block), all on one parameter
// block: the selected entries of theta. Analytic Jacobian (the row itself). The normal equations
// are m×m, so DENSE_NORMAL_CHOLESKY is the right linear solver.

#include "ident/fit/robust.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "ident/core/error.hpp"

namespace ident {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// r = w_sel . theta_sel - y for one row.
class RowCost final : public ceres::CostFunction {
 public:
  RowCost(const double* w, const std::vector<int>* cols, double y) : w_(w), cols_(cols), y_(y) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(static_cast<int>(cols->size()));
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* th = parameters[0];
    double r = -y_;
    const std::size_t s = cols_->size();
    for (std::size_t c = 0; c < s; ++c) r += w_[(*cols_)[c]] * th[c];
    residuals[0] = r;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      for (std::size_t c = 0; c < s; ++c) jacobians[0][c] = w_[(*cols_)[c]];
    }
    return true;
  }

 private:
  const double* w_;
  const std::vector<int>* cols_;
  double y_;
};

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  double med = v[mid];
  if (v.size() % 2 == 0)
    med = 0.5 * (med + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid)));
  return med;
}

}  // namespace

double mad_scale(const std::vector<double>& x) {
  if (x.empty()) return 0.0;
  const double med = median_of(x);
  std::vector<double> dev(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) dev[i] = std::abs(x[i] - med);
  return 1.4826 * median_of(std::move(dev));
}

RobustSolution fit_robust(const RegressionRows& rows, const std::vector<bool>& select_in,
                          const Eigen::VectorXd& theta0, const RobustOptions& options) {
  const int m = rows.m;
  if (rows.w.size() != rows.y.size() * static_cast<std::size_t>(m)) {
    throw_size_mismatch("fit_robust: row entries", rows.y.size() * static_cast<std::size_t>(m),
                        rows.w.size());
  }
  if (theta0.size() != m)
    throw_size_mismatch("fit_robust: theta0", static_cast<std::size_t>(m),
                        static_cast<std::size_t>(theta0.size()));
  if (!select_in.empty() && select_in.size() != static_cast<std::size_t>(m)) {
    throw_size_mismatch("fit_robust: select", static_cast<std::size_t>(m), select_in.size());
  }
  std::vector<int> cols;
  for (int i = 0; i < m; ++i) {
    if (select_in.empty() || select_in[static_cast<std::size_t>(i)]) cols.push_back(i);
  }
  const std::size_t N = rows.rows();
  RobustSolution out;
  out.theta = Eigen::VectorXd::Constant(m, kNaN);
  out.standard_error = Eigen::VectorXd::Constant(m, kNaN);
  if (cols.empty() || N == 0) {
    out.message = "nothing to fit";
    return out;
  }
  std::vector<double> th(cols.size());
  for (std::size_t c = 0; c < cols.size(); ++c) {
    th[c] = theta0[cols[c]];
    if (!std::isfinite(th[c]))
      throw std::invalid_argument("fit_robust: theta0 must be finite on the selected columns");
  }
  auto residual = [&](std::size_t i, const double* t) {
    double r = -rows.y[i];
    const double* w = rows.w.data() + i * static_cast<std::size_t>(m);
    for (std::size_t c = 0; c < cols.size(); ++c) r += w[cols[c]] * t[c];
    return r;
  };

  double scale = options.scale;
  if (!(scale > 0.0)) {
    std::vector<double> e(N);
    for (std::size_t i = 0; i < N; ++i) e[i] = residual(i, th.data());
    scale = mad_scale(e);
    if (!(scale > 0.0)) {  // exact fit at the start: nothing to robustify against
      double ss = 0.0;
      for (double v : e) ss += v * v;
      scale = std::max(std::sqrt(ss / static_cast<double>(N)), 1e-12);
    }
  }
  const double tuning =
      options.tuning > 0.0 ? options.tuning : (options.loss == RobustLoss::kHuber ? 1.345 : 2.385);
  const double c = scale * tuning;
  out.scale = scale;

  ceres::Problem::Options popts;
  popts.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(popts);
  std::unique_ptr<ceres::LossFunction> loss;
  if (options.loss == RobustLoss::kHuber)
    loss = std::make_unique<ceres::HuberLoss>(c);
  else
    loss = std::make_unique<ceres::CauchyLoss>(c);
  for (std::size_t i = 0; i < N; ++i) {
    problem.AddResidualBlock(
        new RowCost(rows.w.data() + i * static_cast<std::size_t>(m), &cols, rows.y[i]), loss.get(),
        th.data());
  }
  ceres::Solver::Options sopts;
  sopts.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  sopts.max_num_iterations = options.max_iterations;
  sopts.num_threads = 1;
  sopts.logging_type = ceres::SILENT;
  sopts.minimizer_progress_to_stdout = false;
  sopts.function_tolerance = 1e-12;
  sopts.gradient_tolerance = 1e-14;
  sopts.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(sopts, &problem, &summary);
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.iterations = static_cast<int>(summary.iterations.size());
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.message = summary.BriefReport();

  // Statistics and IRLS-weight covariance at the solution.
  const int s = static_cast<int>(cols.size());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(s, s);
  double sum_we2 = 0.0, sse = 0.0, sum_y = 0.0, sum_y2 = 0.0;
  for (std::size_t i = 0; i < N; ++i) {
    const double e = residual(i, th.data());
    double rho[3];
    loss->Evaluate(e * e, rho);
    const double wgt = rho[1];
    sum_we2 += wgt * e * e;
    sse += e * e;
    sum_y += rows.y[i];
    sum_y2 += rows.y[i] * rows.y[i];
    const double* w = rows.w.data() + i * static_cast<std::size_t>(m);
    for (int a = 0; a < s; ++a) {
      const double wa = w[cols[static_cast<std::size_t>(a)]] * wgt;
      if (wa == 0.0) continue;
      for (int b = 0; b <= a; ++b) A(a, b) += wa * w[cols[static_cast<std::size_t>(b)]];
    }
  }
  A = A.selfadjointView<Eigen::Lower>();
  const double dNs = static_cast<double>(N);
  const double dof = dNs - static_cast<double>(s);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
  Eigen::MatrixXd cov = ldlt.solve(Eigen::MatrixXd::Identity(s, s));
  cov *= dof > 0.0 ? sum_we2 / dof : kNaN;
  for (int a = 0; a < s; ++a) {
    out.theta[cols[static_cast<std::size_t>(a)]] = th[static_cast<std::size_t>(a)];
    out.standard_error[cols[static_cast<std::size_t>(a)]] = std::sqrt(cov(a, a));
  }
  out.rms = std::sqrt(sse / dNs);
  const double tss = sum_y2 - sum_y * sum_y / dNs;
  out.r2 = tss > 0.0 ? 1.0 - sse / tss : kNaN;
  return out;
}

}  // namespace ident
