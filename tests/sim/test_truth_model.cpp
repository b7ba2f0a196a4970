// A true model unlike the URDF and a shared friction truth (docs/simulator.md, "A true model
// unlike the URDF"): perturb_inertials' ranges and realizability, read_friction_truth on both file
// kinds and its errors, and the physics: a log simulated with --true-robot is explained by the
// true model's inverse dynamics to round-off and not by the nominal one's.

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>
#include <fstream>

#include "../cli/run.hpp"
#include "ident/core/error.hpp"
#include "ident/model/dynamics.hpp"
#include "ident/sim/perturb.hpp"
#include "ident/sim/simulator.hpp"

using namespace ident;
using namespace ident::sim;
using Eigen::VectorXd;

TEST_CASE("perturb_inertials stays in its ranges, is realizable and deterministic",
          "[sim][perturb]") {
  for (const char* name : {"ur10e", "panda", "planar2"}) {
    INFO(name);
    const RobotModel model =
        RobotModel::load(test::source_path(std::string("models/") + name + "/robot.yaml"));
    const int n = model.dof();
    double largest_mass_change = 0.0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const VectorXd pi = perturb_inertials(model, seed);
      REQUIRE(pi.size() == 11 * n);
      CHECK(pi == perturb_inertials(model, seed));
      CHECK(pi != perturb_inertials(model, seed + 100));
      for (int k = 0; k < n; ++k) {
        const BodyInfo& b = model.bodies()[static_cast<std::size_t>(k)];
        const double m = pi[10 * k];
        const Eigen::Vector3d c = pi.segment<3>(10 * k + 1) / m;
        CHECK(m / b.mass >= 0.8);
        CHECK(m / b.mass <= 1.25);
        largest_mass_change = std::max(largest_mass_change, std::abs(m / b.mass - 1.0));
        CHECK((c - b.com).cwiseAbs().maxCoeff() <= 0.03 + 1e-12);
        Eigen::Matrix3d io;
        const auto p = pi.segment<10>(10 * k);
        io << p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9];
        // Back to the CoM (the parallel-axis theorem), then realizability: principal moments
        // positive and each at most the sum of the other two.
        const Eigen::Matrix3d ic =
            io - m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
        const Eigen::Vector3d l = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(ic).eigenvalues();
        const Eigen::Vector3d l0 =
            Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(b.inertia_com).eigenvalues();
        const double tol = 1e-9 * l0.maxCoeff();
        CHECK(l.minCoeff() > 0.0);
        CHECK(l[2] <= l[0] + l[1] + tol);
        CHECK(l.sum() >= 0.7 * l0.sum() - tol);
        CHECK(l.sum() <= 1.4 * l0.sum() + tol);
        const double a0 = model.drives()[static_cast<std::size_t>(k)].armature;
        CHECK(pi[10 * n + k] >= 0.6 * a0);
        CHECK(pi[10 * n + k] <= 1.5 * a0);
      }
    }
    CHECK(largest_mass_change > 0.1);  // the ranges are used, not just respected
  }
}

TEST_CASE("read_friction_truth reads a truth.yaml and a friction.yaml by joint name",
          "[sim][friction_truth]") {
  const std::string truth = test::source_path("datasets/ur10e_friction.truth.yaml");
  const YAML::Node y = YAML::LoadFile(truth)["friction"]["joints"];
  std::vector<std::string> names;
  for (const auto& j : y) names.push_back(j["name"].as<std::string>());
  std::vector<std::string> reversed(names.rbegin(), names.rend());
  const auto f = read_friction_truth(truth, reversed);
  REQUIRE(f.size() == names.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    const YAML::Node j = y[names.size() - 1 - i];
    CHECK(f[i].name == reversed[i]);
    CHECK(f[i].form == FrictionForm::kOdd);
    CHECK(f[i].positive.coulomb == j["coulomb"].as<double>());
    CHECK(f[i].positive.static_friction == j["static"].as<double>());
    CHECK(f[i].positive.viscous[2] == j["viscous"][2].as<double>());
    CHECK(f[i].negative.coulomb == f[i].positive.coulomb);
  }
  const auto g = read_friction_truth(test::source_path("tests/corpus/friction/good.yaml"),
                                     {"joint1", "joint2"});
  REQUIRE(g.size() == 2);
  CHECK(g[1].positive.coulomb == 0.54);
  CHECK(g[1].positive.viscous[1] == 0.002);
  CHECK(g[0].positive.stribeck_velocity == 0.0);

  // Errors name the file (and the place).
  CHECK_THROWS_WITH(read_friction_truth(truth, {"shoulder_pan_joint"}),
                    Catch::Contains(truth) && Catch::Contains("not on the robot's chain"));
  CHECK_THROWS_WITH(read_friction_truth(test::source_path("tests/corpus/friction/good.yaml"),
                                        {"joint1", "joint3"}),
                    Catch::Contains("no friction for joint 'joint3'"));
  const auto dir = test::scratch_dir("friction-truth");
  const std::string bad = (dir / "bad.truth.yaml").string();
  std::ofstream(bad)
      << "format: ident-truth/1\nfriction:\n  format: ident-friction/1\n  model: odd\n  joints:\n"
         "    - {name: a, coulomb: 2, static: 1, viscous: [0, 0, 1]}\n";
  CHECK_THROWS_WITH(read_friction_truth(bad, {"a"}),
                    Catch::Contains(bad + ":6:") && Catch::Contains("must be >= coulomb"));
}

namespace {

/// As test_sim.cpp: max |tau - (M q'' + C dq + g) - tau_f| over slip samples, q'' from the exact
/// Euler update (one physics step per sample).
double inverse_dynamics_gap(const RobotModel& model, const SimResult& r) {
  DynamicsWorkspace ws(model);
  const Log& log = r.log;
  double worst = 0.0;
  for (std::size_t k = 0; k + 1 < log.n_samples(); ++k) {
    const auto c = static_cast<Eigen::Index>(k);
    bool transition = false;
    for (int j = 0; j < model.dof(); ++j)
      transition = transition || log.dq(j, c) == 0.0 || log.dq(j, c + 1) == 0.0;
    if (transition) continue;
    const VectorXd qdd = (log.dq.col(c + 1) - log.dq.col(c)) / (log.t[k + 1] - log.t[k]);
    compute_mass_matrix(model, ws, log.q.col(c));
    compute_coriolis(model, ws, log.q.col(c), log.dq.col(c));
    compute_gravity(model, ws, log.q.col(c));
    const VectorXd u = log.tau.col(c) - (ws.M * qdd + ws.c + ws.g);
    worst = std::max(worst, (u - r.tau_f.col(c) - r.tau_c.col(c)).cwiseAbs().maxCoeff());
  }
  return worst;
}

}  // namespace

TEST_CASE("ident simulate --perturb-inertials / --true-robot / --friction-truth",
          "[sim][true_model][cli]") {
  const auto dir = test::scratch_dir("true-model");
  const std::string nominal_path = test::source_path("models/planar2/robot.yaml");
  const std::string t = (dir / "t.robot.yaml").string();
  const auto r = test::run_ident(
      "simulate --robot " + nominal_path + " --perturb-inertials 5 --write-true-robot " + t +
      " --excitation fourier --duration 3 --seed 4 --out " + (dir / "a.csv").string());
  REQUIRE(r.code == 0);
  const YAML::Node a = YAML::LoadFile((dir / "a.truth.yaml").string());
  CHECK(a["robot"].as<std::string>() == nominal_path);
  CHECK(a["true_robot"].as<std::string>() == t);
  CHECK(a["true_urdf"].as<std::string>() == (dir / "t.urdf").string());

  const RobotModel nominal = RobotModel::load(nominal_path);
  const RobotModel truth = RobotModel::load(t);
  const VectorXd pi = perturb_inertials(nominal, 5);
  for (int k = 0; k < 2; ++k)
    CHECK(truth.bodies()[static_cast<std::size_t>(k)].mass == Approx(pi[10 * k]).epsilon(1e-12));

  // The physics runs on the true model, the controller on the nominal one; the friction is the
  // first run's.
  SimOptions o;
  o.excitation = Excitation::kFourier;
  o.duration = 3.0;
  o.substeps = 1;
  o.sensors.encoder_counts_per_rev = 0;
  o.sensors.velocity_filter_hz = 0;
  o.sensors.current_noise = 0;
  o.sensors.current_resolution = 0;
  o.truth_columns = true;
  o.controller_model = &nominal;
  o.friction = read_friction_truth((dir / "a.truth.yaml").string(), {"joint1", "joint2"});
  const SimResult s = simulate(truth, o);
  CHECK(inverse_dynamics_gap(truth, s) < 1e-7);
  CHECK(inverse_dynamics_gap(nominal, s) > 0.05);
  CHECK(s.friction[1].positive.coulomb == o.friction[1].positive.coulomb);

  // A second run with another seed shares the first one's friction truth.
  const auto r2 = test::run_ident("simulate --robot " + nominal_path + " --true-robot " + t +
                                  " --friction-truth " + (dir / "a.truth.yaml").string() +
                                  " --excitation fourier --duration 3 --seed 9 --out " +
                                  (dir / "b.csv").string());
  REQUIRE(r2.code == 0);
  const YAML::Node b = YAML::LoadFile((dir / "b.truth.yaml").string());
  CHECK(b["true_robot"].as<std::string>() == t);
  for (std::size_t j = 0; j < 2; ++j) {
    CHECK(b["friction"]["joints"][j]["coulomb"].as<double>() ==
          a["friction"]["joints"][j]["coulomb"].as<double>());
    CHECK(b["friction"]["joints"][j]["viscous"][2].as<double>() ==
          a["friction"]["joints"][j]["viscous"][2].as<double>());
  }
  // Bad combinations: one-line usage errors, nothing written.
  const auto r3 =
      test::run_ident("simulate --robot " + nominal_path + " --true-robot " + t +
                      " --perturb-inertials 2 --write-true-robot " +
                      (dir / "u.robot.yaml").string() + " --out " + (dir / "c.csv").string());
  CHECK(r3.code != 0);
  CHECK(r3.err.find("exclude each other") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "c.csv"));
  CHECK_FALSE(std::filesystem::exists(dir / "u.robot.yaml"));
}
