// fit_payload on synthetic logs from ident's own dynamics (tests/payload/synthetic.hpp): exact
// recovery, the unknown holding torque at rest, identifiability and its remedy, exclusions,
// robust fit, bad input. Fast (no MuJoCo); the simulator cases are in test_payload_sim.cpp.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <random>

#include "../support/paths.hpp"
#include "ident/core/error.hpp"
#include "ident/payload/payload_fit.hpp"
#include "synthetic.hpp"

using namespace ident;
using Eigen::VectorXd;

namespace {

const double kMass = 2.5;
const Eigen::Vector3d kCom(0.03, -0.05, 0.12);

Eigen::Matrix3d inertia_com() {
  Eigen::Matrix3d I;
  I << 0.020, 0.002, -0.001, 0.002, 0.030, 0.0015, -0.001, 0.0015, 0.015;
  return I;
}

RobotModel ur10e() { return RobotModel::load(test::source_path("models/ur10e/robot.yaml")); }

/// `count` random poses in the middle of the UR10e's range (fixed seed).
std::vector<VectorXd> random_poses(int n, int count, unsigned seed, double spread = 1.2) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-spread, spread);
  std::vector<VectorXd> out;
  for (int i = 0; i < count; ++i) {
    VectorXd q(n);
    for (int j = 0; j < n; ++j) q[j] = u(rng);
    out.push_back(q);
  }
  return out;
}

double com_error_mm(const PayloadFitResult& r) { return 1000.0 * (r.value.com - kCom).norm(); }

}  // namespace

TEST_CASE("dynamic method: all 10 parameters from exact data, no acceleration used",
          "[payload][fit]") {
  const RobotModel model = ur10e();
  const int n = model.dof();
  const RobotModel truth = model.with_payload(kMass, kCom, inertia_com());
  const auto fr = test::synthetic_friction(model);
  test::RestToRest motion;
  motion.poses = random_poses(n, 4, 11);
  motion.move = 3.0;
  // Fast wrist motion on top, so that the inertia shows in the torques.
  motion.extra = [n](double t, VectorXd& q, VectorXd& dq, VectorXd& ddq) {
    for (int j = 0; j < n; ++j) {
      const double a = j >= 3 ? 0.6 : 0.2, w = 2.0 + 0.7 * j;
      q[j] = a * std::sin(w * t);
      dq[j] = a * w * std::cos(w * t);
      ddq[j] = -a * w * w * std::sin(w * t);
    }
  };
  test::SyntheticOptions so;
  so.h = 0.001;
  const Log log = test::inverse_dynamics_log(truth, motion, fr, so);
  PayloadFitOptions o;
  o.inertia = true;
  const PayloadFitResult r = fit_payload(model, {log}, test::friction_file(model, fr, {}), o);
  const auto pi = payload_parameters(kMass, kCom, inertia_com());
  Eigen::Matrix<double, 6, 1> ic;
  ic << inertia_com()(0, 0), inertia_com()(1, 1), inertia_com()(2, 2), inertia_com()(0, 1),
      inertia_com()(0, 2), inertia_com()(1, 2);
  std::printf(
      "[payload] exact data, dynamic + inertia: mass %.6f (true %.1f), com error %.4f mm, inertia "
      "error %.2e kg·m² (max |I| %.3f), "
      "condition %.3g, reference condition %.3g, %zu rows\n",
      r.value.mass, kMass, com_error_mm(r), (r.value.inertia - ic).cwiseAbs().maxCoeff(),
      ic.cwiseAbs().maxCoeff(), r.condition, r.reference_condition, r.rows);
  REQUIRE(r.identifiable);
  CHECK(std::abs(r.value.mass - kMass) < 1e-3 * kMass);
  CHECK(com_error_mm(r) < 0.05);
  CHECK((r.value.inertia - ic).cwiseAbs().maxCoeff() < 2e-4);
  CHECK((r.theta - pi).cwiseAbs().maxCoeff() < 2e-3);
  CHECK(r.physical.consistent);
  CHECK(r.physical.checked.size() == 3);
  // Without --inertia the same data gives [m, m c] (the inertia's torque is left in the residual).
  const PayloadFitResult r4 =
      fit_payload(model, {log}, test::friction_file(model, fr, {}), PayloadFitOptions{});
  CHECK(r4.theta.size() == 4);
  std::printf(
      "[payload] same data without --inertia: mass %.4f, com error %.2f mm (the inertia's torque "
      "is unmodelled)\n",
      r4.value.mass, com_error_mm(r4));
  CHECK(std::abs(r4.value.mass - kMass) < 2e-2 * kMass);
  CHECK(com_error_mm(r4) < 10.0);
}

TEST_CASE("slow rest-to-rest moves: both methods, holding torques at rest, rest-pose check",
          "[payload][fit]") {
  const RobotModel model = ur10e();
  const int n = model.dof();
  const RobotModel truth = model.with_payload(kMass, kCom, inertia_com());
  const auto fr = test::synthetic_friction(model);
  test::RestToRest motion;
  motion.poses = random_poses(n, 9, 4);
  motion.move = 12.0;  // peak speed <= 0.4 rad/s, like the simulator's payload excitation
  motion.rest = 1.5;
  test::SyntheticOptions so;
  so.noise = test::default_noise(model);
  const Log log = test::inverse_dynamics_log(truth, motion, fr, so);
  const FrictionFile ff = test::friction_file(model, fr, so.noise);
  for (const PayloadMethod method : {PayloadMethod::kStatic, PayloadMethod::kDynamic}) {
    INFO(to_string(method));
    PayloadFitOptions o;
    o.method = method;
    const PayloadFitResult r = fit_payload(model, {log}, ff, o);
    std::printf(
        "[payload] synthetic slow moves, %s: mass %.4f (%+.3f %%) ± %.4f, com error %.3f mm, rows "
        "%zu, condition %.3g, rest poses %zu, "
        "holding friction within tau_s at %zu/%zu; rest-only mass %.3f ± %.3f (bound)\n",
        to_string(method), r.value.mass, 100.0 * (r.value.mass / kMass - 1.0),
        r.standard_error.mass, com_error_mm(r), r.rows, r.condition, r.rest.poses.size(),
        r.rest.within_band, r.rest.checked, r.rest.rest_only[0], r.rest.rest_only_bound[0]);
    REQUIRE(r.identifiable);
    CHECK(std::abs(r.value.mass / kMass - 1.0) < 0.005);
    CHECK(com_error_mm(r) < 1.0);
    // Nine rests, every joint's holding torque within +-0.8 tau_s by construction: the check
    // must find all of them inside the band.
    CHECK(r.rest.poses.size() == 9);
    CHECK(r.rest.checked == 9u * static_cast<std::size_t>(n));
    CHECK(r.rest.within_band == r.rest.checked);
    CHECK(r.rest.max_ratio < 0.85);
    // The rest poses alone: the hard bound from |holding| <= tau_s must contain the truth.
    REQUIRE(r.rest.rest_only_available);
    const Eigen::Vector4d pi4 = payload_parameters(kMass, kCom, inertia_com()).head<4>();
    for (int i = 0; i < 4; ++i)
      CHECK(std::abs(r.rest.rest_only[i] - pi4[i]) <= r.rest.rest_only_bound[i]);
    CHECK(r.stderr_inflation > 1.0);
  }
}

TEST_CASE(
    "a flange that keeps its orientation to gravity leaves a CoM axis unobserved, the suggested "
    "poses fix it",
    "[payload][fit][identifiability]") {
  const RobotModel model = ur10e();
  const int n = model.dof();
  const RobotModel truth = model.with_payload(kMass, kCom, inertia_com());
  const auto fr = test::synthetic_friction(model);
  // Joints 2, 3, 4 of a UR arm have parallel axes: with q2 + q3 + q4, q1, q5, q6 constant the
  // flange translates without turning.
  test::RestToRest motion;
  for (const double s : {0.0, 0.6, -0.4, 0.9, -0.8, 0.3}) {
    VectorXd q(n);
    q << 0.3, -1.2 + s, 1.0 - 0.5 * s, -0.5 * s, 1.1, 0.4;
    q[3] = -1.6 - (q[1] + q[2]);  // keeps q2 + q3 + q4 = -1.6
    motion.poses.push_back(q);
  }
  motion.move = 6.0;
  test::SyntheticOptions so;
  so.noise = test::default_noise(model);
  const Log log = test::inverse_dynamics_log(truth, motion, fr, so);
  const FrictionFile ff = test::friction_file(model, fr, so.noise);
  PayloadFitOptions o;
  o.method = PayloadMethod::kStatic;
  const PayloadFitResult r = fit_payload(model, {log}, ff, o);
  REQUIRE_FALSE(r.identifiable);
  REQUIRE_FALSE(r.unobserved.empty());
  // Gravity in the flange frame: constant over the log; the component of c along it is null and
  // the reason says so.
  DynamicsWorkspace ws(model);
  const Eigen::Isometry3d tip = body_pose(model, ws, log.q.col(0), n) * model.tip_offset();
  const Eigen::Vector3d g_tip = tip.linear().transpose() * model.gravity().normalized();
  REQUIRE(r.unobserved.size() == 1);
  const UnobservedDirections& u = r.unobserved[0];
  std::printf("[payload] unobserved: %s\n", u.reason.c_str());
  // Parallel joint axes and one orientation: the moment (R m c) x g is seen about one axis only,
  // so two of the three m c components are unobserved, one of them along gravity.
  CHECK(u.basis.cols() == 2);
  CHECK(u.gravity_axis);
  CHECK(std::abs(u.gravity_tip.dot(g_tip)) > 0.999);
  CHECK(u.reason.find("gravity pointed along") != std::string::npos);
  CHECK(u.reason.find("in the flange frame") != std::string::npos);
  CHECK(u.reason.find("the joints that moved with known friction (2, 3, 4)") != std::string::npos);
  CHECK(u.suggested_poses.size() == 3);
  CHECK(std::find(u.confounded.begin(), u.confounded.end(), 0) ==
        u.confounded.end());           // not the mass
  CHECK(std::isfinite(r.value.mass));  // the mass is still seen
  CHECK(std::abs(r.value.mass / kMass - 1.0) < 0.01);
  int null_axes = 0;
  for (int a = 0; a < 3; ++a) null_axes += std::isnan(r.value.com[a]) ? 1 : 0;
  CHECK(null_axes >= 2);
  for (const auto& [name, reason] : r.not_identifiable)
    CHECK(reason.find("not identifiable from these poses") == 0);

  // Slow moves through the poses it suggests, recorded as a second log: now identifiable.
  test::RestToRest more;
  more.poses.push_back(motion.poses.back());
  for (const VectorXd& q : u.suggested_poses) more.poses.push_back(q);
  more.move = 12.0;
  so.seed = 2;
  const Log log2 = test::inverse_dynamics_log(truth, more, fr, so);
  const PayloadFitResult r2 = fit_payload(model, {log, log2}, ff, o);
  std::printf("[payload] with the suggested poses: mass %.4f, com error %.3f mm, condition %.3g\n",
              r2.value.mass, com_error_mm(r2), r2.condition);
  CHECK(r2.identifiable);
  CHECK(std::abs(r2.value.mass / kMass - 1.0) < 0.005);
  CHECK(com_error_mm(r2) < 2.0);
  // The dynamic method sees part of what gravity does not: the payload's inertial force also
  // makes a moment about its centre of mass (printed for docs/payload.md, not asserted).
  o.method = PayloadMethod::kDynamic;
  const PayloadFitResult rd = fit_payload(model, {log}, ff, o);
  std::printf(
      "[payload] same single-orientation log, dynamic: identifiable %s, %zu null direction(s), "
      "mass %.4f, com [%.4f %.4f %.4f]\n",
      rd.identifiable ? "yes" : "no",
      rd.unobserved.empty() ? std::size_t{0}
                            : static_cast<std::size_t>(rd.unobserved[0].basis.cols()),
      rd.value.mass, rd.value.com.x(), rd.value.com.y(), rd.value.com.z());
}

TEST_CASE("the static method needs slow motion, the dynamic one does not", "[payload][fit]") {
  const RobotModel model = ur10e();
  const int n = model.dof();
  const RobotModel truth = model.with_payload(kMass, kCom, inertia_com());
  const auto fr = test::synthetic_friction(model);
  double static_fast = 0.0, static_slow = 0.0;
  for (const double move : {4.0, 8.0, 12.0}) {
    test::RestToRest motion;
    motion.poses = random_poses(n, 9, 4);
    motion.move = move;
    motion.rest = 1.5;
    test::SyntheticOptions so;
    so.noise = test::default_noise(model);
    const Log log = test::inverse_dynamics_log(truth, motion, fr, so);
    const FrictionFile ff = test::friction_file(model, fr, so.noise);
    PayloadFitOptions o;
    o.method = PayloadMethod::kStatic;
    const PayloadFitResult rs = fit_payload(model, {log}, ff, o);
    o.method = PayloadMethod::kDynamic;
    const PayloadFitResult rd = fit_payload(model, {log}, ff, o);
    // Peak joint speed of the largest move: 1.875 d / T.
    double d = 0.0;
    for (std::size_t i = 1; i < motion.poses.size(); ++i)
      d = std::max(d, (motion.poses[i] - motion.poses[i - 1]).cwiseAbs().maxCoeff());
    std::printf(
        "[payload] moves of %.0f s (peak %.2f rad/s): static mass %+.3f %%, com %.2f mm (%zu rows) "
        "| dynamic mass %+.3f %%, com %.2f mm\n",
        move, 1.875 * d / move, 100.0 * (rs.value.mass / kMass - 1.0), com_error_mm(rs), rs.rows,
        100.0 * (rd.value.mass / kMass - 1.0), com_error_mm(rd));
    CHECK(com_error_mm(rd) < 0.5);
    CHECK(std::abs(rd.value.mass / kMass - 1.0) < 0.002);
    if (move == 4.0) static_fast = com_error_mm(rs);
    if (move == 12.0) static_slow = com_error_mm(rs);
  }
  CHECK(static_slow < 1.0);
  CHECK(static_fast > 2.0 * static_slow);
}

TEST_CASE("too little data is not identifiable, with the reason",
          "[payload][fit][identifiability]") {
  const RobotModel model = ur10e();
  const int n = model.dof();
  const auto fr = test::synthetic_friction(model);
  test::RestToRest motion;
  motion.poses = {VectorXd::Zero(n), VectorXd::Zero(n)};  // rests only
  const Log log =
      test::inverse_dynamics_log(model.with_payload(kMass, kCom, inertia_com()), motion, fr, {});
  const PayloadFitResult r =
      fit_payload(model, {log}, test::friction_file(model, fr, {}), PayloadFitOptions{});
  CHECK(r.rows == 0);
  CHECK_FALSE(r.identifiable);
  CHECK(std::isnan(r.value.mass));
  REQUIRE(r.not_identifiable.count("mass") == 1);
  CHECK(r.not_identifiable.at("mass").find("too little data: 0 rows") == 0);
  CHECK(r.not_identifiable.at("com.x") == r.not_identifiable.at("mass"));
}

TEST_CASE("a contact in the log biases the fit unless excluded", "[payload][fit]") {
  const RobotModel model = ur10e();
  const int n = model.dof();
  const auto fr = test::synthetic_friction(model);
  test::RestToRest motion;
  motion.poses = random_poses(n, 6, 9);
  motion.move = 3.0;
  test::SyntheticOptions so;
  so.noise = test::default_noise(model);
  Log log =
      test::inverse_dynamics_log(model.with_payload(kMass, kCom, inertia_com()), motion, fr, so);
  const FrictionFile ff0 = test::friction_file(model, fr, so.noise);
  const PayloadFitResult reference = fit_payload(model, {log}, ff0, PayloadFitOptions{});
  // 1.5 s of a 15 N·m contact torque on joints 2 and 3 during the second move.
  const double t0 = motion.rest + (motion.rest + motion.move) + 0.5, t1 = t0 + 1.5;
  for (std::size_t k = 0; k < log.n_samples(); ++k) {
    if (log.t[k] >= t0 && log.t[k] <= t1) {
      log.tau(1, static_cast<Eigen::Index>(k)) += 15.0;
      log.tau(2, static_cast<Eigen::Index>(k)) += 15.0;
    }
  }
  const FrictionFile& ff = ff0;
  const PayloadFitResult biased = fit_payload(model, {log}, ff, PayloadFitOptions{});
  PayloadFitOptions o;
  o.exclude.push_back(TimeSegment{-1, t0 - 0.01, t1 + 0.2});
  const PayloadFitResult clean = fit_payload(model, {log}, ff, o);
  std::printf(
      "[payload] without contact: mass %.4f, com error %.2f mm; contact left in: mass %.3f, com "
      "error %.1f mm; excluded: mass %.4f, "
      "com error %.2f mm\n",
      reference.value.mass, com_error_mm(reference), biased.value.mass, com_error_mm(biased),
      clean.value.mass, com_error_mm(clean));
  CHECK(std::abs(biased.value.mass / kMass - 1.0) + com_error_mm(biased) / 100.0 > 0.05);
  CHECK(std::abs(clean.value.mass - reference.value.mass) < 0.005);
  CHECK(1000.0 * (clean.value.com - reference.value.com).norm() < 1.0);
  CHECK(clean.rows < biased.rows);
}

TEST_CASE("robust solver and unweighted rows agree with LS on clean data", "[payload][fit]") {
  const RobotModel model = ur10e();
  const int n = model.dof();
  const auto fr = test::synthetic_friction(model);
  test::RestToRest motion;
  motion.poses = random_poses(n, 5, 21);
  motion.move = 3.0;
  test::SyntheticOptions so;
  so.noise = test::default_noise(model);
  const Log log =
      test::inverse_dynamics_log(model.with_payload(kMass, kCom, inertia_com()), motion, fr, so);
  const FrictionFile ff = test::friction_file(model, fr, so.noise);
  const PayloadFitResult ls = fit_payload(model, {log}, ff, PayloadFitOptions{});
  PayloadFitOptions o;
  o.solver = FitMethod::kHuber;
  const PayloadFitResult hub = fit_payload(model, {log}, ff, o);
  CHECK(hub.robust_used);
  CHECK(std::abs(hub.value.mass - ls.value.mass) < 0.01);
  CHECK((hub.value.com - ls.value.com).norm() < 1e-3);
  CHECK(std::isfinite(hub.standard_error.mass));
  o.solver = FitMethod::kLeastSquares;
  o.weights = false;
  const PayloadFitResult flat = fit_payload(model, {log}, ff, o);
  CHECK(flat.joints[0].weight == 1.0);
  CHECK(std::abs(flat.value.mass / kMass - 1.0) < 0.01);
  // Weighting by the joints' noise levels helps the centre of mass (the wrists see it best).
  CHECK(com_error_mm(ls) <= com_error_mm(flat) + 0.5);
}

TEST_CASE("bad input is an InputError naming it", "[payload][fit]") {
  const RobotModel model = ur10e();
  const auto fr = test::synthetic_friction(model);
  test::RestToRest motion;
  motion.poses = random_poses(6, 2, 1);
  const Log log = test::inverse_dynamics_log(model, motion, fr, {});
  FrictionFile ff = test::friction_file(model, fr, {});
  ff.joints[2].name = "elbow";
  CHECK_THROWS_WITH(
      fit_payload(model, {log}, ff, PayloadFitOptions{}),
      "friction file: key 'joints[2].name': 'elbow' is not the robot's joint 3 'elbow_joint'");
  ff = test::friction_file(model, fr, {});
  ff.joints.pop_back();
  CHECK_THROWS_WITH(fit_payload(model, {log}, ff, PayloadFitOptions{}),
                    "friction file: 5 joints, the robot has 6");
  ff = test::friction_file(model, fr, {});
  PayloadFitOptions o;
  o.gain = VectorXd::Constant(2, 25.0);
  CHECK_THROWS_WITH(fit_payload(model, {log}, ff, o), Catch::Contains("gain: "));
  CHECK_THROWS_AS(fit_payload(model, {}, ff, PayloadFitOptions{}), InputError);
  // A joint whose friction is unknown contributes nothing, and a note says so.
  ff.joints[5].params.positive.coulomb = std::numeric_limits<double>::quiet_NaN();
  ff.joints[5].not_identifiable["coulomb"] = "test";
  const PayloadFitResult r = fit_payload(model, {log}, ff, PayloadFitOptions{});
  CHECK(r.joints[5].rows == 0);
  bool noted = false;
  for (const std::string& s : r.notes)
    noted = noted || s.find("joint 6: its slip friction is not identified") == 0;
  CHECK(noted);
}
