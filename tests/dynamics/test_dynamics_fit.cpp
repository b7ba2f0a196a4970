// fit_dynamics on synthetic logs of an arm whose true inertials differ from its URDF: the
// corrected model predicts held-out torques as well as the truth does, friction is recovered
// within the tolerances, and every identified body is realizable.

#include <catch2/catch.hpp>

#include <algorithm>
#include <limits>

#include "../support/paths.hpp"
#include "ident/dynamics/dynamics_fit.hpp"
#include "ident/dynamics/pseudo_inertia.hpp"
#include "synthetic_log.hpp"

using namespace ident;
using Eigen::VectorXd;

TEST_CASE("log-Cholesky coordinates: theta = 0 is the reference, the divergence is exact",
          "[dynamics][consistency]") {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-0.7, 0.7);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector10d p0 = test::random_body(rng);
    const Eigen::Matrix4d J0 = pseudo_inertia(p0);
    REQUIRE((parameters_from_pseudo_inertia(J0) - p0).norm() <= 1e-12 * p0.norm());
    const Eigen::Matrix4d U0 = upper_cholesky(J0);
    CHECK((U0 * U0.transpose() - J0).norm() <= 1e-12 * J0.norm());
    double zero[10] = {0};
    CHECK((log_cholesky_parameters(U0, zero) - p0).norm() <= 1e-12 * p0.norm());
    double theta[10];
    for (double& t : theta) t = u(rng);
    const Vector10d p = log_cholesky_parameters(U0, theta);
    CHECK(realizability_margin(p) > 0.0);
    double r[10];
    divergence_residuals(theta, r);
    double d = 0.0;
    for (double v : r) d += 0.5 * v * v;
    CHECK(d == Approx(entropic_divergence(pseudo_inertia(p), J0)).epsilon(1e-9));
  }
  // A body violating the triangle inequality is not realizable.
  Vector10d bad = body_inertial_parameters(1.0, Eigen::Vector3d::Zero(),
                                           Eigen::Vector3d(1.0, 1.0, 3.0).asDiagonal());
  CHECK(realizability_margin(bad) < 0.0);
}

TEST_CASE("wrong URDF: the corrected model predicts like the truth, friction recovered",
          "[dynamics][fit]") {
  const RobotModel nominal = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  const int n = nominal.dof();
  const VectorXd pi_true = test::perturbed_parameters(nominal, 17);
  test::SyntheticFriction fr{VectorXd(n), VectorXd(n)};
  fr.coulomb << 12.0, 11.0, 6.0, 2.5, 2.2, 2.0;
  fr.viscous << 9.0, 8.0, 4.0, 1.2, 1.0, 0.9;
  const double noise = 0.05;  // N·m
  const std::vector<Log> fit_logs = {
      test::synthetic_log(nominal, pi_true, fr, 60.0, 250.0, noise, 1)};
  const std::vector<Log> held_out = {
      test::synthetic_log(nominal, pi_true, fr, 30.0, 250.0, noise, 2)};
  DynamicsFitOptions o;
  o.base.samples = 1000;
  const DynamicsFitResult res = fit_dynamics(nominal, fit_logs, o);
  INFO(res.ceres_report);
  for (int k = 0; k < n; ++k)
    CHECK(realizability_margin(res.corrected.pi.segment<10>(10 * k)) > 0.0);
  CHECK(res.corrected.pi.tail(n).minCoeff() >= 0.0);

  // The truth with its own friction, evaluated by the same row preparation, is the reference.
  DynamicsParameters truth{pi_true, {}};
  for (int j = 0; j < n; ++j) {
    VectorXd th = VectorXd::Zero(friction_parameter_count(o.friction, o.offset));
    th[0] = fr.coulomb[j];
    th[4] = fr.viscous[j];
    truth.friction.push_back(th);
  }
  const auto p_true = predict_dynamics(nominal, held_out, truth, o, res.slip_speed);
  const auto p_nom = predict_dynamics(nominal, held_out, res.nominal, o, res.slip_speed);
  std::vector<PredictionSeries> series;
  const auto p_cor = predict_dynamics(nominal, held_out, res.corrected, o, res.slip_speed, &series);
  // The rows plotted are the rows the table sums up: their rms, computed here from the series, is
  // the Gram-matrix rms of the table.
  REQUIRE(series.size() == static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const PredictionSeries& s = series[static_cast<std::size_t>(j)];
    REQUIRE(s.t.size() == p_cor[static_cast<std::size_t>(j)].rows);
    double ss = 0.0;
    for (std::size_t i = 0; i < s.t.size(); ++i)
      ss += (s.measured[i] - s.predicted[i]) * (s.measured[i] - s.predicted[i]);
    CHECK(std::sqrt(ss / static_cast<double>(s.t.size())) ==
          Approx(p_cor[static_cast<std::size_t>(j)].rms).epsilon(1e-6));
  }
  for (int j = 0; j < n; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    INFO("joint " << j + 1 << ": rms true " << p_true[uj].rms << " nominal " << p_nom[uj].rms
                  << " corrected " << p_cor[uj].rms);
    // The corrected model's error is the truth's (noise and q'' estimation) within 20 %, and far
    // below the nominal model's.
    CHECK(p_cor[uj].rms <= 1.2 * p_true[uj].rms + 0.01);
    CHECK(p_cor[uj].r2 >= p_true[uj].r2 - 0.005);
    // Friction within the tolerances: Coulomb 3 %, viscous 5 %.
    const VectorXd& th = res.corrected.friction[uj];
    CHECK(th[0] == Approx(fr.coulomb[j]).epsilon(0.03));
    CHECK(th[4] == Approx(fr.viscous[j]).epsilon(0.05));
  }
  double nominal_worst = 0.0;
  for (int j = 0; j < n; ++j)
    nominal_worst = std::max(nominal_worst, p_nom[static_cast<std::size_t>(j)].rms /
                                                p_true[static_cast<std::size_t>(j)].rms);
  CHECK(nominal_worst > 3.0);  // the perturbation is visible: the test can fail
}

TEST_CASE("a log that does not move a joint leaves its directions held at the URDF",
          "[dynamics][fit]") {
  const RobotModel nominal = RobotModel::load(test::source_path("models/planar2/robot.yaml"));
  const VectorXd pi_true = test::perturbed_parameters(nominal, 3);
  test::SyntheticFriction fr{VectorXd::Constant(2, 1.0), VectorXd::Constant(2, 0.5)};
  Log log = test::synthetic_log(nominal, pi_true, fr, 30.0, 250.0, 0.01, 4);
  // Freeze joint 2 at 0.4 rad: recompute its torque at rest for that pose is not needed for the
  // check (only the excitation is), so keep q2 constant and dq2 = 0.
  log.q.row(1).setConstant(0.4);
  log.dq.row(1).setZero();
  DynamicsFitOptions o;
  const DynamicsFitResult res = fit_dynamics(nominal, {log}, o);
  CHECK(!res.held.empty());
  bool noted = false;
  for (const auto& s : res.notes) noted = noted || s.find("held at the URDF") != std::string::npos;
  CHECK(noted);
  // A held direction's LS value is the URDF's along it.
  for (int h : res.held) {
    const VectorXd v = res.excitation.directions.col(h);
    const VectorXd G = res.base.gram * v;  // G_random-dual of the direction
    CHECK(std::abs(G.dot(res.beta_ls - res.beta_urdf)) <=
          1e-6 * std::max(1.0, std::abs(G.dot(res.beta_urdf))));
  }
}

TEST_CASE("drive gains from a known payload mass", "[dynamics][gains]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  const int n = model.dof();
  const VectorXd pi = model.inertial_parameters();
  test::SyntheticFriction fr{VectorXd::Constant(n, 3.0), VectorXd::Constant(n, 2.0)};
  const double mass = 2.805;
  const Eigen::Vector3d com(0.01, -0.02, 0.06);
  const RobotModel loaded = model.with_payload(mass, com, 0.002 * Eigen::Matrix3d::Identity());
  Log free = test::synthetic_log(model, pi, fr, 60.0, 200.0, 0.05, 21);
  Log load = test::synthetic_log(model, loaded.inertial_parameters(), fr, 60.0, 200.0, 0.05, 21);
  VectorXd s_true(n);
  s_true << 1.08, 0.95, 1.03, 0.9, 1.1, 1.0;
  for (Log* l : {&free, &load}) {
    l->tau = s_true.cwiseInverse().asDiagonal() * l->tau;  // the log's torque uses the wrong gains
    l->tau_from_current = true;
  }
  DynamicsFitOptions o;
  o.base.samples = 1000;
  const DriveGainResult g = calibrate_drive_gains(model, {free}, {load}, mass, o);
  for (int j = 0; j < n; ++j) {
    INFO("joint " << j + 1 << " scale " << g.scale[j] << " true " << s_true[j]);
    // Joint 1 (vertical axis) sees the payload through inertia only: looser.
    CHECK(g.scale[j] == Approx(s_true[j]).epsilon(j == 0 ? 0.05 : 0.02));
  }
  CHECK((g.payload_com - com).norm() < 0.01);
}

TEST_CASE("a non-realizable URDF body is named in a note and the result is realizable",
          "[dynamics][fit]") {
  const RobotModel base = RobotModel::load(test::source_path("models/planar2/robot.yaml"));
  VectorXd pi = base.inertial_parameters();
  // Body 2: principal moments 0.001, 0.001, 0.08 about the CoM violate the triangle inequality.
  pi.segment<10>(10) = body_inertial_parameters(1.5, Eigen::Vector3d(0.4, 0, 0),
                                                Eigen::Vector3d(0.001, 0.001, 0.08).asDiagonal());
  const RobotModel nominal = base.with_inertial_parameters(pi);
  test::SyntheticFriction fr{VectorXd::Constant(2, 1.0), VectorXd::Constant(2, 0.5)};
  const Log log = test::synthetic_log(base, base.inertial_parameters(), fr, 20.0, 250.0, 0.01, 6);
  const DynamicsFitResult res = fit_dynamics(nominal, {log}, DynamicsFitOptions{});
  bool named = false;
  for (const auto& s : res.notes)
    named = named || (s.find("'link2'") != std::string::npos &&
                      s.find("not physically realizable") != std::string::npos);
  CHECK(named);
  for (int k = 0; k < 2; ++k)
    CHECK(realizability_margin(res.corrected.pi.segment<10>(10 * k)) > 0.0);
}

TEST_CASE("the velocity window chosen by cross-validation avoids the q'' noise of a short span",
          "[dynamics][window]") {
  // Encoder noise on q: a double difference over 8 ms (+-1 sample at 250 Hz) turns 2e-4 rad of
  // noise into q'' noise of ~2e-4 / (4e-3)^2 ~ 12 rad/s², which dwarfs the motion's q'' (< 10);
  // over 64 ms it is 64x smaller. The choice must not be the short window, and what it picks
  // must predict the held-out half at least as well as the short window does.
  const RobotModel model = RobotModel::load(test::source_path("models/planar2/robot.yaml"));
  const VectorXd pi = model.inertial_parameters();
  test::SyntheticFriction fr{VectorXd::Constant(2, 1.0), VectorXd::Constant(2, 0.5)};
  Log log = test::synthetic_log(model, pi, fr, 40.0, 250.0, 0.01, 5);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 2e-4);
  for (Eigen::Index k = 0; k < log.q.cols(); ++k)
    for (Eigen::Index j = 0; j < log.q.rows(); ++j) log.q(j, k) += noise(rng);
  DynamicsFitOptions o;
  o.base.samples = 500;
  const VelocityWindowChoice c = choose_velocity_window(model, {log}, o, {0.008, 0.032, 0.064});
  INFO("scores " << c.score[0] << " " << c.score[1] << " " << c.score[2]);
  REQUIRE(c.tried.size() == 3);
  CHECK(c.window > 0.008);
  CHECK(c.score[0] > 1.5 * *std::min_element(c.score.begin(), c.score.end()));
}

TEST_CASE("the velocity window: the shortest candidate within the tolerance of the best score",
          "[dynamics][window]") {
  const std::vector<double> w{0.01, 0.02, 0.04, 0.08, 0.16};
  const double inf = std::numeric_limits<double>::infinity();
  // A designed 100 Hz log of bench/excite_vs_random (Panda, seed 202): 0.08 s scored 0.5 % below
  // 0.01 s, and predicted the held-out log 1.4-3.5x worse per joint than 0.01 s did.
  CHECK(shortest_window_within(w, {0.2906, 0.2906, 0.2908, 0.2892, 0.3765}, kWindowTolerance) ==
        0.01);
  // The real UR10e's 17 logs (docs/dynamics.md §3): 0.08 s is 22 % below 0.04 s.
  CHECK(shortest_window_within(w, {1.15, 1.15, 1.06, 0.83, 0.86}, kWindowTolerance) == 0.08);
  // The real Panda's: 0.04 s is 8.3 % above the best, 0.08 s and 0.16 s tie.
  CHECK(shortest_window_within(w, {0.7858, 0.4356, 0.2589, 0.239, 0.2391}, kWindowTolerance) ==
        0.08);
  // A candidate whose fold failed (inf) is never chosen; order of the candidates does not matter.
  CHECK(shortest_window_within({0.04, 0.01, 0.02}, {0.5, inf, 0.49}, kWindowTolerance) == 0.02);
  CHECK(shortest_window_within(w, {1.0, 1.0, 1.0, 1.0, 1.0}, 0.0) == 0.01);
}
