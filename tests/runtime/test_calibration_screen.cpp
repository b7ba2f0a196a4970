// The calibration screen of auto thresholds (runtime/detector_config.hpp, CalibrationScreen):
// unresolved stops are found from the velocity alone (a step between two samples, not a smooth
// deceleration of the same size), every sample gets exactly one reason, and on an inverse-dynamics
// log whose velocity steps between two samples the screen removes the residual peak that the
// sampled torque cannot explain (K M dq-step, decaying as e^(-K t)) and nothing else.

#include <catch2/catch.hpp>

#include <cmath>

#include "../support/paths.hpp"
#include "../support/synthetic_log.hpp"
#include "ident/runtime/detector_config.hpp"

using namespace ident;
using namespace ident::runtime;
using Eigen::VectorXd;
using RestMask = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic>;

namespace {

constexpr double kH = 0.01;  // 100 Hz, as the real UR10e logs

/// Two joints, 20 s: dq1 = 0.5 cos(2 pi 0.3 t), dq2 = 0.3 cos(2 pi 0.2 t); joint 1's velocity
/// (0.5 rad/s at t = 10 s) changes by `dv` from there, within one sample (ramp = 1) or over `ramp`
/// samples.
Log kinematic_log(double dv, int ramp) {
  Log log;
  log.n_joints = 2;
  const Eigen::Index N = 2000;
  log.t = test::regular_times(N, kH);
  log.q = Eigen::MatrixXd::Zero(2, N);
  log.dq = Eigen::MatrixXd::Zero(2, N);
  log.tau = Eigen::MatrixXd::Zero(2, N);
  for (Eigen::Index k = 0; k < N; ++k) {
    const double t = log.t[static_cast<std::size_t>(k)];
    const double s = std::clamp(static_cast<double>(k - 1000 + 1) / ramp, 0.0, 1.0);
    log.dq(0, k) = 0.5 * std::cos(2 * M_PI * 0.3 * t) + dv * s;
    log.dq(1, k) = 0.3 * std::cos(2 * M_PI * 0.2 * t);
  }
  return log;
}

RestMask rest_of(const Log& log, double eps) {
  return (log.dq.array().abs() < eps).cast<std::uint8_t>();
}

}  // namespace

TEST_CASE("unresolved_stops: a braking step within one sample, not a ramp or a speed-up",
          "[runtime][thresholds]") {
  const CalibrationScreen screen;
  const double tail = 0.12;  // 3/K at K = 25 1/s
  {
    const Log log = kinematic_log(-0.4, 1);
    std::size_t stops = 99;
    const auto w = unresolved_stops(log, rest_of(log, 0.01), tail, screen, &stops);
    CHECK(stops == 1);
    // The window: the sample before the step (k = 999), the step (1000) and tail s after it.
    for (std::size_t k = 0; k < w.size(); ++k) {
      INFO("k " << k);
      const bool inside = k >= 999 && log.t[k] - log.t[1000] <= tail + 1e-9;
      CHECK(static_cast<bool>(w[k]) == inside);
    }
  }
  {
    // The same -0.4 rad/s over 30 samples (13 mrad/s per sample, under 4x the sine's own 9.4
    // and under stop_min): kept.
    const Log log = kinematic_log(-0.4, 30);
    std::size_t stops = 99;
    const auto w = unresolved_stops(log, rest_of(log, 0.01), tail, screen, &stops);
    CHECK(stops == 0);
    CHECK(std::count(w.begin(), w.end(), 1) == 0);
  }
  {
    // A step that speeds the joint up (0.5 -> 0.9 rad/s) is no stop: kept.
    const Log log = kinematic_log(0.4, 1);
    std::size_t stops = 99;
    (void)unresolved_stops(log, rest_of(log, 0.01), tail, screen, &stops);
    CHECK(stops == 0);
  }
  {
    // Disabled: nothing.
    CalibrationScreen off;
    off.enabled = false;
    const Log log = kinematic_log(-0.4, 1);
    const auto w = unresolved_stops(log, rest_of(log, 0.01), tail, off);
    CHECK(std::count(w.begin(), w.end(), 1) == 0);
  }
  const Log log = kinematic_log(-0.4, 1);
  CHECK_THROWS(unresolved_stops(log, RestMask::Zero(2, 10), tail, screen));
}

TEST_CASE("calibration_exclusions: one reason per sample, counts that add up",
          "[runtime][thresholds]") {
  const Log log = kinematic_log(-0.4, 1);
  const std::size_t N = log.n_samples();
  ReplayResult r;
  r.valid.assign(N, 1);
  r.valid[0] = 0;
  r.valid[500] = 0;  // a gap: the observer restarted after it
  r.at_rest = rest_of(log, 0.01);
  CalibrationScreen o;
  o.settle_time = 0.05;
  o.edge_time = 1.0;
  const Exclusions e = calibration_exclusions(log, r, VectorXd::Constant(2, 25.0), o);
  REQUIRE(e.reason.size() == N);
  CHECK(e.counted + e.not_valid + e.after_restart + e.log_edge + e.unresolved_stop == N);
  CHECK(e.not_valid == 2);
  CHECK(e.after_restart == 10);  // 0.01 .. 0.05 s after samples 0 and 500
  CHECK(e.reason[503] == ExclusionReason::kAfterRestart);
  CHECK(e.reason[50] == ExclusionReason::kLogEdge);
  CHECK(e.reason[N - 50] == ExclusionReason::kLogEdge);
  // t < 1 s: samples 6..99 (0 not valid, 1..5 after its restart); t1 - t < 1 s: the last 100.
  CHECK(e.log_edge == 94 + 100);
  CHECK(e.stops == 1);
  CHECK(e.unresolved_stop == 2 + 12);  // 999, 1000 and 0.12 s = 3/K after it
  CHECK(e.reason[1005] == ExclusionReason::kUnresolvedStop);
  CHECK(e.reason[1020] == ExclusionReason::kNone);
  CHECK_THAT(summary(e), Catch::Contains("in 1 unresolved stop(s)"));
  o.enabled = false;
  const Exclusions none = calibration_exclusions(log, r, VectorXd::Constant(2, 25.0), o);
  CHECK(none.counted == N - 2);
}

TEST_CASE("auto_thresholds: an unresolved stop in a calibration log no longer sets the bound",
          "[runtime][thresholds]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  const int n = model.dof();
  test::SineMotion sine;
  for (int j = 0; j < n; ++j) {
    sine.q0.push_back(0.3 * j - 0.8);
    sine.a.push_back({0.4, 0.1});
    sine.w.push_back({0.9 + 0.1 * j, 2.3});
    sine.phi.push_back({0.2 * j, 1.0});
  }
  // The shoulder lift's velocity steps by dv (80 % of it, braking) between two samples at t_s:
  // the momentum changes there by M dv, but the sampled torque (inverse dynamics of the smooth
  // parts) never shows the impulse that did it, as when a real arm brakes faster than its log is
  // sampled.
  const double t_s = 10.005;
  VectorXd q_s(n), dq_s(n), ddq_s(n);
  sine.eval(t_s, q_s, dq_s, ddq_s);
  const double dv = -0.8 * dq_s[1];
  REQUIRE(std::abs(dv) > 0.1);
  const auto stepped = [&](double t, VectorXd& q, VectorXd& dq, VectorXd& ddq) {
    sine.eval(t, q, dq, ddq);
    if (t >= t_s) {
      q[1] += dv * (t - t_s);
      dq[1] += dv;
    }
  };
  const std::vector<Log> clean = {
      test::inverse_dynamics_log(model, test::regular_times(2000, kH), sine)};
  const std::vector<Log> hit = {
      test::inverse_dynamics_log(model, test::regular_times(2000, kH), stepped)};
  FrictionSet f;
  f.joints.assign(static_cast<std::size_t>(n), JointFrictionParameters{});
  f.velocity_deadband = VectorXd::Constant(n, 1e-3);
  DetectorConfig cfg;
  cfg.max_step = 0.05;
  CalibrationScreen off;
  off.enabled = false;
  VectorXd mr, mm_off, mm_on, mm_clean;
  Exclusions ex;
  (void)auto_thresholds(model, f, cfg, hit, 1.0, 0.0, &mr, &mm_off, MovingBound::kConstant, off);
  const Thresholds on =
      auto_thresholds(model, f, cfg, hit, 1.0, 0.0, &mr, &mm_on, MovingBound::kConstant, {}, &ex);
  (void)auto_thresholds(model, f, cfg, clean, 1.0, 0.0, &mr, &mm_clean, MovingBound::kConstant);
  CHECK(ex.stops == 1);
  CHECK(ex.unresolved_stop == 14);
  // Unscreened, the step sets joint 2's bound: about K M22 dv (M22 > 3 kg m^2 here).
  INFO("max moving |tau_ext| joint 2: clean " << mm_clean[1] << ", step unscreened " << mm_off[1]
                                              << ", screened " << mm_on[1]);
  CHECK(mm_off[1] > 25.0 * 3.0 * std::abs(dv) * 0.5);
  // Screened: what is left of the peak after the 3/K tail is e^-3 of it (0.05), plus the clean
  // log's own residual.
  CHECK(mm_on[1] <= 0.06 * mm_off[1] + mm_clean[1]);
  CHECK(on.moving[1] == Approx(mm_on[1]));
}
