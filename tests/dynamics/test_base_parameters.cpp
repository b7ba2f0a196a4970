// Base parameters: Y pi == Y_b K pi on states the base set was not computed from, the rank
// against an SVD of the stacked regressor, the planar2 base set known in closed form.

#include <catch2/catch.hpp>

#include <Eigen/SVD>
#include <random>

#include "../support/paths.hpp"
#include "ident/dynamics/base_parameters.hpp"
#include "ident/dynamics/regressor.hpp"
#include "random_body.hpp"

using namespace ident;
using Eigen::MatrixXd;
using Eigen::VectorXd;

TEST_CASE("planar2 has the 7 base parameters of a planar two-link arm", "[dynamics][base]") {
  const RobotModel model = RobotModel::load(test::source_path("models/planar2/robot.yaml"));
  const BaseParameters base = compute_base_parameters(model);
  // Joints about y, gravity in the x-z plane: Iyy1 (+ Ia1 + m2 l1^2), m1 cx1 (+ m2 l1), m1 cz1,
  // m2 cx2, m2 cz2, Iyy2, Ia2.
  REQUIRE(base.rank == 7);
  std::vector<std::string> first;
  for (const auto& s : base.names) first.push_back(s.substr(0, s.find(' ')));
  CHECK(base.names[0].rfind("m1 cx1 + ", 0) == 0);
  CHECK(base.names[0].find("m2") != std::string::npos);  // m2 l1 folded in
  INFO(base.names[0] << " | " << base.names[1] << " | " << base.names[2]);
  bool iyy1 = false;
  for (const auto& s : base.names) {
    if (s.rfind("Iyy1", 0) == 0) {
      iyy1 = true;
      CHECK(s.find("Ia1") != std::string::npos);
      CHECK(s.find("m2") != std::string::npos);
    }
  }
  CHECK(iyy1);
}

TEST_CASE("Y pi == Y_b K pi on fresh states, and the rank is the stacked regressor's",
          "[dynamics][base]") {
  for (const char* name :
       {"models/planar2/robot.yaml", "models/ur10e/robot.yaml", "models/panda/robot.yaml"}) {
    INFO(name);
    const RobotModel model = RobotModel::load(test::source_path(name));
    BaseParameterOptions bo;
    bo.samples = 500;
    const BaseParameters base = compute_base_parameters(model, bo);
    const int n = model.dof();
    REQUIRE(base.K.rows() == base.rank);
    REQUIRE(base.K.cols() == 11 * n);
    RegressorWorkspace ws(model);
    std::mt19937 rng(404);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    MatrixXd stacked(200 * n, 11 * n);
    for (int s = 0; s < 200; ++s) {
      VectorXd q(n), dq(n), ddq(n);
      for (int j = 0; j < n; ++j) {
        q[j] = u(rng);
        dq[j] = u(rng);
        ddq[j] = 2.0 * u(rng);
      }
      compute_regressor(model, ws, q, dq, ddq);
      stacked.middleRows(s * n, n) = ws.Y;
      const VectorXd pi = test::random_parameters(model, rng);
      MatrixXd Yb(n, base.rank);
      for (int i = 0; i < base.rank; ++i)
        Yb.col(i) = ws.Y.col(base.independent[static_cast<std::size_t>(i)]);
      const VectorXd full = ws.Y * pi;
      CHECK((Yb * (base.K * pi) - full).norm() <= 1e-9 * (ws.Y.cwiseAbs() * pi.cwiseAbs()).norm());
    }
    // Independent check of the rank: singular values of the column-scaled stacked regressor.
    // A column that is zero in exact arithmetic (body 1's first moment about a vertical axis)
    // holds rounding noise ~1e-16 of the others: it is set to zero, not scaled up to unit norm.
    const double max_norm = stacked.colwise().norm().maxCoeff();
    for (Eigen::Index c = 0; c < stacked.cols(); ++c) {
      const double nrm = stacked.col(c).norm();
      if (nrm > 1e-12 * max_norm) {
        stacked.col(c) /= nrm;
      } else {
        stacked.col(c).setZero();
      }
    }
    const VectorXd sv = Eigen::JacobiSVD<MatrixXd>(stacked).singularValues();
    int rank = 0;
    for (Eigen::Index i = 0; i < sv.size(); ++i) rank += sv[i] > 1e-8 * sv[0] ? 1 : 0;
    CHECK(base.rank == rank);
    CHECK(base.condition > 1.0);
    CHECK(base.condition < 1e6);
  }
}

TEST_CASE("relative excitation finds a direction a log does not move", "[dynamics][base]") {
  const RobotModel model = RobotModel::load(test::source_path("models/planar2/robot.yaml"));
  const BaseParameters base = compute_base_parameters(model);
  // A "log" in which joint 2 never moves and joint 1 moves: Ia2 is not excited.
  RegressorWorkspace ws(model);
  MatrixXd gram = MatrixXd::Zero(base.rank, base.rank);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int s = 0; s < 500; ++s) {
    const VectorXd q = (VectorXd(2) << u(rng), 0.3).finished();
    const VectorXd dq = (VectorXd(2) << u(rng), 0.0).finished();
    const VectorXd ddq = (VectorXd(2) << 2.0 * u(rng), 0.0).finished();
    compute_regressor(model, ws, q, dq, ddq);
    MatrixXd Yb(2, base.rank);
    for (int i = 0; i < base.rank; ++i)
      Yb.col(i) = ws.Y.col(base.independent[static_cast<std::size_t>(i)]);
    gram += Yb.transpose() * Yb / 1000.0;
  }
  const Excitation e = relative_excitation(base, gram);
  REQUIRE(e.lambda.size() == base.rank);
  CHECK(e.lambda[0] < 1e-10);
  CHECK(e.lambda[base.rank - 1] > 1e-2);
  // The least excited direction involves Ia2 (the last base parameter).
  int ia2 = -1;
  for (int i = 0; i < base.rank; ++i) {
    if (base.names[static_cast<std::size_t>(i)] == "Ia2") ia2 = i;
  }
  REQUIRE(ia2 >= 0);
  const VectorXd v = e.directions.col(0).normalized();
  CHECK(std::abs(v[ia2]) > 0.1);
}
