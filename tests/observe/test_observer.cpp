// Momentum observer and energy residual against closed-form first-order responses, on planar2
// (models/planar2, closed-form dynamics): at rest (exact to rounding) and in motion (discretisation
// error of second order), exact vs Euler, p(0) != 0, irregular steps, allocation-free updates.

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "../support/alloc_counter.hpp"
#include "../support/paths.hpp"
#include "../support/synthetic_log.hpp"
#include "ident/model/dynamics.hpp"
#include "ident/observe/filter.hpp"
#include "ident/observe/momentum_observer.hpp"
#include "ident/observe/observer_run.hpp"

using namespace ident;
using Eigen::VectorXd;

namespace {

RobotModel planar2() { return RobotModel::load(test::source_path("models/planar2/robot.yaml")); }

/// Irregular sample times on [0, T]: steps uniform in [h (1 - jitter), h (1 + jitter)].
/// The drive torque that holds the robot at rest at q: g(q) (u = 0).
VectorXd holding_torque(const RobotModel& model, const VectorXd& q) {
  DynamicsWorkspace ws(model);
  compute_gravity(model, ws, q);
  return ws.g;
}

std::vector<double> sample_times(double T, double h, double jitter, unsigned seed) {
  std::mt19937 rng(seed);
  return test::jittered_times(T, h, jitter, rng);
}

/// Response of y' = K (x - y), y(0) = 0, to the ramp x = c (t - t1) for t >= t1 (0 before).
double ramp_response(double K, double c, double t1, double t) {
  if (t <= t1) return 0.0;
  const double s = t - t1;
  return c * (s + std::expm1(-K * s) / K);
}

/// Response of y' = K (x - y), y(0) = 0, to x = A sin(w t).
double sine_response(double K, double A, double w, double t) {
  const double d = K * K + w * w;
  return A * K / d * (K * std::sin(w * t) - w * std::cos(w * t)) + A * K * w / d * std::exp(-K * t);
}

}  // namespace

TEST_CASE("filter_step: the exact step is the first-order-hold solution, Euler is Lee & Song's",
          "[observe][filter]") {
  const double K = 40.0;
  for (double h : {1e-7, 1e-5, 1e-3, 0.05, 2.0}) {
    const FilterStep s = filter_step(K, h, Discretization::kExact);
    CHECK(s.a == Approx(std::exp(-K * h)).epsilon(1e-14));
    CHECK(s.b0 + s.b1 == Approx(-std::expm1(-K * h)).epsilon(1e-12));
    CHECK(s.slope * h == Approx(-std::expm1(-K * h)).epsilon(1e-12));
    // A ramp x = t from y(0) = 0 lands exactly on the continuous solution after one step.
    CHECK(s.b1 * h == Approx(ramp_response(K, 1.0, 0.0, h)).epsilon(1e-9));
    CHECK(s.b0 > -1e-300);
    CHECK(s.b1 > 0.0);
  }
  const FilterStep e = filter_step(K, 0.01, Discretization::kEuler);
  CHECK(e.a == Approx(1.0 - 0.4));
  CHECK(e.b0 == 0.0);
  CHECK(e.b1 == Approx(0.4));
  CHECK(e.slope == Approx(K));
}

TEST_CASE("observer at rest: r follows K/(s+K) of u exactly, for any K dt, on irregular steps",
          "[observe][observer]") {
  const RobotModel model = planar2();
  const VectorXd q = (VectorXd(2) << 0.4, -0.7).finished();
  const VectorXd dq = VectorXd::Zero(2);
  const VectorXd g = holding_torque(model, q);
  // u = ramp of slope c_j starting at t1 (a sample time), so u is piecewise linear between samples.
  const double c[2] = {3.0, -1.5};
  for (double K : {5.0, 25.0, 400.0}) {
    const std::vector<double> t = sample_times(1.0, 0.004, 0.5, 7);
    const double t1 = t[10];
    ObserverOptions opt;
    opt.gain = VectorXd::Constant(1, K);
    MomentumObserver obs(model, opt);
    double worst = 0.0, worst_kh = 0.0;
    for (double tk : t) {
      VectorXd tau = g;
      for (int j = 0; j < 2; ++j) tau[j] += tk > t1 ? c[j] * (tk - t1) : 0.0;
      obs.update(tk, q, dq, tau);
      for (int j = 0; j < 2; ++j)
        worst = std::max(worst, std::abs(obs.residual()[j] - ramp_response(K, c[j], t1, tk)));
    }
    worst_kh = obs.max_gain_step();
    INFO("K = " << K << ", max K dt = " << worst_kh);
    CHECK(worst < 1e-10);
  }
}

TEST_CASE(
    "observer, held torque: a zero-order-hold command is integrated exactly, read as sampled it "
    "acts half a sample early",
    "[observe][observer]") {
  const RobotModel model = planar2();
  const VectorXd q = (VectorXd(2) << 0.4, -0.7).finished();
  const VectorXd dq = VectorXd::Zero(2);
  const VectorXd g = holding_torque(model, q);
  const double K = 25.0;
  const std::vector<double> t = sample_times(1.0, 0.004, 0.5, 11);
  // At rest u = tau - g; tau_k acts from t_k to t_{k+1} (random steps). The continuous solution
  // over a step with a constant input x: y_{k+1} = e^{-K h} y_k + (1 - e^{-K h}) x_k.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> step(-5.0, 5.0);
  std::vector<VectorXd> x(t.size(), VectorXd::Zero(2));
  for (std::size_t k = 0; k < t.size(); ++k) x[k] << step(rng), step(rng);
  ObserverOptions held_opt;
  held_opt.gain = VectorXd::Constant(1, K);
  held_opt.torque_timing = TorqueTiming::kHeld;
  ObserverOptions sampled_opt = held_opt;
  sampled_opt.torque_timing = TorqueTiming::kSampled;
  MomentumObserver held(model, held_opt), sampled(model, sampled_opt);
  VectorXd y = VectorXd::Zero(2);
  double worst_held = 0.0, worst_sampled = 0.0, worst_beta = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (k > 0) {
      const double a = std::exp(-K * (t[k] - t[k - 1]));
      y = a * y + (1.0 - a) * x[k - 1];
    }
    held.update(t[k], q, dq, g + x[k]);
    sampled.update(t[k], q, dq, g + x[k]);
    worst_held = std::max(worst_held, (held.residual() - y).cwiseAbs().maxCoeff());
    worst_sampled = std::max(worst_sampled, (sampled.residual() - y).cwiseAbs().maxCoeff());
    // beta(): the torque that acted up to this sample (u_direct's input)
    if (k > 0) worst_beta = std::max(worst_beta, (held.beta() - x[k - 1]).cwiseAbs().maxCoeff());
  }
  INFO("held " << worst_held << ", sampled " << worst_sampled);
  CHECK(worst_held < 1e-10);
  CHECK(worst_beta < 1e-12);
  // Sampled reads the step as a ramp to the next value: off by ~ b1 |x_{k+1} - x_k| per step.
  CHECK(worst_sampled > 0.05);
}

TEST_CASE("observer: exact vs Euler, Euler's error grows with K dt and rings beyond 1",
          "[observe][observer]") {
  const RobotModel model = planar2();
  const VectorXd q = (VectorXd(2) << 0.1, 0.2).finished();
  const VectorXd g = holding_torque(model, q);
  const VectorXd dq = VectorXd::Zero(2);
  // u = 2 N·m on joint 1 from the first sample on: r = 2 (1 - e^{-K t}).
  struct Outcome {
    double worst = 0.0;
    int sign_changes = 0;
  };
  auto run = [&](Discretization d, double K, double h) {
    ObserverOptions opt;
    opt.gain = VectorXd::Constant(1, K);
    opt.discretization = d;
    MomentumObserver obs(model, opt);
    Outcome out;
    double prev = 0.0;
    for (int k = 0; k <= static_cast<int>(0.5 / h); ++k) {
      const double tk = k * h;
      VectorXd tau = g;
      tau[0] += 2.0;
      obs.update(tk, q, dq, tau);
      out.worst =
          std::max(out.worst, std::abs(obs.residual()[0] - 2.0 * (1.0 - std::exp(-K * tk))));
      const double about = obs.residual()[0] - 2.0;  // overshoot above/below the final value
      if (k > 1 && about * prev < 0.0) ++out.sign_changes;
      prev = about;
    }
    return out;
  };
  const double K = 50.0;
  const Outcome exact_small = run(Discretization::kExact, K, 0.001);  // K dt = 0.05
  const Outcome euler_small = run(Discretization::kEuler, K, 0.001);
  const Outcome exact_big = run(Discretization::kExact, K, 0.03);  // K dt = 1.5
  const Outcome euler_big = run(Discretization::kEuler, K, 0.03);
  CHECK(exact_small.worst < 1e-12);
  CHECK(exact_big.worst < 1e-12);
  CHECK(euler_small.worst > 0.01);  // (1 - K dt)^k vs e^{-K t}: 1 % of the step at K dt = 0.05
  CHECK(euler_small.worst < 0.05);
  CHECK(euler_big.worst > 1.0);        // first step overshoots to 2 * 1.5 = 3
  CHECK(euler_big.sign_changes > 10);  // rings around the final value
  CHECK(exact_big.sign_changes == 0);
  CHECK(euler_small.sign_changes == 0);
}

TEST_CASE(
    "observer in motion from p(0) != 0: r = K/(s+K) u up to O(h^2), the p(0) = 0 form would be off",
    "[observe][observer]") {
  const RobotModel model = planar2();
  // q(t) = q0 + a sin(w t + phi): starts moving (dq(0) != 0, so p(0) != 0).
  test::SineMotion motion;
  motion.q0 = {0.3, 0.3};
  motion.a = {{0.8}, {0.6}};
  motion.w = {{1.3}, {2.1}};
  motion.phi = {{0.7}, {-0.4}};
  const double A[2] = {2.0, -1.0}, wu[2] = {3.0, 5.0};  // u_j = A_j sin(wu_j t)
  const double K = 30.0;
  auto errors = [&](double h, double& p0_norm) {
    ObserverOptions opt;
    opt.gain = VectorXd::Constant(1, K);
    MomentumObserver obs(model, opt);
    double worst = 0.0;
    const Log log = test::inverse_dynamics_log(
        model, test::regular_times(static_cast<int>(2.0 / h) + 1, h), motion,
        [&](double t, const VectorXd&, const VectorXd&, VectorXd& tau) {
          for (int j = 0; j < 2; ++j) tau[j] += A[j] * std::sin(wu[j] * t);
        });
    for (Eigen::Index k = 0; k < log.q.cols(); ++k) {
      const double t = log.t[static_cast<std::size_t>(k)];
      obs.update(t, log.q.col(k), log.dq.col(k), log.tau.col(k));
      if (k == 0) p0_norm = obs.initial_momentum().norm();
      for (int j = 0; j < 2; ++j)
        worst = std::max(worst, std::abs(obs.residual()[j] - sine_response(K, A[j], wu[j], t)));
    }
    return worst;
  };
  double p0 = 0.0;
  const double e1 = errors(0.002, p0);
  const double e2 = errors(0.001, p0);
  INFO("max error at h = 2 ms: " << e1 << ", at 1 ms: " << e2 << "; K |p(0)| = " << K * p0);
  CHECK(K * p0 > 10.0);  // the paper's p(0) = 0 form would start 10+ N·m off
  CHECK(e2 < 2e-3);      // vs |u| = 2 N·m
  CHECK(e1 / e2 > 3.5);  // second order
  CHECK(e1 / e2 < 4.5);
}

TEST_CASE("energy residual: sigma = k_D/(s+k_D) of dq^T u, sign as r",
          "[observe][observer][energy]") {
  const RobotModel model = planar2();
  const double kD = 20.0, h = 0.0005;
  ObserverOptions opt;
  opt.gain = VectorXd::Constant(1, 25.0);
  opt.energy_gain = kD;
  MomentumObserver obs(model, opt);
  // Reference: integrate sigma' = kD (dq^T u - sigma) with the same samples, finely (RK2 on the
  // linearly interpolated input: exact enough at h = 0.5 ms).
  double ref = 0.0, prev_in = 0.0, worst = 0.0, scale = 0.0;
  test::SineMotion motion;
  motion.q0 = {0.2, -0.3};
  motion.a = {{0.5}, {0.4}};
  motion.w = {{1.1}, {1.7}};
  motion.phi = {{0.0}, {0.5}};
  auto friction_like = [](const VectorXd& dq) {  // dq^T u >= 0
    VectorXd u(2);
    u << 1.5 * std::tanh(20 * dq[0]) + 0.5 * dq[0], 0.8 * std::tanh(20 * dq[1]);
    return u;
  };
  const Log log = test::inverse_dynamics_log(model, test::regular_times(4001, h), motion,
                                             [&](double, const VectorXd&, const VectorXd& dq,
                                                 VectorXd& tau) { tau += friction_like(dq); });
  for (Eigen::Index k = 0; k < log.q.cols(); ++k) {
    const double t = log.t[static_cast<std::size_t>(k)];
    const VectorXd dq = log.dq.col(k);
    obs.update(t, log.q.col(k), dq, log.tau.col(k));
    const double in = dq.dot(friction_like(dq));
    if (k > 0) {
      const FilterStep s = filter_step(kD, h, Discretization::kExact);
      ref = s.a * ref + s.b0 * prev_in + s.b1 * in;
    }
    prev_in = in;
    scale = std::max(scale, std::abs(in));
    worst = std::max(worst, std::abs(obs.energy_residual() - ref));
  }
  INFO("max |sigma - F[dq^T u]| = " << worst << " W, max |dq^T u| = " << scale << " W");
  CHECK(obs.energy_residual() > 0.0);  // friction takes power out: positive, like r
  CHECK(worst < 2e-3 * scale);
}

TEST_CASE("observer update performs no heap allocation, run_observer covers a log",
          "[observe][observer][alloc]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  ObserverOptions opt;
  opt.gain = VectorXd::LinSpaced(6, 10.0, 60.0);
  MomentumObserver obs(model, opt);
  const VectorXd q = VectorXd::LinSpaced(6, -1.0, 1.0), dq = VectorXd::LinSpaced(6, 0.5, -0.5),
                 tau = VectorXd::Constant(6, 3.0);
  obs.update(0.0, q, dq, tau);
  {
    test::AllocationCounter counter;
    for (int k = 1; k < 100; ++k) obs.update(k * 1e-3, q, dq, tau);
    CHECK(counter.count() == 0);
  }
  CHECK_THROWS_AS(obs.update(0.05, q, dq, tau), std::invalid_argument);  // time went back
  CHECK_THROWS_AS(obs.update(1.0, q, dq, VectorXd::Zero(5)), std::invalid_argument);
  ObserverOptions bad;
  bad.gain = VectorXd::Constant(3, 25.0);
  CHECK_THROWS_AS(MomentumObserver(model, bad), std::invalid_argument);
  bad.gain = VectorXd::Constant(1, -1.0);
  CHECK_THROWS_AS(MomentumObserver(model, bad), std::invalid_argument);

  // At rest at q, u = 1 N·m on every joint from the start.
  const Log log = test::inverse_dynamics_log(
      model, test::regular_times(50, 0.01), test::at_rest(q),
      [](double, const VectorXd&, const VectorXd&, VectorXd& tau_m) { tau_m.array() += 1.0; });
  const ObserverRun run = run_observer(model, log, opt);
  REQUIRE(run.r.cols() == 50);
  REQUIRE(run.u_direct.cols() == 50);
  CHECK(run.u_direct.col(20).isApprox(VectorXd::Constant(6, 1.0),
                                      1e-9));  // at rest: u_direct = tau - g
  CHECK(run.r(0, 49) == Approx(1.0 - std::exp(-10.0 * 0.49)).epsilon(1e-9));
}
