// The runtime detector with friction terms (Stribeck, temperature, load): runtime_friction is the
// model's formula at the cycle's temperature and transmitted torque, and the detector uses them
// as docs/detector.md "Friction that changes" says (identities on simulated runs).

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "../support/paths.hpp"
#include "../support/truth_friction.hpp"
#include "ident/observe/friction_yaml.hpp"
#include "ident/runtime/detector.hpp"
#include "ident/sim/simulator.hpp"

using namespace ident;
using namespace ident::runtime;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

DetectorConfig constant_thresholds(int n, double th) {
  DetectorConfig c;
  c.thresholds = {VectorXd::Constant(n, th), VectorXd::Constant(n, th), VectorXd::Zero(n)};
  return c;
}

/// tau_ext over a log (n x N; columns the detector did not judge valid are 0). `temperature`:
/// n x N, or empty for update() without temperatures.
MatrixXd tau_ext_of(Detector& det, const Log& log, const MatrixXd& drive,
                    const MatrixXd& temperature = {}) {
  det.reset();
  const auto N = static_cast<Eigen::Index>(log.n_samples());
  MatrixXd out = MatrixXd::Zero(det.dof(), N);
  for (Eigen::Index k = 0; k < N; ++k) {
    const double t = log.t[static_cast<std::size_t>(k)];
    const DetectorOutput& o =
        temperature.size() == 0
            ? det.update(t, log.q.col(k), log.dq.col(k), drive.col(k), log.dq_des.col(k))
            : det.update(t, log.q.col(k), log.dq.col(k), drive.col(k), log.dq_des.col(k),
                         temperature.col(k));
    if (o.valid) out.col(k) = o.tau_ext;
  }
  return out;
}

sim::SimResult friction_run(const RobotModel& model, std::uint64_t seed) {
  sim::SimOptions o;
  o.duration = 8.0;
  o.seed = seed;
  o.sensors.log_current = false;
  return sim::simulate(model, o);
}

}  // namespace

TEST_CASE("runtime_friction with terms is the model's formula at T and tau_l", "[runtime][terms]") {
  FrictionSet f;
  f.model = FrictionModelType::kOdd;
  f.terms = {true, true, true};
  f.velocity_deadband = VectorXd::Constant(1, 0.002);
  JointFrictionParameters p;
  p.positive = {2.0, 3.0, {0.1, 0.2, 0.5}};
  p.positive.stribeck_velocity = 0.05;
  p.positive.stribeck_exponent = 2.0;
  p.positive.temperature = {-0.02, -0.03, {0.0, 0.0, -0.01}};
  p.positive.load = 0.04;
  p.negative = p.positive;
  p.reference_temperature = 30.0;
  f.joints = {p};
  // Slip at dq = 0.04 rad/s, T = 40 °C, tau_l = -25 N·m, by hand:
  //   tau_c(T, tau_l) = 2 - 0.2 + 0.04 * 25 = 2.8, tau_s(T) = 3 - 0.3 = 2.7, b3(T) = 0.4.
  const double dq = 0.04;
  const double e = std::exp(-std::pow(dq / 0.05, 2.0));
  const double slip = 2.8 + (2.7 - 2.8) * e + 0.1 * dq * dq * dq + 0.2 * dq * dq + 0.4 * dq;
  double hold = 0.0;
  CHECK(runtime_friction(f, 0, dq, dq, hold, 40.0, -25.0) == Approx(slip).epsilon(1e-13));
  CHECK(hold == 1.0);
  // At T_ref (NaN: no temperature) the temperature coefficients add nothing.
  const double e2 = std::exp(-std::pow(0.1 / 0.05, 2.0));
  const double at_ref = -(2.0 + 0.04 * 10.0 + (3.0 - 2.4) * e2) - 0.1 * 1e-3 - 0.2 * 0.01 - 0.05;
  CHECK(runtime_friction(f, 0, -0.1, -0.1, hold, kNaN, 10.0) == Approx(at_ref).epsilon(1e-13));
  CHECK(runtime_friction(f, 0, -0.1, -0.1, hold, 30.0, 10.0) == Approx(at_ref).epsilon(1e-13));
  CHECK(hold == -1.0);
  // Stick keeps the last slip's sign with tau_c(T, tau_l); breakaway is tau_s(T) sgn(dq_des).
  CHECK(runtime_friction(f, 0, 0.0, 0.0, hold, 20.0, 5.0) == Approx(-(2.2 + 0.2)));
  CHECK(runtime_friction(f, 0, 0.0, 0.5, hold, 20.0, 5.0) == Approx(3.3));
  CHECK(hold == 1.0);
  // A Stribeck velocity the data could not give (NaN): no dip; NaN coefficients count as 0.
  FrictionSet g = f;
  g.joints[0].positive.stribeck_velocity = kNaN;
  g.joints[0].positive.load = kNaN;
  g.joints[0].negative = g.joints[0].positive;
  const double no_dip = 1.8 + 0.1 * dq * dq * dq + 0.2 * dq * dq + 0.4 * dq;
  CHECK(runtime_friction(g, 0, dq, dq, hold, 40.0, -25.0) == Approx(no_dip).epsilon(1e-13));
}

TEST_CASE("the detector evaluates the temperature term at the cycle's temperature",
          "[runtime][terms]") {
  const RobotModel model = RobotModel::load(test::source_path("models/panda/robot.yaml"));
  const auto run = friction_run(model, 311);
  const Log& log = run.log;
  const int n = model.dof();
  const FrictionSet truth = test::truth_friction(run.friction);
  // A model identified cold (T_ref = 20 °C) whose friction at 40 °C is the truth: every
  // parameter 25 % higher at T_ref, falling linearly by 20 % of that over the 20 °C.
  FrictionSet cold = truth;
  cold.terms.temperature = true;
  FrictionSet cold_base = truth;  // the same model without the term: friction at T_ref always
  for (std::size_t j = 0; j < cold.joints.size(); ++j) {
    JointFrictionParameters& p = cold.joints[j];
    p.reference_temperature = 20.0;
    for (FrictionSide* s : {&p.positive, &p.negative}) {
      const FrictionSide x = *s;
      s->coulomb = 1.25 * x.coulomb;
      s->static_friction = 1.25 * x.static_friction;
      s->temperature.coulomb = -0.0125 * x.coulomb;
      s->temperature.static_friction = -0.0125 * x.static_friction;
      for (std::size_t i = 0; i < 3; ++i) {
        s->viscous[i] = 1.25 * x.viscous[i];
        s->temperature.viscous[i] = -0.0125 * x.viscous[i];
      }
    }
    cold_base.joints[j] = p;
  }
  const DetectorConfig cfg = constant_thresholds(n, 5.0);
  Detector det_truth(model, truth, cfg), det_cold(model, cold, cfg);
  Detector det_base(model, cold_base, cfg);
  const auto N = static_cast<Eigen::Index>(log.n_samples());
  const MatrixXd warm = MatrixXd::Constant(n, N, 40.0);
  const MatrixXd unknown = MatrixXd::Constant(n, N, kNaN);
  const MatrixXd ref = tau_ext_of(det_truth, log, log.tau);
  const MatrixXd at_ref = tau_ext_of(det_base, log, log.tau);
  // At 40 °C the cold model is the truth: the same residual to rounding (p + p_T dT vs p).
  CHECK((tau_ext_of(det_cold, log, log.tau, warm) - ref).cwiseAbs().maxCoeff() < 1e-9);
  // Without a temperature (update() without it, or NaN entries) it is the model at T_ref.
  CHECK((tau_ext_of(det_cold, log, log.tau) - at_ref).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((tau_ext_of(det_cold, log, log.tau, unknown) - at_ref).cwiseAbs().maxCoeff() < 1e-12);
  // ... which leaves the 25 % friction error in tau_ext (the test can tell the two apart).
  const double cold_error = (at_ref - ref).cwiseAbs().maxCoeff();
  INFO("largest tau_ext difference of the model at T_ref: " << cold_error << " N·m");
  CHECK(cold_error > 0.5);
}

TEST_CASE("the load term takes tau_l = drive torque - r, and in joint-torque mode no friction",
          "[runtime][terms]") {
  const RobotModel model = RobotModel::load(test::source_path("models/panda/robot.yaml"));
  const auto run = friction_run(model, 312);
  const Log& log = run.log;
  const int n = model.dof();
  const auto N = static_cast<Eigen::Index>(log.n_samples());
  const FrictionSet truth = test::truth_friction(run.friction);
  // A drive that also overcomes a load-dependent Coulomb friction mu |tau_l| in slip, tau_l the
  // torque the gear transmits (drive torque minus friction: the rigid-body torque here).
  const double mu = 0.05;
  MatrixXd drive = log.tau;
  for (Eigen::Index k = 0; k < N; ++k) {
    for (int j = 0; j < n; ++j) {
      const double dq = log.dq(j, k);
      if (std::abs(dq) < truth.velocity_deadband[j]) continue;
      const double tau_l = log.tau(j, k) - run.tau_f(j, k);
      drive(j, k) += mu * std::abs(tau_l) * (dq > 0.0 ? 1.0 : -1.0);
    }
  }
  FrictionSet load = truth;
  load.terms.load = true;
  for (JointFrictionParameters& p : load.joints) {
    p.positive.load = mu;
    p.negative.load = mu;
  }
  const DetectorConfig cfg = constant_thresholds(n, 5.0);
  Detector det_truth(model, truth, cfg), det_load(model, load, cfg);
  const MatrixXd ref = tau_ext_of(det_truth, log, log.tau);
  const MatrixXd without = tau_ext_of(det_truth, log, drive) - ref;
  const MatrixXd with = tau_ext_of(det_load, log, drive) - ref;
  // Judged in steady slip: the joint slipped over the last 100 ms (4 observer time constants at
  // K = 25/s). Where dq dips under the deadband the synthetic drive drops its extra torque at
  // once, a step both detectors see alike (the joint still moves: the truth has no such step).
  const Eigen::Index settle = 100;
  for (int j = 0; j < n; ++j) {
    double e0 = 0.0, e1 = 0.0;
    Eigen::Index slipping = 0;
    for (Eigen::Index k = 0; k < N; ++k) {
      slipping = std::abs(log.dq(j, k)) >= truth.velocity_deadband[j] ? slipping + 1 : 0;
      if (slipping <= settle) continue;
      e0 = std::max(e0, std::abs(without(j, k)));
      e1 = std::max(e1, std::abs(with(j, k)));
    }
    INFO("joint " << j + 1 << ", steady slip: tau_ext error without the load term " << e0
                  << " N·m, with it " << e1 << " N·m");
    // With the term, what remains is mu times the observer's own error in tau_l (r lags the
    // friction's changes): a tenth of the term, or mu x 0.2 N·m of lag on the wrist joints
    // whose term is itself a few hundredths of a N·m.
    CHECK(e1 <= 0.1 * e0 + mu * 0.2);
  }
  CHECK(without.cwiseAbs().maxCoeff() > 0.5);
  // Joint-torque mode uses no friction model, terms or not.
  DetectorConfig jt = cfg;
  jt.mode = DetectorMode::kJointTorque;
  Detector jt_base(model, truth, jt), jt_terms(model, load, jt);
  FrictionSet all = load;
  all.terms = {true, true, true};
  Detector jt_all(model, all, jt);
  const MatrixXd a = tau_ext_of(jt_base, log, log.tau);
  CHECK((tau_ext_of(jt_terms, log, log.tau) - a).cwiseAbs().maxCoeff() == 0.0);
  CHECK((tau_ext_of(jt_all, log, log.tau, MatrixXd::Constant(n, N, 60.0)) - a)
            .cwiseAbs()
            .maxCoeff() == 0.0);
}

TEST_CASE("friction_set carries the terms of a friction.yaml", "[runtime][terms]") {
  const std::string yaml =
      "format: ident-friction/1\nrobot: r.yaml\nmodel: asymmetric\nterms: [stribeck, load]\n"
      "velocity_deadband: [0.002]\nobserver_gain: [25]\njoints:\n  - name: j1\n"
      "    positive: {coulomb: 2, static: 3, viscous: [0, 0, 0.5], stribeck: {velocity: 0.05, "
      "exponent: 1.5}, load: 0.01}\n"
      "    negative: {coulomb: 1.5, static: 2.5, viscous: [0, 0, 0.4], stribeck: {velocity: "
      "null, exponent: 2}, load: 0.02}\n"
      "    not_identifiable: {stribeck.velocity: \"no low-speed samples\"}\n";
  const FrictionSet f = friction_set(parse_friction_yaml(yaml, "f.yaml"));
  CHECK(f.model == FrictionModelType::kAsymmetric);
  CHECK(f.terms == FrictionTerms{true, false, true});
  REQUIRE(f.joints.size() == 1);
  CHECK(f.joints[0].positive.stribeck_velocity == 0.05);
  CHECK(f.joints[0].positive.stribeck_exponent == 1.5);
  CHECK(std::isnan(f.joints[0].negative.stribeck_velocity));
  // Negative slip at 0.01 rad/s, tau_l = 10 N·m: no dip on that side (v_s null), load 0.02.
  double hold = 0.0;
  CHECK(runtime_friction(f, 0, -0.01, -0.01, hold, kNaN, 10.0) ==
        Approx(-(1.5 + 0.02 * 10.0) - 0.4 * 0.01).epsilon(1e-13));
  // Positive slip at v_s: the dip's weight exp(-1).
  CHECK(runtime_friction(f, 0, 0.05, 0.05, hold, kNaN, -10.0) ==
        Approx(2.1 + (3.0 - 2.1) * std::exp(-1.0) + 0.5 * 0.05).epsilon(1e-13));
}
