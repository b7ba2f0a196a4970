// The runtime detector: allocation-free and exception-free per cycle, faults flagged, and
// collisions found on simulated runs whose truth is known (seeds other than the shipped ones).

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "../support/alloc_counter.hpp"
#include "../support/paths.hpp"
#include "../support/truth_friction.hpp"
#include "ident/fit/friction_fit.hpp"
#include "ident/runtime/detector_config.hpp"
#include "ident/sim/simulator.hpp"

using namespace ident;
using namespace ident::runtime;
using Eigen::VectorXd;

namespace {

using test::truth_friction;

DetectorConfig constant_thresholds(int n, double th) {
  DetectorConfig c;
  c.thresholds = {VectorXd::Constant(n, th), VectorXd::Constant(n, th), VectorXd::Zero(n)};
  return c;
}

}  // namespace

TEST_CASE("Detector::update allocates nothing and throws nothing per cycle", "[runtime][alloc]") {
  const RobotModel model = RobotModel::load(test::source_path("models/panda/robot.yaml"));
  sim::SimOptions o;
  o.duration = 5.0;
  o.excitation = sim::Excitation::kCollision;
  o.sensors.log_current = false;
  const auto run = sim::simulate(model, o);
  // The base model, and the same with all three terms (Stribeck, temperature, load) and an
  // asymmetric model with them, through both update()s (without and with temperatures).
  FrictionSet base = truth_friction(run.friction);
  FrictionSet terms = base;
  terms.terms = {true, true, true};
  for (JointFrictionParameters& p : terms.joints) {
    p.reference_temperature = 30.0;
    for (FrictionSide* s : {&p.positive, &p.negative}) {
      s->stribeck_velocity = 0.03;
      s->stribeck_exponent = 1.5;
      s->temperature = {-0.01, -0.012, {0.0, 0.0, -1e-3}};
      s->load = 0.01;
    }
  }
  FrictionSet asym = terms;
  asym.model = FrictionModelType::kAsymmetric;
  asym.joints[0].negative.coulomb *= 0.8;
  const Log& log = run.log;
  const VectorXd temperature = VectorXd::LinSpaced(7, 25.0, 40.0);
  VectorXd some_nan = temperature;
  some_nan[2] = std::numeric_limits<double>::quiet_NaN();
  const VectorXd nan = VectorXd::Constant(7, std::numeric_limits<double>::quiet_NaN());
  for (const FrictionSet* f : {&base, &terms, &asym}) {
    Detector det(model, *f, constant_thresholds(7, 5.0));
    det.update(log.t[0], log.q.col(0), log.dq.col(0), log.tau.col(0),
               log.dq_des.col(0));  // warm-up
    test::AllocationCounter counter;
    for (Eigen::Index k = 1; k < static_cast<Eigen::Index>(log.n_samples()); ++k) {
      const auto i = static_cast<std::size_t>(k);
      if (k % 3 == 0) {
        det.update(log.t[i], log.q.col(k), log.dq.col(k), log.tau.col(k), log.dq_des.col(k));
      } else {
        det.update(log.t[i], log.q.col(k), log.dq.col(k), log.tau.col(k), log.dq_des.col(k),
                   k % 3 == 1 ? temperature : some_nan);
      }
    }
    // Faulty cycles take the same path without allocating either.
    det.update(log.t.back(), log.q.col(0), nan, log.tau.col(0), log.dq_des.col(0));
    det.update(log.t.back() + 10.0, log.q.col(0), log.dq.col(0), log.tau.col(0), log.dq_des.col(0),
               temperature);
    det.update(log.t.back() + 10.0, log.q.col(0), log.dq.col(0), log.tau.col(0), log.dq_des.col(0),
               temperature.head(3));  // wrong size: a fault
    CHECK(det.output().faults == kFaultSize);
    CHECK(counter.count() == 0);
  }
}

TEST_CASE("bad input is flagged as a fault and never used", "[runtime][faults]") {
  const RobotModel model = RobotModel::load(test::source_path("models/planar2/robot.yaml"));
  FrictionSet f;
  f.joints.assign(2, JointFrictionParameters{});
  f.velocity_deadband = VectorXd::Constant(2, 0.01);
  DetectorConfig c = constant_thresholds(2, 1.0);
  c.drive_limit = VectorXd::Constant(2, 50.0);
  Detector det(model, f, c);
  const VectorXd z = VectorXd::Zero(2),
                 g = (VectorXd(2) << -30.411, -5.886).finished();  // holds q = 0
  CHECK(det.update(0.000, z, z, g, z).faults == kFaultNone);
  CHECK(det.update(0.001, z, z, g, z).faults == kFaultNone);
  CHECK(det.update(0.002, z, z, g, z).valid);
  const VectorXd bad = (VectorXd(2) << 0.0, std::numeric_limits<double>::infinity()).finished();
  const auto& o1 = det.update(0.003, z, bad, g, z);
  CHECK(o1.faults == kFaultNonFinite);
  CHECK_FALSE(o1.valid);
  CHECK_FALSE(o1.collision);
  CHECK(det.update(0.002, z, z, g, z).faults == kFaultTimeBackwards);
  CHECK(det.update(0.004, z, z, (VectorXd(2) << 60.0, 0.0).finished(), z).faults ==
        kFaultSaturated);
  // A gap > max_step: flagged until kConfirmSamples samples continue from it, then a restart.
  CHECK(det.update(1.0, z, z, g, z).faults == kFaultTimeJump);
  CHECK(det.update(1.001, z, z, g, z).faults == kFaultTimeJump);
  const auto& o2 = det.update(1.002, z, z, g, z);
  CHECK(o2.faults == kFaultNone);
  CHECK(o2.restarted);
  CHECK_FALSE(o2.valid);
  CHECK(det.update(1.0025, VectorXd::Zero(3), z, g, z).faults == kFaultSize);
  // After all that, a robot holding still with the right torque shows no external torque.
  for (int k = 3; k < 200; ++k) det.update(1.0 + 0.001 * k, z, z, g, z);
  CHECK(det.output().valid);
  CHECK(det.output().tau_ext.cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE(
    "simulated collisions are detected, isolated on or before the touched link, with no false "
    "alarm",
    "[runtime][detect]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  // Friction identified as a user would: on a collision-free friction run.
  sim::SimOptions fo;
  fo.duration = 60.0;
  fo.seed = 101;
  const auto friction_run = sim::simulate(model, fo);
  FrictionFitOptions fit;
  fit.model = FrictionModelType::kOdd;
  const FrictionFitResult fitted = fit_friction(model, {friction_run.log}, fit);
  const FrictionSet friction = friction_set(fitted.file);
  // Thresholds from another collision-free run, then a run with contacts.
  sim::SimOptions co;
  co.excitation = sim::Excitation::kCollision;
  co.duration = 60.0;
  co.seed = 102;
  const auto calibration = sim::simulate(model, co);
  DetectorConfig cfg = detector_config(fitted.file);
  cfg.thresholds = auto_thresholds(model, friction, cfg, {calibration.log}, 1.5, 0.02);
  co.seed = 103;
  co.random_pulses = 8;
  co.random_pulse_force = 60.0;
  const auto hits = sim::simulate(model, co);
  Detector det(model, friction, cfg);
  const ReplayResult r = replay(det, hits.log, 0.2);
  INFO("events " << r.events.size() << ", contacts " << hits.contacts.size());
  // A contact is detectable when its true joint torque clearly exceeds a threshold: twice it, as
  // the observer's filter K/(s+K) takes part of a 50-300 ms pulse's peak away. (A force through
  // the joint axes makes little torque however large it is.)
  std::size_t detectable = 0, detected = 0;
  for (const auto& c : hits.contacts) {
    double ratio = 0.0;
    for (std::size_t k = 0; k < hits.log.n_samples(); ++k) {
      if (hits.log.t[k] < c.onset || hits.log.t[k] > c.end) continue;
      ratio = std::max(ratio, hits.tau_c.col(static_cast<Eigen::Index>(k))
                                  .cwiseAbs()
                                  .cwiseQuotient(cfg.thresholds.moving)
                                  .maxCoeff());
    }
    const DetectionEvent* found = nullptr;
    for (const auto& e : r.events) {
      if (e.t_detect >= c.onset && e.t_detect <= c.end + 0.05) found = &e;
    }
    INFO("contact on body " << c.body << " at " << c.onset << " s, " << c.peak_force
                            << " N, |tau_c| / threshold " << ratio);
    if (ratio >= 2.0) {
      ++detectable;
      CHECK(found != nullptr);
    }
    if (!found) continue;
    ++detected;
    CHECK(found->joint <= c.body);  // isolation: contact on link `joint` or beyond
    CHECK(found->t_detect - c.onset < 0.1);
  }
  CHECK(detectable >= hits.contacts.size() / 2);
  // Every event belongs to a contact: no false alarm.
  for (const auto& e : r.events) {
    bool explained = false;
    for (const auto& c : hits.contacts)
      explained = explained || (e.t_detect >= c.onset && e.t_detect <= c.end + 0.3);
    CHECK(explained);
  }
}

TEST_CASE("the rest threshold applies once a joint has stayed in its deadband for 3/K",
          "[runtime][thresholds]") {
  // Joint 1 of the Panda moves at 0.2 rad/s, reverses through its deadband in 3 samples (1 kHz),
  // moves again, then stops and stays. K = 20 1/s: 3/K = 0.15 s. Rest threshold 1, moving 5 +
  // 10 |dq|: the threshold in force says which one applied.
  const RobotModel model = RobotModel::load(test::source_path("models/panda/robot.yaml"));
  const int n = model.dof();
  FrictionSet f;
  f.model = FrictionModelType::kOdd;
  f.joints.assign(static_cast<std::size_t>(n), JointFrictionParameters{});
  f.velocity_deadband = VectorXd::Constant(n, 0.01);
  const auto run = [&](double settle) {
    DetectorConfig c;
    c.observer_gain = VectorXd::Constant(1, 20.0);
    c.thresholds = {VectorXd::Constant(n, 1.0), VectorXd::Constant(n, 5.0),
                    VectorXd::Constant(n, 10.0)};
    c.rest_settle = settle;
    c.velocity_margin = 0.0;
    Detector det(model, f, c);
    VectorXd q = VectorXd::Zero(n), dq = VectorXd::Zero(n);
    const VectorXd tau = VectorXd::Zero(n);
    std::vector<double> th;
    std::vector<int> settled;
    for (int k = 0; k < 600; ++k) {
      // 0-99: +0.2; 100-102: 0.008, 0, -0.008 (the reversal); 103-199: -0.2; then at rest.
      dq[0] = k < 100 ? 0.2 : k < 103 ? 0.008 * (101 - k) : k < 200 ? -0.2 : 0.0;
      q[0] += 1e-3 * dq[0];
      const DetectorOutput& o = det.update(1e-3 * k, q, dq, tau, dq);
      th.push_back(o.threshold[0]);
      settled.push_back(o.settled[0]);
    }
    return std::make_pair(th, settled);
  };
  const auto [th, settled] = run(-1.0);  // the default: 3/K
  CHECK(th[50] == Approx(5.0 + 10.0 * 0.2));
  for (int k = 100; k < 103; ++k) {
    INFO("reversal sample " << k);
    CHECK(settled[static_cast<std::size_t>(k)] == 0);
    CHECK(th[static_cast<std::size_t>(k)] == Approx(5.0 + 10.0 * std::abs(0.008 * (101 - k))));
  }
  // At rest from sample 200 (t = 0.2 s): moving threshold until t = 0.35 s, rest after.
  CHECK(settled[349] == 0);
  CHECK(th[349] == Approx(5.0));
  CHECK(settled[350] == 1);
  CHECK(th[350] == 1.0);
  CHECK(th[599] == 1.0);
  // rest_settle 0: the rest threshold at once, in the reversal too.
  const auto [th0, settled0] = run(0.0);
  CHECK(settled0[101] == 1);
  CHECK(th0[101] == 1.0);
  CHECK(th0[200] == 1.0);
}
