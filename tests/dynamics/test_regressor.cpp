// The inertial-parameter regressor against independent computations: the closed-form planar2
// dynamics, KDL's M, C dq, g with arbitrary realizable parameters, and finite differences of the
// KDL dynamics in each parameter (the regressor is our own recursion; KDL is not used by it).

#include <catch2/catch.hpp>

#include <random>

#include "../support/alloc_counter.hpp"
#include "../support/paths.hpp"
#include "ident/dynamics/regressor.hpp"
#include "ident/model/dynamics.hpp"
#include "random_body.hpp"

using namespace ident;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

struct State {
  VectorXd q, dq, ddq;
};

State random_state(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> pos(-3.0, 3.0), vel(-2.0, 2.0), acc(-5.0, 5.0);
  State s{VectorXd(n), VectorXd(n), VectorXd(n)};
  for (int j = 0; j < n; ++j) {
    s.q[j] = pos(rng);
    s.dq[j] = vel(rng);
    s.ddq[j] = acc(rng);
  }
  return s;
}

/// M ddq + C dq + g from KDL (the model part).
VectorXd model_torque(const RobotModel& model, const State& s) {
  DynamicsWorkspace ws(model);
  compute_mass_matrix(model, ws, s.q);
  compute_gravity(model, ws, s.q);
  compute_coriolis(model, ws, s.q, s.dq);
  return ws.M * s.ddq + ws.c + ws.g;
}

/// The size of the terms that make up tau: |M ddq| + |C dq| + |g| (the scale of rounding).
double torque_scale(const RobotModel& model, const State& s) {
  DynamicsWorkspace ws(model);
  compute_mass_matrix(model, ws, s.q);
  compute_gravity(model, ws, s.q);
  compute_coriolis(model, ws, s.q, s.dq);
  return (ws.M * s.ddq).norm() + ws.c.norm() + ws.g.norm();
}

}  // namespace

TEST_CASE("regressor layout and names", "[dynamics][regressor]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  REQUIRE(inertial_parameter_count(model) == 66);
  const auto names = inertial_parameter_names(model);
  REQUIRE(names.size() == 66);
  CHECK(names[0] == "m1");
  CHECK(names[11] == "m2 cx2");
  CHECK(names[19] == "Izz2");
  CHECK(names[60] == "Ia1");
  RegressorWorkspace ws(model);
  CHECK(ws.Y.rows() == 6);
  CHECK(ws.Y.cols() == 66);
  CHECK_THROWS_WITH(
      compute_regressor(model, ws, VectorXd::Zero(5), VectorXd::Zero(6), VectorXd::Zero(6)),
      Catch::Contains("expected 6, got 5"));
}

TEST_CASE("planar2: Y pi equals the closed-form two-link dynamics", "[dynamics][regressor]") {
  const RobotModel model = RobotModel::load(test::source_path("models/planar2/robot.yaml"));
  RegressorWorkspace ws(model);
  const VectorXd pi = model.inertial_parameters();
  std::mt19937 rng(11);
  // Closed form of models/planar2/README.md (armature 0.05 on joint 1).
  for (int i = 0; i < 50; ++i) {
    const State s = random_state(2, rng);
    const double c1 = std::cos(s.q[0]), c2 = std::cos(s.q[1]), s2 = std::sin(s.q[1]);
    const double c12 = std::cos(s.q[0] + s.q[1]);
    Eigen::Matrix2d M;
    M << 2.536666666666667 + 1.2 * c2, 0.32 + 0.6 * c2, 0.32 + 0.6 * c2, 0.32;
    const Eigen::Vector2d c(-0.6 * s2 * (2.0 * s.dq[0] * s.dq[1] + s.dq[1] * s.dq[1]),
                            0.6 * s2 * s.dq[0] * s.dq[0]);
    const Eigen::Vector2d g(-24.525 * c1 - 5.886 * c12, -5.886 * c12);
    const Eigen::Vector2d tau = M * s.ddq + c + g;
    compute_regressor(model, ws, s.q, s.dq, s.ddq);
    // The README's 1/6 is written to 15 digits in the URDF: 1e-12 relative would do; 1e-9 asked.
    CHECK((ws.Y * pi - tau).norm() <= 1e-9 * (M * s.ddq).norm() + 1e-9 * (c.norm() + g.norm()));
  }
}

TEST_CASE("Y pi equals KDL's M ddq + C dq + g for random realizable parameters",
          "[dynamics][regressor]") {
  for (const char* name :
       {"models/planar2/robot.yaml", "models/ur10e/robot.yaml", "models/panda/robot.yaml"}) {
    INFO(name);
    const RobotModel nominal = RobotModel::load(test::source_path(name));
    RegressorWorkspace ws(nominal);
    std::mt19937 rng(2026);
    for (int trial = 0; trial < 20; ++trial) {
      const VectorXd pi =
          trial == 0 ? nominal.inertial_parameters() : test::random_parameters(nominal, rng);
      const RobotModel model = nominal.with_inertial_parameters(pi);
      // Round trip of the model accessors.
      REQUIRE((model.inertial_parameters() - pi).norm() <= 1e-12 * pi.norm());
      const State s = random_state(nominal.dof(), rng);
      compute_regressor(nominal, ws, s.q, s.dq, s.ddq);
      const VectorXd tau = model_torque(model, s);
      INFO("trial " << trial << " error " << (ws.Y * pi - tau).norm() << " scale "
                    << torque_scale(model, s));
      CHECK((ws.Y * pi - tau).norm() <= 1e-9 * torque_scale(model, s));
    }
  }
}

TEST_CASE("each regressor column is the finite-difference derivative of KDL's dynamics",
          "[dynamics][regressor]") {
  for (const char* name :
       {"models/planar2/robot.yaml", "models/ur10e/robot.yaml", "models/panda/robot.yaml"}) {
    INFO(name);
    const RobotModel nominal = RobotModel::load(test::source_path(name));
    RegressorWorkspace ws(nominal);
    std::mt19937 rng(99);
    const VectorXd pi = test::random_parameters(nominal, rng);
    for (int trial = 0; trial < 3; ++trial) {
      const State s = random_state(nominal.dof(), rng);
      compute_regressor(nominal, ws, s.q, s.dq, s.ddq);
      const double scale = torque_scale(nominal.with_inertial_parameters(pi), s);
      for (int k = 0; k < pi.size(); ++k) {
        // tau is linear in pi: the central difference is exact up to rounding, ~1e-16 scale / h.
        // h small enough that pi +- h e_k stays realizable (the random bodies have margin).
        const double h = 1e-4;
        VectorXd plus = pi, minus = pi;
        plus[k] += h;
        minus[k] -= h;
        const VectorXd fd = (model_torque(nominal.with_inertial_parameters(plus), s) -
                             model_torque(nominal.with_inertial_parameters(minus), s)) /
                            (2.0 * h);
        INFO("column " << k << " trial " << trial);
        CHECK((ws.Y.col(k) - fd).norm() <= 1e-8 * std::max(1.0, scale));
      }
    }
  }
}

TEST_CASE("compute_regressor performs no heap allocation", "[dynamics][regressor][alloc]") {
  const RobotModel model = RobotModel::load(test::source_path("models/panda/robot.yaml"));
  RegressorWorkspace ws(model);
  std::mt19937 rng(5);
  const State s = random_state(model.dof(), rng);
  test::AllocationCounter counter;
  for (int i = 0; i < 10; ++i) compute_regressor(model, ws, s.q, s.dq, s.ddq);
  CHECK(counter.count() == 0);
}
