// Regions, deadband estimate and breakaway events on small constructed logs.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "ident/observe/regions.hpp"

using namespace ident;

namespace {

/// One joint: rest 1 s, move +0.5 rad in 1 s (cosine profile), rest 1 s, move back, rest 1 s.
/// Velocity noise sigma on dq; q noise-free. 1 kHz.
Log rest_move_log(double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  Log log;
  log.n_joints = 1;
  const int N = 5001;
  log.q.resize(1, N);
  log.dq.resize(1, N);
  log.tau = Eigen::MatrixXd::Zero(1, N);
  for (int k = 0; k < N; ++k) {
    const double t = 1e-3 * k;
    log.t.push_back(t);
    double q = 0.0, dq = 0.0;
    auto move = [&](double t0, double amp) {
      if (t >= t0 && t < t0 + 1.0) {
        q += amp * 0.5 * (1.0 - std::cos(M_PI * (t - t0)));
        dq += amp * 0.5 * M_PI * std::sin(M_PI * (t - t0));
      } else if (t >= t0 + 1.0) {
        q += amp;
      }
    };
    move(1.0, 0.5);
    move(3.0, -0.5);
    log.q(0, k) = q;
    log.dq(0, k) = dq + noise(rng);
  }
  update_time_steps(log);
  return log;
}

}  // namespace

TEST_CASE("deadband: a robust quantile of |dq| where q stands still", "[observe][regions]") {
  const double sigma = 1e-3;
  const Log log = rest_move_log(sigma, 3);
  const DeadbandEstimate est = estimate_deadband({&log}, DeadbandOptions{});
  // Standstill: the three rests minus half a window at each move: about 3 s minus 4 x 0.25 s.
  CHECK(est.standstill[0] > 1800);
  CHECK(est.standstill[0] < 2600);
  // 99 % quantile of |N(0, sigma)| = 2.576 sigma; eps = 1.5 x that.
  CHECK(est.quantile[0] == Approx(2.576 * sigma).epsilon(0.1));
  CHECK(est.eps[0] == Approx(1.5 * 2.576 * sigma).epsilon(0.1));
  // Noise-free: the floor.
  const Log clean = rest_move_log(0.0, 3);
  CHECK(estimate_deadband({&clean}, DeadbandOptions{}).eps[0] == 1e-3);
}

TEST_CASE("regions: slip / stick / breakaway by look-ahead or by dq_des", "[observe][regions]") {
  Log log = rest_move_log(0.0, 1);
  RegionOptions opt;
  opt.eps = Eigen::VectorXd::Constant(1, 1e-3);
  opt.lookahead = 0.1;
  const RegionMap map = classify_regions(log, opt);
  CHECK(map.at(0, 500) == Region::kStick);      // t = 0.5, at rest, next motion at 1.0 s
  CHECK(map.at(0, 950) == Region::kBreakaway);  // t = 0.95: motion within 0.1 s
  CHECK(map.at(0, 1500) == Region::kSlip);
  CHECK(map.at(0, 2500) == Region::kStick);
  // The cosine start has dq = 0.785 sin(pi t): |dq| < 1e-3 for the first ~0.4 ms: breakaway.
  CHECK(map.at(0, 1000) == Region::kBreakaway);
  // With dq_des (nonzero only while moving): the same rests are stick, the start is breakaway.
  log.has_dq_des = true;
  log.dq_des = log.dq;
  log.dq_des(0, 1000) = 0.0;
  for (int k = 900; k < 1000; ++k) log.dq_des(0, k) = 0.0;
  log.dq(0, 1001) = 0.0;  // commanded, not yet moving
  log.dq_des(0, 1001) = 0.01;
  const RegionMap m2 = classify_regions(log, opt);
  CHECK(m2.at(0, 950) == Region::kStick);
  CHECK(m2.at(0, 1001) == Region::kBreakaway);
  opt.eps = Eigen::VectorXd::Constant(2, 1e-3);
  CHECK_THROWS_AS(classify_regions(log, opt), std::invalid_argument);
}

TEST_CASE("breakaway events: starts after a rest, with the peak of the lag-free estimate",
          "[observe][regions]") {
  const Log log = rest_move_log(0.0, 1);
  RegionOptions opt;
  opt.eps = Eigen::VectorXd::Constant(1, 1e-3);
  const RegionMap map = classify_regions(log, opt);
  // u_direct: a holding torque that ramps to 3 N·m (positive start) / -2 N·m (negative start)
  // just before each start; r: a lagging copy (half of it).
  Eigen::MatrixXd u = Eigen::MatrixXd::Zero(1, static_cast<Eigen::Index>(log.n_samples()));
  for (int k = 960; k <= 1000; ++k) u(0, k) = 3.0 * (k - 960) / 40.0;
  for (int k = 2960; k <= 3000; ++k) u(0, k) = -2.0 * (k - 2960) / 40.0;
  const Eigen::MatrixXd r = 0.5 * u;
  const auto events =
      find_breakaway_events(log, map, u, r, Eigen::VectorXd::Constant(1, 25.0), BreakawayOptions{});
  REQUIRE(events.size() == 2);
  CHECK(events[0].direction == 1.0);
  CHECK(events[0].t == Approx(1.001).margin(1.5e-3));
  CHECK(events[0].rest == Approx(1.0).margin(2e-3));
  CHECK(events[0].peak_direct == Approx(3.0).margin(0.08));
  CHECK(events[0].peak_observer == Approx(1.5).margin(0.05));
  CHECK(events[1].direction == -1.0);
  CHECK(events[1].peak_direct == Approx(2.0).margin(0.06));
  // hold_ramp: the fitted ramp's end; on a clean ramp that continues to the last rest sample,
  // its value there.
  CHECK(events[0].hold_ramp == Approx(3.0).margin(1e-6));
  CHECK(events[1].hold_ramp == Approx(2.0).margin(1e-6));
  // A short rest (velocity reversal) is not an event.
  BreakawayOptions strict;
  strict.min_rest = 1.5;
  CHECK(find_breakaway_events(log, map, u, r, Eigen::VectorXd::Constant(1, 25.0), strict).empty());
}

TEST_CASE("breakaway events: the ramp fit is not biased by noise and spikes, the largest sample is",
          "[observe][regions]") {
  const Log log = rest_move_log(0.0, 1);
  RegionOptions opt;
  opt.eps = Eigen::VectorXd::Constant(1, 1e-3);
  const RegionMap map = classify_regions(log, opt);
  // The holding torque rises quadratically to tau_s = 3 N·m at sample 999 and the joint breaks
  // away there: sample 1000 (the last one inside the deadband) already shows the slip friction.
  // Noise sigma 0.3 N·m, and three +5 N·m spikes (other joints' encoder steps) in the window.
  const double tau_s = 3.0, sigma = 0.3;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, sigma);
  double bias_ramp = 0.0, bias_peak = 0.0;
  const int trials = 40;
  for (int trial = 0; trial < trials; ++trial) {
    Eigen::MatrixXd u = Eigen::MatrixXd::Zero(1, static_cast<Eigen::Index>(log.n_samples()));
    for (int k = 900; k <= 999; ++k)
      u(0, k) = tau_s * std::pow(std::max(0, k - 949) / 50.0, 2) + noise(rng);
    u(0, 1000) = 1.0 + noise(rng);
    for (int k : {975, 984, 991}) u(0, k) += 5.0;
    const auto events = find_breakaway_events(
        log, map, u, 0.5 * u, Eigen::VectorXd::Constant(1, 25.0), BreakawayOptions{});
    REQUIRE(events.size() >= 1);
    bias_ramp += (events[0].hold_ramp - tau_s) / trials;
    bias_peak += (events[0].peak_direct - tau_s) / trials;
  }
  // A quadratic fit of 30 samples has a standard error of about 0.55 sigma at its end; the mean
  // over 40 trials has 0.09 sigma. The largest sample is biased by the spikes (+5).
  CHECK(std::abs(bias_ramp) < 0.1);
  CHECK(bias_peak > 4.0);
}
