// The D-optimal pose helper: better than random sets of the same size, inside the joint
// limits, deterministic, and the poses it suggests for an unobserved direction do observe it.

#include <catch2/catch.hpp>

#include <cstdio>
#include <random>

#include "../support/paths.hpp"
#include "ident/model/payload_regressor.hpp"
#include "ident/payload/excitation_poses.hpp"

using namespace ident;

TEST_CASE("greedy D-optimal poses condition [m, m c] better than random ones", "[payload][poses]") {
  for (const char* name : {"ur10e", "panda"}) {
    INFO(name);
    const RobotModel model =
        RobotModel::load(test::source_path(std::string("models/") + name + "/robot.yaml"));
    PoseSelectionOptions o;
    o.poses = 10;
    o.candidates = 1000;
    o.seed = 5;
    const PoseSelection s = select_payload_poses(model, o);
    REQUIRE(s.poses.size() == 10);
    std::printf(
        "[payload] %s: 10 D-optimal poses, condition %.3g (after 2: %.3g, 4: %.3g, 6: %.3g); "
        "median of random 10-pose sets %.3g\n",
        name, s.final_condition, s.condition[1], s.condition[3], s.condition[5],
        s.random_condition);
    CHECK(std::isinf(s.condition[0]));  // one pose cannot separate the CoM component along gravity
    CHECK(std::isfinite(s.condition[1]));
    CHECK(s.final_condition < s.random_condition);
    CHECK(s.final_condition < 4.0);
    CHECK(s.final_condition == Approx(payload_pose_condition(model, s.poses)).epsilon(1e-9));
    for (const Eigen::VectorXd& q : s.poses) {
      for (int j = 0; j < model.dof(); ++j) {
        const BodyInfo& b = model.bodies()[static_cast<std::size_t>(j)];
        if (b.lower && b.upper) {
          CHECK(q[j] >= *b.lower);
          CHECK(q[j] <= *b.upper);
        }
      }
    }
    // Deterministic; another seed gives other poses.
    const PoseSelection again = select_payload_poses(model, o);
    CHECK(again.poses[3] == s.poses[3]);
    o.seed = 6;
    CHECK((select_payload_poses(model, o).poses[3] - s.poses[3]).norm() > 1e-3);
  }
}

TEST_CASE("poses_observing finds poses that see a given direction", "[payload][poses]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  PoseSelectionOptions o;
  o.candidates = 500;
  const Eigen::Vector4d d(0.0, 0.0, 0.0, 1.0);  // m c_z
  const Eigen::MatrixXd D = d;
  const std::vector<Eigen::VectorXd> best = poses_observing(model, D, o, 3);
  REQUIRE(best.size() == 3);
  DynamicsWorkspace ws(model);
  PayloadRegressor reg(model.dof());
  auto score = [&](const Eigen::VectorXd& q) {
    compute_payload_gravity_regressor(model, ws, q, reg);
    const Eigen::MatrixXd A = default_torque_sigma(model).cwiseInverse().asDiagonal() * reg.Yg;
    return (A * d).norm() / A.norm();
  };
  // Better than a typical random pose, and pairwise distinct.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  double mean = 0.0;
  for (int i = 0; i < 200; ++i) {
    Eigen::VectorXd q(model.dof());
    for (int j = 0; j < model.dof(); ++j) q[j] = u(rng);
    mean += score(q) / 200.0;
  }
  for (const Eigen::VectorXd& q : best) CHECK(score(q) > 1.5 * mean);
  CHECK((best[0] - best[1]).cwiseAbs().maxCoeff() >= 0.5);
}

TEST_CASE("pose helper rejects bad options", "[payload][poses]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  PoseSelectionOptions o;
  o.poses = 0;
  CHECK_THROWS_AS(select_payload_poses(model, o), std::invalid_argument);
  o.poses = 5;
  o.candidates = 3;
  CHECK_THROWS_AS(select_payload_poses(model, o), std::invalid_argument);
  o.candidates = 100;
  o.sigma = Eigen::VectorXd::Ones(3);
  CHECK_THROWS_WITH(select_payload_poses(model, o), Catch::Contains("expected 6, got 3"));
  CHECK(std::isinf(payload_pose_condition(model, {Eigen::VectorXd::Zero(6)})));
}
