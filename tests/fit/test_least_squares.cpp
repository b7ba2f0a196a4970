// StreamingLeastSquares against a dense reference: solution, standard errors, condition number
// of the column-scaled matrix, rank deficiency, merging; and the robust fits' scale (MAD).

#include <catch2/catch.hpp>

#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <random>

#include "ident/fit/least_squares.hpp"
#include "ident/fit/robust.hpp"

using namespace ident;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {
struct Problem {
  MatrixXd W;
  VectorXd y, theta;
};
Problem make_problem(int N, int m, unsigned seed, double noise) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Problem p{MatrixXd(N, m), VectorXd(N), VectorXd(m)};
  for (int i = 0; i < m; ++i) p.theta[i] = g(rng);
  for (int r = 0; r < N; ++r) {
    for (int c = 0; c < m; ++c) p.W(r, c) = g(rng) * std::pow(10.0, c - 2);  // badly scaled columns
  }
  p.y = p.W * p.theta;
  for (int r = 0; r < N; ++r) p.y[r] += noise * g(rng);
  return p;
}
}  // namespace

TEST_CASE(
    "streaming LS equals the dense solution, with sigma^2 (W^T W)^-1 and the scaled condition",
    "[fit][ls]") {
  const Problem p = make_problem(1000, 5, 5, 0.1);
  const VectorXd dense = p.W.colPivHouseholderQr().solve(p.y);
  const VectorXd e = p.W * dense - p.y;
  const double sigma2 = e.squaredNorm() / (1000 - 5);
  const MatrixXd WtW = p.W.transpose() * p.W;
  const MatrixXd cov = sigma2 * WtW.inverse();
  const VectorXd D = p.W.colwise().norm();
  const Eigen::JacobiSVD<MatrixXd> svd(p.W * D.cwiseInverse().asDiagonal());
  const double cond = svd.singularValues()[0] / svd.singularValues()[4];
  for (int block : {1, 7, 256, 5000}) {
    StreamingLeastSquares ls(5, block);
    for (int r = 0; r < 1000; ++r) ls.add(p.W.row(r).transpose(), p.y[r]);
    const LeastSquaresSolution s = ls.solve();
    INFO("block " << block);
    CHECK((s.theta - dense).cwiseAbs().maxCoeff() < 1e-10 * dense.cwiseAbs().maxCoeff());
    for (int i = 0; i < 5; ++i)
      CHECK(s.standard_error[i] == Approx(std::sqrt(cov(i, i))).epsilon(1e-8));
    CHECK(s.condition == Approx(cond).epsilon(1e-8));
    CHECK(s.rank == 5);
    CHECK(s.rss == Approx(e.squaredNorm()).epsilon(1e-8));
    CHECK(s.rms == Approx(std::sqrt(e.squaredNorm() / 1000)).epsilon(1e-8));
    const double tss = (p.y.array() - p.y.mean()).matrix().squaredNorm();
    CHECK(s.r2 == Approx(1.0 - e.squaredNorm() / tss).epsilon(1e-8));
  }
  // Merge of two halves = all rows.
  StreamingLeastSquares a(5, 64), b(5, 64);
  for (int r = 0; r < 1000; ++r) (r < 400 ? a : b).add(p.W.row(r).transpose(), p.y[r]);
  a.merge(b);
  CHECK((a.solve().theta - dense).norm() < 1e-10 * dense.norm());
  CHECK(a.rows() == 1000);
}

TEST_CASE("streaming LS: a subset of columns, a dependent column and a zero column are handled",
          "[fit][ls]") {
  Problem p = make_problem(500, 4, 9, 0.0);
  MatrixXd W(500, 6);
  W << p.W, 3.0 * p.W.col(1), MatrixXd::Zero(500, 1);  // col 4 = 3 col 1; col 5 = 0
  StreamingLeastSquares ls(6, 32);
  for (int r = 0; r < 500; ++r) ls.add(W.row(r).transpose(), p.y[r]);
  CHECK(ls.support(5) == 0);
  const LeastSquaresSolution all = ls.solve();
  CHECK(all.dropped[5]);
  CHECK((all.dropped[1] != all.dropped[4]));  // exactly one of the dependent pair goes
  CHECK(all.rank == 4);
  CHECK(all.rms < 1e-8);  // the rest still fits exactly
  CHECK(std::isnan(all.theta[5]));
  const LeastSquaresSolution sub = ls.solve({true, true, true, true, false, false});
  CHECK((sub.theta.head(4) - p.theta).norm() < 1e-9);
  CHECK(std::isnan(sub.theta[4]));
  CHECK_FALSE(sub.dropped[4]);
}

TEST_CASE("mad_scale: 1.4826 MAD, insensitive to outliers", "[fit][robust]") {
  std::mt19937 rng(2);
  std::normal_distribution<double> g(0.0, 0.5);
  std::vector<double> x;
  for (int i = 0; i < 20000; ++i) x.push_back(g(rng));
  CHECK(mad_scale(x) == Approx(0.5).epsilon(0.03));
  for (int i = 0; i < 1000; ++i) x[static_cast<std::size_t>(i * 20)] = 1e3;  // 5 % gross outliers
  CHECK(mad_scale(x) == Approx(0.5).epsilon(0.1));
}
