// Base parameters by ordered orthogonalisation of the random-state regressor (see the header).

#include "ident/dynamics/base_parameters.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <fmt/format.h>
#include <random>
#include <stdexcept>

#include "ident/core/error.hpp"
#include "ident/dynamics/regressor.hpp"

namespace ident {

BaseParameters compute_base_parameters(const RobotModel& model, const BaseParameterOptions& o) {
  if (o.samples < 1) throw std::invalid_argument("compute_base_parameters: samples must be >= 1");
  const int n = model.dof();
  const int p = inertial_parameter_count(model);
  const Eigen::Index rows = static_cast<Eigen::Index>(o.samples) * n;
  Eigen::MatrixXd W(rows, p);
  RegressorWorkspace ws(model);
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), zero_one(0.0, 1.0);
  Eigen::VectorXd q(n), dq(n), ddq(n);
  for (int s = 0; s < o.samples; ++s) {
    for (int j = 0; j < n; ++j) {
      const BodyInfo& b = model.bodies()[static_cast<std::size_t>(j)];
      const double lo = b.lower.value_or(-M_PI), hi = b.upper.value_or(M_PI);
      q[j] = lo + (hi - lo) * zero_one(rng);
      dq[j] = o.speed * unit(rng);
      ddq[j] = o.acceleration * unit(rng);
    }
    compute_regressor(model, ws, q, dq, ddq);
    W.middleRows(static_cast<Eigen::Index>(s) * n, n) = ws.Y;
  }

  BaseParameters out;
  out.parameters = p;
  const Eigen::VectorXd norms = W.colwise().norm();
  const double max_norm = norms.maxCoeff();
  // Ordered modified Gram-Schmidt (twice) on the unit-norm columns.
  Eigen::MatrixXd Q(rows, p);
  int kept = 0;
  for (int c = 0; c < p; ++c) {
    if (!(norms[c] > 1e-12 * max_norm)) {
      out.unidentifiable.push_back(c);
      continue;
    }
    Eigen::VectorXd v = W.col(c) / norms[c];
    for (int pass = 0; pass < 2; ++pass) {
      for (int i = 0; i < kept; ++i) v -= Q.col(i).dot(v) * Q.col(i);
    }
    const double residual = v.norm();
    if (residual > o.tolerance) {
      Q.col(kept++) = v / residual;
      out.independent.push_back(c);
    }
  }
  out.rank = kept;
  const int r = kept;
  Eigen::MatrixXd Wb(rows, r);
  for (int i = 0; i < r; ++i) Wb.col(i) = W.col(out.independent[static_cast<std::size_t>(i)]);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Wb);
  const Eigen::MatrixXd Kfull =
      qr.solve(W);  // r x p: W = Wb K exactly (independent columns give e_i)
  out.K = Kfull;
  for (Eigen::Index i = 0; i < out.K.rows(); ++i) {
    for (Eigen::Index c = 0; c < out.K.cols(); ++c) {
      if (std::abs(out.K(i, c)) < o.coefficient_zero) out.K(i, c) = 0.0;
    }
  }
  for (int i = 0; i < r; ++i) {
    out.K.row(i).setZero();
    out.K(i, out.independent[static_cast<std::size_t>(i)]) = 1.0;
    for (int c = 0; c < p; ++c) {
      bool is_independent = false;
      for (int k : out.independent) is_independent = is_independent || k == c;
      if (!is_independent && std::abs(Kfull(i, c)) >= o.coefficient_zero) out.K(i, c) = Kfull(i, c);
    }
  }
  const auto names = inertial_parameter_names(model);
  for (int i = 0; i < r; ++i)
    out.names.push_back(
        combination_text(out.K.row(i), out.independent[static_cast<std::size_t>(i)], names));
  Eigen::MatrixXd scaled = Wb;
  for (int i = 0; i < r; ++i) scaled.col(i) /= Wb.col(i).norm();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled);
  const Eigen::VectorXd sv = svd.singularValues();
  out.condition = sv.size() > 0 ? sv[0] / sv[sv.size() - 1] : 0.0;
  out.gram = Wb.transpose() * Wb / static_cast<double>(rows);
  return out;
}

std::string combination_text(const Eigen::Ref<const Eigen::RowVectorXd>& row, int independent,
                             const std::vector<std::string>& names) {
  std::string text = names.at(static_cast<std::size_t>(independent));
  for (Eigen::Index c = 0; c < row.size(); ++c) {
    const double k = row[c];
    if (c == independent || k == 0.0) continue;
    const char* sign = k < 0.0 ? " - " : " + ";
    const double a = std::abs(k);
    if (std::abs(a - 1.0) < 1e-9) {
      text += fmt::format("{}{}", sign, names.at(static_cast<std::size_t>(c)));
    } else {
      text += fmt::format("{}{:.6g} {}", sign, a, names.at(static_cast<std::size_t>(c)));
    }
  }
  return text;
}

Excitation relative_excitation(const BaseParameters& base, const Eigen::MatrixXd& gram_log) {
  const Eigen::Index r = base.rank;
  if (gram_log.rows() != r || gram_log.cols() != r)
    throw_size_mismatch("relative_excitation: gram_log rows", static_cast<std::size_t>(r),
                        static_cast<std::size_t>(gram_log.rows()));
  Excitation e;
  if (r == 0) return e;
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(
      0.5 * (gram_log + gram_log.transpose()), base.gram);
  e.lambda = es.eigenvalues().cwiseMax(0.0);
  e.directions = es.eigenvectors();
  return e;
}

}  // namespace ident
