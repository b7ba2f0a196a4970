// The filtered payload regressor against the observer itself: running the momentum observer on
// the same log with the model WITHOUT and WITH the payload must differ by exactly Phi pi (the
// payload's share of r, filtered by the observer's own discrete filter), for both
// discretizations, irregular steps and every shipped model. Plus restart, the static (gravity
// only) rows, and no heap allocation per step.

#include <catch2/catch.hpp>

#include <random>

#include "../support/alloc_counter.hpp"
#include "../support/paths.hpp"
#include "ident/model/dynamics.hpp"
#include "ident/model/payload_regressor.hpp"
#include "ident/observe/momentum_observer.hpp"
#include "ident/observe/observer_run.hpp"
#include "ident/payload/regressor_filter.hpp"

using namespace ident;

namespace {

/// An arbitrary log: smooth random motion, random drive torques, irregular steps.
Log random_log(int n, unsigned seed, double T = 3.0, double h = 0.002) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), step(0.5, 1.5);
  Log log;
  log.n_joints = n;
  log.t = {0.0};
  while (log.t.back() < T) log.t.push_back(log.t.back() + h * step(rng));
  const Eigen::Index N = static_cast<Eigen::Index>(log.t.size());
  log.q.resize(n, N);
  log.dq.resize(n, N);
  log.tau.resize(n, N);
  std::vector<double> a(static_cast<std::size_t>(n)), w(static_cast<std::size_t>(n)),
      ph(static_cast<std::size_t>(n)), tq(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    a[static_cast<std::size_t>(j)] = 0.8 * u(rng);
    w[static_cast<std::size_t>(j)] = 2.0 + u(rng);
    ph[static_cast<std::size_t>(j)] = 3.0 * u(rng);
    tq[static_cast<std::size_t>(j)] = 20.0 * u(rng);
  }
  for (Eigen::Index k = 0; k < N; ++k) {
    const double t = log.t[static_cast<std::size_t>(k)];
    for (int j = 0; j < n; ++j) {
      const std::size_t s = static_cast<std::size_t>(j);
      log.q(j, k) = 0.3 + a[s] * std::sin(w[s] * t + ph[s]);
      log.dq(j, k) = a[s] * w[s] * std::cos(w[s] * t + ph[s]);
      log.tau(j, k) = tq[s] * std::cos(1.3 * t + ph[s]);
    }
  }
  update_time_steps(log);
  return log;
}

}  // namespace

TEST_CASE("Phi pi = r(model) - r(model with the payload), to rounding", "[payload][regressor]") {
  const double m = 3.1;
  const Eigen::Vector3d c(0.04, -0.06, 0.12);
  Eigen::Matrix3d ic;
  ic << 0.02, 0.001, -0.002, 0.001, 0.03, 0.0015, -0.002, 0.0015, 0.015;
  const auto pi = payload_parameters(m, c, ic);
  for (const char* name : {"ur10e", "panda", "planar2"}) {
    const RobotModel plain =
        RobotModel::load(test::source_path(std::string("models/") + name + "/robot.yaml"));
    const RobotModel loaded = plain.with_payload(m, c, ic);
    const int n = plain.dof();
    const Log log = random_log(n, 7);
    for (const Discretization disc : {Discretization::kExact, Discretization::kEuler}) {
      INFO(name << (disc == Discretization::kExact ? " exact" : " euler"));
      ObserverOptions oo;
      oo.gain = Eigen::VectorXd::Constant(1, disc == Discretization::kExact ? 40.0 : 25.0);
      oo.discretization = disc;
      const ObserverRun r0 = run_observer(plain, log, oo);
      const ObserverRun r1 = run_observer(loaded, log, oo);
      DynamicsWorkspace ws(plain);
      PayloadRegressor reg[2] = {PayloadRegressor(n), PayloadRegressor(n)};
      PayloadRegressorFilter filt(n, PayloadMethod::kDynamic);
      double max_err = 0.0, max_val = 0.0;
      for (std::size_t k = 0; k < log.n_samples(); ++k) {
        const Eigen::Index kk = static_cast<Eigen::Index>(k);
        compute_payload_regressor(plain, ws, log.q.col(kk), log.dq.col(kk), reg[k % 2]);
        if (k > 0) {
          for (int j = 0; j < n; ++j) {
            filt.step(j, filter_step(oo.gain[0], log.t[k] - log.t[k - 1], disc), reg[(k - 1) % 2],
                      reg[k % 2]);
          }
        }
        const Eigen::VectorXd expected = r0.r.col(kk) - r1.r.col(kk);
        const Eigen::VectorXd got = filt.phi() * pi;
        max_err = std::max(max_err, (got - expected).cwiseAbs().maxCoeff());
        max_val = std::max(max_val, expected.cwiseAbs().maxCoeff());
      }
      CHECK(max_val > 1.0);  // the payload matters (N·m)
      CHECK(max_err < 1e-9 * max_val);
    }
  }
}

TEST_CASE("static rows are F[Yg], restart starts a fresh filter, linear in pi",
          "[payload][regressor]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  const int n = model.dof();
  const Log log = random_log(n, 3, 1.0);
  DynamicsWorkspace ws(model);
  PayloadRegressor reg[2] = {PayloadRegressor(n), PayloadRegressor(n)};
  PayloadRegressorFilter dyn(n, PayloadMethod::kDynamic), sta(n, PayloadMethod::kStatic),
      fresh(n, PayloadMethod::kDynamic);
  REQUIRE(dyn.columns() == 10);
  REQUIRE(sta.columns() == 4);
  Eigen::MatrixXd yg_filtered = Eigen::MatrixXd::Zero(n, 4);
  const std::size_t k_restart = log.n_samples() / 2;
  const double K = 25.0;
  for (std::size_t k = 0; k < log.n_samples(); ++k) {
    const Eigen::Index kk = static_cast<Eigen::Index>(k);
    compute_payload_regressor(model, ws, log.q.col(kk), log.dq.col(kk), reg[k % 2]);
    if (k > 0) {
      const FilterStep fs = filter_step(K, log.t[k] - log.t[k - 1], Discretization::kExact);
      yg_filtered = fs.a * yg_filtered + fs.b0 * reg[(k - 1) % 2].Yg + fs.b1 * reg[k % 2].Yg;
      for (int j = 0; j < n; ++j) {
        dyn.step(j, fs, reg[(k - 1) % 2], reg[k % 2]);
        sta.step(j, fs, reg[(k - 1) % 2], reg[k % 2]);
        if (k > k_restart) fresh.step(j, fs, reg[(k - 1) % 2], reg[k % 2]);
      }
    }
    if (k == k_restart) {
      dyn.restart(2);
      CHECK(dyn.phi().row(2).cwiseAbs().maxCoeff() == 0.0);
    }
  }
  CHECK((sta.phi() - yg_filtered).cwiseAbs().maxCoeff() <
        1e-12 * (1.0 + yg_filtered.cwiseAbs().maxCoeff()));
  // Row 2 restarted at k_restart equals a filter that started there; the other rows do not.
  CHECK((dyn.phi().row(2) - fresh.phi().row(2)).cwiseAbs().maxCoeff() <
        1e-12 * (1.0 + fresh.phi().row(2).cwiseAbs().maxCoeff()));
  CHECK((dyn.phi().row(1) - fresh.phi().row(1)).cwiseAbs().maxCoeff() > 1e-6);
  fresh.restart_all();
  CHECK(fresh.phi().cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("PayloadRegressorFilter::step performs no heap allocation",
          "[payload][regressor][alloc]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  const int n = model.dof();
  DynamicsWorkspace ws(model);
  PayloadRegressor a(n), b(n);
  PayloadRegressorFilter filt(n, PayloadMethod::kDynamic), sta(n, PayloadMethod::kStatic);
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(n, 0.3),
                        dq = Eigen::VectorXd::Constant(n, 0.5);
  compute_payload_regressor(model, ws, q, dq, a);
  compute_payload_regressor(model, ws, q, dq, b);
  const FilterStep fs = filter_step(25.0, 0.002, Discretization::kExact);
  std::size_t allocations = 0;
  {
    test::AllocationCounter counter;
    for (int j = 0; j < n; ++j) {
      filt.step(j, fs, a, b);
      sta.step(j, fs, a, b);
      filt.restart(j);
    }
    allocations = counter.count();
  }
  CHECK(allocations == 0);
}

TEST_CASE("payload method names", "[payload]") {
  CHECK(parse<PayloadMethod>("dynamic") == PayloadMethod::kDynamic);
  CHECK(std::string(to_string(PayloadMethod::kStatic)) == "static");
  CHECK_FALSE(parse<PayloadMethod>("Static"));
  CHECK(std::string(payload_parameter_symbols()[3]) == "m c_z");
}
