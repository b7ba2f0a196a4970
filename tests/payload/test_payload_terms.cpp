// fit_payload with a friction model that has terms (docs/detector.md "Friction that changes"):
// the slip rows subtract the friction at the log's temperature. Synthetic logs from ident's own
// dynamics (tests/payload/synthetic.hpp), friction falling 20 % over a 20 °C warm-up.

#include <catch2/catch.hpp>

#include <cstdio>
#include <random>

#include "../support/paths.hpp"
#include "ident/payload/payload_fit.hpp"
#include "synthetic.hpp"

using namespace ident;
using Eigen::VectorXd;

namespace {

const double kMass = 2.5;
const Eigen::Vector3d kCom(0.03, -0.05, 0.12);

/// The log of test_payload_fit's dynamic case, with friction of the temperature term (T_ref =
/// 25 °C, every parameter -1 %/°C) and, with `mu` > 0, of the load term on the true transmitted
/// torque; the joints warm from 25 to 45 °C over the log (temp<j>).
Log warm_log(const RobotModel& model, const RobotModel& truth,
             const std::vector<JointFrictionParameters>& fr, const FrictionTerms& terms) {
  const int n = model.dof();
  test::RestToRest motion;
  std::mt19937 pose_rng(11);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  for (int i = 0; i < 4; ++i) {
    VectorXd q(n);
    for (int j = 0; j < n; ++j) q[j] = u(pose_rng);
    motion.poses.push_back(q);
  }
  motion.move = 3.0;
  motion.extra = [n](double t, VectorXd& q, VectorXd& dq, VectorXd& ddq) {
    for (int j = 0; j < n; ++j) {
      const double a = j >= 3 ? 0.6 : 0.2, w = 2.0 + 0.7 * j;
      q[j] = a * std::sin(w * t);
      dq[j] = a * w * std::cos(w * t);
      ddq[j] = -a * w * w * std::sin(w * t);
    }
  };
  const double duration = motion.duration();
  const auto temperature_at = [duration](double t) { return 25.0 + 20.0 * t / duration; };
  std::mt19937 rng(7);
  std::vector<double> t = test::jittered_times(duration, 0.001, 0.2, rng);
  int rest_index = -1;
  auto move = [&](double tk, VectorXd& q, VectorXd& dq, VectorXd& ddq) {
    motion.eval(tk, q, dq, ddq, rest_index);
  };
  auto add_u = [&](double tk, const VectorXd&, const VectorXd& dq, VectorXd& tau) {
    for (int j = 0; j < n; ++j) {
      FrictionInput in;
      in.region = Region::kSlip;
      in.dq = dq[j];
      in.temperature = temperature_at(tk);
      in.load_torque = tau[j];  // the rigid-body torque, before friction is added
      tau[j] += dq[j] != 0.0 ? friction_torque(FrictionModelType::kOdd, terms,
                                               fr[static_cast<std::size_t>(j)], false, in)
                             : 0.0;
    }
  };
  Log log = test::inverse_dynamics_log(truth, std::move(t), move, add_u);
  log.has_temperature = true;
  log.temperature.resize(n, static_cast<Eigen::Index>(log.n_samples()));
  for (std::size_t k = 0; k < log.n_samples(); ++k) {
    log.temperature.col(static_cast<Eigen::Index>(k)).setConstant(temperature_at(log.t[k]));
  }
  return log;
}

std::vector<JointFrictionParameters> warm_friction(const RobotModel& model, double mu) {
  std::vector<JointFrictionParameters> fr = test::synthetic_friction(model);
  for (JointFrictionParameters& p : fr) {
    p.reference_temperature = 25.0;
    FrictionSide& s = p.positive;
    s.temperature = {-0.01 * s.coulomb,
                     -0.01 * s.static_friction,
                     {-0.01 * s.viscous[0], -0.01 * s.viscous[1], -0.01 * s.viscous[2]}};
    s.load = mu;
    p.negative = s;
  }
  return fr;
}

bool has_note(const PayloadFitResult& r, const std::string& text) {
  for (const auto& n : r.notes)
    if (n.find(text) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST_CASE("payload fit subtracts the friction at the log's temperature", "[payload][terms]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  Eigen::Matrix3d I;
  I << 0.020, 0.002, -0.001, 0.002, 0.030, 0.0015, -0.001, 0.0015, 0.015;
  const RobotModel truth = model.with_payload(kMass, kCom, I);
  FrictionTerms temp;
  temp.temperature = true;
  const auto fr = warm_friction(model, 0.0);
  const Log log = warm_log(model, truth, fr, temp);
  FrictionFile file = test::friction_file(model, fr, {});
  file.terms = temp;
  PayloadFitOptions o;
  o.inertia = true;
  const PayloadFitResult r = fit_payload(model, {log}, file, o);
  // Without the log's temperatures the model is taken at T_ref: up to 20 % too much friction.
  Log cold = log;
  cold.has_temperature = false;
  cold.temperature.resize(0, 0);
  const PayloadFitResult rc = fit_payload(model, {cold}, file, o);
  const double e = 1000.0 * (r.value.com - kCom).norm();
  const double ec = 1000.0 * (rc.value.com - kCom).norm();
  std::printf(
      "[payload] warm-up log, temperature term: mass %.5f kg (true %.1f), com error %.3f mm; "
      "without the log's temperatures: mass %.4f kg, com error %.2f mm\n",
      r.value.mass, kMass, e, rc.value.mass, ec);
  REQUIRE(r.identifiable);
  // Exact data and the friction law of the data: as exact as the payload fit's own test.
  CHECK(std::abs(r.value.mass - kMass) < 1e-3 * kMass);
  CHECK(e < 0.05);
  CHECK(!has_note(r, "no temperature"));
  CHECK(has_note(rc,
                 "no temperature (temp<j> columns): the friction model's temperature term "
                 "is taken at its reference temperature"));
  CHECK(std::abs(rc.value.mass - kMass) > 10.0 * std::abs(r.value.mass - kMass));
}

TEST_CASE("payload fit with the load term: tau_l = drive torque - r", "[payload][terms]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  Eigen::Matrix3d I;
  I << 0.020, 0.002, -0.001, 0.002, 0.030, 0.0015, -0.001, 0.0015, 0.015;
  const RobotModel truth = model.with_payload(kMass, kCom, I);
  FrictionTerms load;
  load.load = true;
  const auto fr = warm_friction(model, 0.02);
  const Log log = warm_log(model, truth, fr, load);
  FrictionFile file = test::friction_file(model, fr, {});
  file.terms = load;
  PayloadFitOptions o;
  o.inertia = true;
  const PayloadFitResult r = fit_payload(model, {log}, file, o);
  FrictionFile base = file;
  base.terms = {};
  const PayloadFitResult rb = fit_payload(model, {log}, base, o);
  const double e = 1000.0 * (r.value.com - kCom).norm();
  const double eb = 1000.0 * (rb.value.com - kCom).norm();
  std::printf(
      "[payload] load term mu 0.02: mass %.4f kg (true %.1f), com error %.2f mm; without the "
      "term: mass %.4f kg, com error %.2f mm\n",
      r.value.mass, kMass, e, rb.value.mass, eb);
  REQUIRE(r.identifiable);
  // Better than without the term, but not exact: the fit's observer runs on the arm without the
  // payload, so r holds the payload's torque too, and tau - r leaves mu x |that torque| out of
  // tau_l (measured: 1.8 g of 2.5 kg, against 7.1 g without the term).
  CHECK(std::abs(r.value.mass - kMass) < 0.5 * std::abs(rb.value.mass - kMass));
  CHECK(std::abs(r.value.mass - kMass) < 1e-3 * kMass);
}
