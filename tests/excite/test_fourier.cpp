// Fourier trajectories and the excitation's closed forms: derivatives against finite differences,
// rest at both ends, the free-coefficient basis against evaluate().

#include <catch2/catch.hpp>
#include <random>

#include "ident/excite/excitation.hpp"
#include "ident/excite/fourier.hpp"

using namespace ident::excite;

namespace {
FourierTrajectory random_fourier(int n, int N, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 0.5);
  FourierTrajectory f;
  f.base_frequency = 0.13;
  f.start = Eigen::VectorXd::NullaryExpr(n, [&] { return g(rng); });
  f.a = Eigen::MatrixXd::Zero(n, N);
  f.b = f.a;
  Eigen::VectorXd x =
      Eigen::VectorXd::NullaryExpr(n * fourier_free_count(N), [&] { return g(rng); });
  fourier_from_free(x, f);
  return f;
}
}  // namespace

TEST_CASE("Fourier derivatives match central differences of the closed form", "[excite][fourier]") {
  const FourierTrajectory f = random_fourier(3, 5, 7);
  Eigen::VectorXd q(3), dq(3), ddq(3), qp(3), qm(3), dqp(3), dqm(3), tmp(3);
  const double h = 1e-5;
  for (double t : {0.3, 1.7, 4.2, 6.9}) {
    evaluate(f, t, q, dq, ddq);
    evaluate(f, t + h, qp, dqp, tmp);
    evaluate(f, t - h, qm, dqm, tmp);
    // Central-difference error ~ h^2 |q'''| / 6 with |q'''| <= sum (w l)^2 |a|: ~1e-9 here.
    CHECK(((qp - qm) / (2 * h) - dq).cwiseAbs().maxCoeff() < 1e-7);
    CHECK(((dqp - dqm) / (2 * h) - ddq).cwiseAbs().maxCoeff() < 1e-7);
  }
}

TEST_CASE("Fourier trajectories rest at the start pose at both ends of every period",
          "[excite][fourier]") {
  const FourierTrajectory f = random_fourier(4, 6, 11);
  Eigen::VectorXd q(4), dq(4), ddq(4);
  for (double t : {0.0, 1.0 / f.base_frequency, 3.0 / f.base_frequency}) {
    evaluate(f, t, q, dq, ddq);
    CHECK((q - f.start).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(dq.cwiseAbs().maxCoeff() < 1e-12);
    CHECK(ddq.cwiseAbs().maxCoeff() < 1e-12);
  }
  // ... and moves in between (the rest conditions do not freeze it).
  evaluate(f, 0.37 / f.base_frequency, q, dq, ddq);
  CHECK(dq.cwiseAbs().maxCoeff() > 1e-2);
  // Swevers's offset form gives the same positions.
  const Eigen::VectorXd q0 = f.offset();
  const double w = 2 * 3.141592653589793 * f.base_frequency, t = 2.3;
  evaluate(f, t, q, dq, ddq);
  for (int j = 0; j < 4; ++j) {
    double qs = q0[j];
    for (int l = 1; l <= 6; ++l)
      qs += f.a(j, l - 1) / (w * l) * std::sin(w * l * t) -
            f.b(j, l - 1) / (w * l) * std::cos(w * l * t);
    CHECK(qs == Approx(q[j]).margin(1e-12));
  }
}

TEST_CASE("The free-coefficient basis reproduces evaluate()", "[excite][fourier]") {
  const FourierTrajectory f = random_fourier(2, 4, 3);
  const Eigen::VectorXd x = fourier_free(f);
  const int m = fourier_free_count(4);
  Eigen::VectorXd t(5);
  t << 0.0, 0.9, 2.2, 5.1, 7.0;
  const FourierBasis B = fourier_basis(f.base_frequency, 4, t);
  Eigen::VectorXd q(2), dq(2), ddq(2);
  for (int k = 0; k < 5; ++k) {
    evaluate(f, t[k], q, dq, ddq);
    for (int j = 0; j < 2; ++j) {
      CHECK(f.start[j] + B.Q.row(k).dot(x.segment(j * m, m)) == Approx(q[j]).margin(1e-12));
      CHECK(B.D.row(k).dot(x.segment(j * m, m)) == Approx(dq[j]).margin(1e-12));
      CHECK(B.A.row(k).dot(x.segment(j * m, m)) == Approx(ddq[j]).margin(1e-12));
    }
  }
}

TEST_CASE("Rest-to-motion moves respect their speed and acceleration targets and return home",
          "[excite][fourier]") {
  Eigen::VectorXd start(2), lo(2), hi(2), v(2), a(2);
  start << 0.0, 0.5;
  lo << -1.0, 0.0;
  hi << 1.0, 1.0;
  v << 1.0, 2.0;
  a << 3.0, 3.0;
  double end = 0.0;
  Excitation e;
  e.fourier.base_frequency = 1.0;
  e.fourier.start = start;
  e.fourier.a = Eigen::MatrixXd::Zero(2, 2);
  e.fourier.b = e.fourier.a;
  e.periods = 1;
  e.moves = plan_rest_to_motion(start, lo, hi, v, a, 1.0, 0.5, 6, 1.0, &end);
  e.duration = end;
  REQUIRE(e.moves.size() == 12);
  const TrajectorySamples s = sample(e, 1000.0);
  for (int j = 0; j < 2; ++j) {
    CHECK(s.dq.row(j).cwiseAbs().maxCoeff() <= v[j] * (1 + 1e-9));
    CHECK(s.ddq.row(j).cwiseAbs().maxCoeff() <= a[j] * (1 + 1e-6));
    CHECK(s.q.row(j).maxCoeff() <= hi[j]);
    CHECK(s.q.row(j).minCoeff() >= lo[j]);
  }
  CHECK((s.q.col(s.size() - 1) - start).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(s.dq.col(s.size() - 1).cwiseAbs().maxCoeff() == 0.0);
  // Closed-form derivatives of the moves against differences of the samples.
  for (Eigen::Index k = 1; k + 1 < s.size(); k += 97) {
    const Eigen::VectorXd fd = (s.q.col(k + 1) - s.q.col(k - 1)) / 2e-3;
    CHECK((fd - s.dq.col(k)).cwiseAbs().maxCoeff() < 1e-4);
  }
}

TEST_CASE("traj.csv has the contract's header and one row per sample", "[excite][fourier]") {
  Excitation e;
  e.fourier = random_fourier(2, 3, 5);
  e.periods = 1;
  e.duration = 1.0 / e.fourier.base_frequency;
  const TrajectorySamples s = sample(e, 100.0);
  const std::string csv = format_trajectory_csv(s);
  CHECK(csv.substr(0, csv.find('\n')) == "t,q1,q2,dq1,dq2,ddq1,ddq2");
  CHECK(std::count(csv.begin(), csv.end(), '\n') == s.size() + 1);
  CHECK(s.t[s.size() - 1] == Approx(e.duration));
}
