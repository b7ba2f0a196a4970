// Thresholds from the identification: the smallest moving line over residual points (against a
// brute-force search of the same LP), thresholds from friction.yaml's residual envelopes, the
// friction.yaml -> detector config (gain and discretization), and the sensitivity's lever arms
// (against the tip's distance from each joint axis).

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "../support/paths.hpp"
#include "ident/core/error.hpp"
#include "ident/model/dynamics.hpp"
#include "ident/runtime/detector_config.hpp"

using namespace ident;
using namespace ident::runtime;
using Catch::Matchers::Contains;
using Eigen::VectorXd;

namespace {

/// min over (th0, k >= 0) of th0 + k s_mean with th0 + k s_i >= y_i, by a fine search over k.
double brute_force_mean(const std::vector<double>& s, const std::vector<double>& y, double s_mean) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= 200000; ++i) {
    const double k = 1e-4 * i;  // 0 .. 20 N·m per rad/s
    double th0 = -std::numeric_limits<double>::infinity();
    for (std::size_t p = 0; p < s.size(); ++p) th0 = std::max(th0, y[p] - k * s[p]);
    best = std::min(best, th0 + k * s_mean);
  }
  return best;
}

FrictionFile two_joint_file() {
  FrictionFile f;
  f.robot = "robot.yaml";
  f.velocity_deadband = (VectorXd(2) << 0.01, 0.02).finished();
  f.observer_gain = (VectorXd(2) << 25.0, 40.0).finished();
  f.joints.resize(2);
  f.joints[0].name = "joint1";
  f.joints[1].name = "joint2";
  return f;
}

}  // namespace

TEST_CASE("fit_moving_bound: the smallest line over the points, as the LP's brute force",
          "[runtime][thresholds]") {
  std::mt19937 rng(1601);
  std::uniform_real_distribution<double> speed(0.0, 2.0), noise(0.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    INFO("trial " << trial);
    std::vector<double> s, y;
    double mean = 0.0;
    for (int i = 0; i < 300; ++i) {
      s.push_back(speed(rng));
      // A residual that grows with speed (as viscous-model error does), with a few peaks.
      y.push_back((1.0 + 3.0 * s.back()) * noise(rng) * (i % 97 == 0 ? 2.0 : 1.0));
      mean += s.back();
    }
    mean /= static_cast<double>(s.size());
    const Line l = fit_moving_bound(s, y, mean);
    CHECK(l.slope >= 0.0);
    for (std::size_t i = 0; i < s.size(); ++i) CHECK(l.th0 + l.slope * s[i] >= y[i] - 1e-12);
    // Optimal: the brute force over k finds nothing lower (to its k grid's resolution).
    const double bf = brute_force_mean(s, y, mean);
    CHECK(l.th0 + l.slope * mean == Approx(bf).epsilon(1e-4));
    // Never above the constant bound's mean (the LP's k = 0 point is feasible).
    const Line c = fit_moving_bound(s, y, mean, MovingBound::kConstant);
    CHECK(c.slope == 0.0);
    CHECK(c.th0 == *std::max_element(y.begin(), y.end()));
    CHECK(l.th0 + l.slope * mean <= c.th0);
  }
  // Points on a rising line: that line. Falling points: flat at the highest (k >= 0).
  CHECK(fit_moving_bound({0.1, 0.5, 1.0}, {1.2, 2.0, 3.0}, 0.5).slope == Approx(2.0));
  CHECK(fit_moving_bound({0.1, 0.5, 1.0}, {1.2, 2.0, 3.0}, 0.5).th0 == Approx(1.0));
  const Line falling = fit_moving_bound({0.1, 0.5, 1.0}, {3.0, 2.0, 1.0}, 0.5);
  CHECK(falling.slope == 0.0);
  CHECK(falling.th0 == 3.0);
  CHECK(fit_moving_bound({}, {}, 0.0).th0 == 0.0);
}

TEST_CASE("envelope thresholds: margin x the quantiles, the line over the bins' lower edges",
          "[runtime][thresholds]") {
  const RobotModel model = RobotModel::load(test::source_path("models/planar2/robot.yaml"));
  FrictionFile f = two_joint_file();
  ResidualEnvelope e;
  e.rest = 2.0;
  e.rest_samples = 1000;
  e.speed = (VectorXd(4) << 0.1, 0.3, 0.6, 1.0).finished();
  // Quantiles on 1 + 4 s at each bin's lower edge (0.01, 0.1, 0.3, 0.6).
  e.moving = (VectorXd(4) << 1.04, 1.4, 2.2, 3.4).finished();
  e.moving_samples = {100, 100, 100, 100};
  f.joints[0].envelope = e;
  // Joint 2: small residual (floor applies), and an empty bin with a huge value (skipped).
  ResidualEnvelope e2 = e;
  e2.rest = 0.01;
  e2.moving = (VectorXd(4) << 0.05, 0.05, 99.0, 0.05).finished();
  e2.moving_samples = {50, 50, 0, 50};
  f.joints[1].envelope = e2;
  REQUIRE(has_envelopes(f));
  const Thresholds th = envelope_thresholds(model, f, "friction.yaml", 1.5, 0.02);
  CHECK(th.rest[0] == Approx(3.0));
  CHECK(th.moving[0] == Approx(1.5));
  CHECK(th.slope[0] == Approx(6.0));
  // Joint 2: floors 0.02 x 20 N·m; the line is flat at 1.5 x 0.05 < floor.
  CHECK(th.rest[1] == Approx(0.4));
  CHECK(th.moving[1] == Approx(0.4));
  CHECK(th.slope[1] == 0.0);
  // Constant: margin x the largest bin.
  const Thresholds c =
      envelope_thresholds(model, f, "friction.yaml", 1.5, 0.02, MovingBound::kConstant);
  CHECK(c.moving[0] == Approx(1.5 * 3.4));
  CHECK(c.slope[0] == 0.0);
  f.joints[1].envelope.reset();
  CHECK_FALSE(has_envelopes(f));
  CHECK_THROWS_WITH(envelope_thresholds(model, f, "friction.yaml", 1.5, 0.02),
                    "friction.yaml: joint 2 has no residual envelope");
}

TEST_CASE("detector_config: the friction.yaml's gain and discretization, never another",
          "[runtime][thresholds]") {
  FrictionFile f = two_joint_file();
  DetectorConfig c = detector_config(f);
  CHECK(c.observer_gain == f.observer_gain);
  CHECK(c.discretization == Discretization::kExact);  // not written: exact
  CHECK(c.mode == DetectorMode::kMotorTorque);
  f.discretization = Discretization::kEuler;
  c = detector_config(f);
  CHECK(c.discretization == Discretization::kEuler);
  CHECK_NOTHROW(check_same_observer(c, "d.yaml", f, "f.yaml"));
  // detector.yaml records a non-exact step and reads it back.
  DetectorFile df;
  df.config = c;
  df.config.thresholds = {VectorXd::Ones(2), VectorXd::Ones(2), VectorXd::Zero(2)};
  const std::string text = format_detector_yaml(df);
  CHECK_THAT(text, Contains("\ndiscretization: euler\n"));
  const auto dir = test::scratch_dir("thresholds");
  const std::string path = (dir / "d.yaml").string();
  write_detector_yaml(path, df);
  const DetectorFile back = read_detector_yaml(path, 2);
  CHECK(back.config.discretization == Discretization::kEuler);
  // An exact detector.yaml with an euler friction.yaml: refused, naming both files.
  DetectorConfig exact = back.config;
  exact.discretization = Discretization::kExact;
  CHECK_THROWS_WITH(check_same_observer(exact, "d.yaml", f, "f.yaml"),
                    Contains("d.yaml: key 'discretization': exact, but f.yaml was fitted with "
                             "the euler observer step"));
  CHECK(format_detector_yaml(DetectorFile{exact, 0.2, {}, 0.0, {}, {}}).find("discretization") ==
        std::string::npos);
}

TEST_CASE("sensitivity: lever arms are the tip's distance from each joint axis",
          "[runtime][thresholds]") {
  const RobotModel model = RobotModel::load(test::source_path("models/planar2/robot.yaml"));
  Log log;
  log.n_joints = 2;
  const int N = 7;
  log.q.resize(2, N);
  log.dq = Eigen::MatrixXd::Zero(2, N);
  for (int k = 0; k < N; ++k) {
    log.t.push_back(0.001 * k);
    log.q(0, k) = -1.0 + 0.3 * k;
    log.q(1, k) = 2.5 - 0.7 * k;  // through the stretched pose and folded ones
  }
  log.dq(0, 3) = 0.8;
  Thresholds th{(VectorXd(2) << 4.0, 2.0).finished(), (VectorXd(2) << 3.0, 1.0).finished(),
                (VectorXd(2) << 2.0, 0.0).finished()};
  const auto s = detection_sensitivity(model, th, log, 0.3);
  REQUIRE(s.size() == 2);
  // Independent: distance in the x-z plane (axes +y) from body j's origin to the tip.
  DynamicsWorkspace ws(model);
  for (int j = 0; j < 2; ++j) {
    std::vector<double> d;
    for (int k = 0; k < N; ++k) {
      const Eigen::Vector3d tip =
          (body_pose(model, ws, log.q.col(k), 2) * model.tip_offset()).translation();
      const Eigen::Vector3d r = tip - body_pose(model, ws, log.q.col(k), j + 1).translation();
      d.push_back(std::hypot(r.x(), r.z()));
    }
    std::sort(d.begin(), d.end());
    INFO("joint " << j + 1);
    CHECK(s[static_cast<std::size_t>(j)].lever_max == Approx(d.back()).epsilon(1e-9));
    CHECK(s[static_cast<std::size_t>(j)].lever_median == Approx(d[N / 2]).epsilon(1e-9));
  }
  CHECK(s[0].moving_low == Approx(3.0 + 2.0 * 0.3));
  CHECK(s[0].high_speed == Approx(0.8));
  CHECK(s[0].moving_high == Approx(3.0 + 2.0 * 0.8));
  CHECK(s[1].high_speed == Approx(0.3));  // never faster than low_speed
  CHECK(s[0].force(4.0, true) == Approx(4.0 / s[0].lever_max));
}
