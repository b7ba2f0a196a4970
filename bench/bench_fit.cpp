// End-to-end identification cost: a 600k-sample 6-DoF log (UR10e model, 1 kHz, 10 minutes,
// generated in memory by inverse dynamics with a known friction law) through
// observer -> regions (deadband estimated) -> filtered regressor -> streaming LS fit.
// Target: <= 5 s. Also the parts: the observer alone, the LS accumulation alone. The fit and the
// observer run with 1 thread and every core in each iteration (bench_ratio.hpp).
// Run: build/bench/ident_bench --benchmark_filter=Fit

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "ident/fit/friction_fit.hpp"
#include "ident/fit/least_squares.hpp"
#include "ident/model/dynamics.hpp"
#include "ident/observe/momentum_observer.hpp"
#include "ident/observe/observer_run.hpp"
#include "bench_ratio.hpp"
#include "../tests/support/synthetic_log.hpp"

namespace {

using namespace ident;

struct BenchData {
  BenchData()
      : model(RobotModel::load(std::string(IDENT_SOURCE_DIR) + "/models/ur10e/robot.yaml")) {
    // q_j = 0.4 sin(w_j t + j) + 0.2 sin(2.7 w_j t), w_j = 0.5 + 0.13 j, at 1 kHz; the drive torque
    // adds the odd friction law fr and white noise (sigma 0.1 N·m) on every joint.
    test::SineMotion motion;
    for (int j = 0; j < model.dof(); ++j) {
      const double w = 0.5 + 0.13 * j;
      motion.q0.push_back(0.0);
      motion.a.push_back({0.4, 0.2});
      motion.w.push_back({w, 2.7 * w});
      motion.phi.push_back({static_cast<double>(j), 0.0});
    }
    JointFrictionParameters fr;
    fr.positive = {5.0, 0.0, {-1.0, 0.5, 8.0}};
    auto slip = [&fr](double v) {
      return friction_torque(FrictionModelType::kOdd, fr, false, Region::kSlip, v, 0.0);
    };
    std::mt19937 rng(1);
    std::normal_distribution<double> noise(0.0, 0.1);
    log = test::inverse_dynamics_log(
        model, test::regular_times(600000, 1e-3), motion,
        [&](double, const Eigen::VectorXd&, const Eigen::VectorXd& dq, Eigen::VectorXd& tau) {
          for (Eigen::Index j = 0; j < tau.size(); ++j) tau[j] += slip(dq[j]) + noise(rng);
        });
  }
  RobotModel model;
  Log log;
};

BenchData& data() {
  static BenchData d;
  return d;
}

void BM_Fit_EndToEnd_600k_6dof(benchmark::State& state) {
  BenchData& d = data();
  FrictionFitOptions o;
  o.model = FrictionModelType::kOdd;
  const std::vector<Log> logs = {d.log};
  bench::serial_vs_parallel(state, [&] {
    const FrictionFitResult res = fit_friction(d.model, logs, o);
    benchmark::DoNotOptimize(res.file.joints.data());
  });
  // Outside the timed loop: the fit is right (tau_c = 5 N·m in the generator on every joint).
  const FrictionFitResult check = fit_friction(d.model, logs, o);
  double worst = 0.0;
  for (const auto& j : check.file.joints)
    worst = std::max(worst, std::abs(j.params.positive.coulomb - 5.0));
  std::fprintf(stderr, "600k samples, 6 joints: max |tau_c - 5| = %.2e N·m, r2 j1 = %.6f\n", worst,
               check.file.joints[0].fit.r2);
  state.counters["samples"] = static_cast<double>(d.log.n_samples());
}
BENCHMARK(BM_Fit_EndToEnd_600k_6dof)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

// The observer with 1 thread and every core, and, in the same run, its bare per-sample dynamics
// (compute_gravity + compute_momentum_terms, what BM_Dynamics_* time one by one) over the same
// samples on one thread: dynamics_us and serial_us_per_sample are per sample, and
// serial_vs_dynamics says what the observer's recursion and bookkeeping add.
void BM_Fit_Observer_600k_6dof(benchmark::State& state) {
  BenchData& d = data();
  ObserverOptions o;
  bench::serial_vs_parallel(state, [&] {
    const ObserverRun run = run_observer(d.model, d.log, o);
    benchmark::DoNotOptimize(run.r.data());
  });
  DynamicsWorkspace ws(d.model);
  double sink = 0.0;
  const double dynamics = bench::wall_seconds([&] {
    for (Eigen::Index k = 0; k < d.log.q.cols(); ++k) {
      compute_gravity(d.model, ws, d.log.q.col(k));
      compute_momentum_terms(d.model, ws, d.log.q.col(k), d.log.dq.col(k));
      sink += ws.p[0] + ws.g[0];
    }
  });
  benchmark::DoNotOptimize(sink);
  const double N = static_cast<double>(d.log.n_samples());
  state.counters["dynamics_us"] = 1e6 * dynamics / N;
  state.counters["serial_us_per_sample"] = 1e3 * state.counters["serial_ms"] / N;
  state.counters["serial_vs_dynamics"] = 1e-3 * state.counters["serial_ms"] / dynamics;
}
BENCHMARK(BM_Fit_Observer_600k_6dof)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

void BM_Fit_StreamingLS_1M_rows_5(benchmark::State& state) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> rows(5 * 1024);
  for (double& v : rows) v = g(rng);
  for (auto _ : state) {
    StreamingLeastSquares ls(5);
    for (int i = 0; i < 1000000; ++i)
      ls.add(rows.data() + 5 * (i & 1023), rows[static_cast<std::size_t>(i & 1023)]);
    benchmark::DoNotOptimize(ls.solve().theta.data());
  }
}
BENCHMARK(BM_Fit_StreamingLS_1M_rows_5)->Unit(benchmark::kMillisecond);

}  // namespace
