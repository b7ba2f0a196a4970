// Wall time of `fit_dynamics` (regressor + base parameters + LS + consistent fit) on a long
// synthetic 6-DoF log (UR10e, true inertials 20-40 % off the URDF), and the cost of one regressor
// evaluation. Not Google Benchmark: one run of the whole pipeline (docs/dynamics.md "Speed").
//   build/bench/ident_bench_dynamics_fit [samples=600000]

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "../tests/dynamics/synthetic_log.hpp"
#include "ident/dynamics/dynamics_fit.hpp"

using namespace ident;
using Clock = std::chrono::steady_clock;

namespace {
double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}
}  // namespace

int main(int argc, char** argv) {
  const long samples = argc > 1 ? std::atol(argv[1]) : 600000;
  const RobotModel model =
      RobotModel::load(std::string(IDENT_SOURCE_DIR) + "/models/ur10e/robot.yaml");
  const int n = model.dof();
  const Eigen::VectorXd pi_true = test::perturbed_parameters(model, 17);
  test::SyntheticFriction fr{Eigen::VectorXd::Constant(n, 5.0), Eigen::VectorXd::Constant(n, 3.0)};
  const double rate = 1000.0;
  const std::vector<Log> logs = {
      test::synthetic_log(model, pi_true, fr, static_cast<double>(samples) / rate, rate, 0.05, 1)};

  // One regressor evaluation.
  RegressorWorkspace ws(model);
  const int reps = 200000;
  auto t0 = Clock::now();
  for (int i = 0; i < reps; ++i) {
    const auto k = static_cast<Eigen::Index>(i % samples);
    compute_regressor(model, ws, logs[0].q.col(k), logs[0].dq.col(k), logs[0].dq.col(k));
  }
  auto t1 = Clock::now();
  std::printf("compute_regressor (UR10e, 6 x 66): %.2f us per sample\n",
              1e6 * seconds(t0, t1) / reps);

  BaseParameterOptions bo;
  t0 = Clock::now();
  const BaseParameters base = compute_base_parameters(model, bo);
  t1 = Clock::now();
  std::printf("compute_base_parameters (%d random states): %.3f s, rank %d\n", bo.samples,
              seconds(t0, t1), base.rank);

  DynamicsFitOptions o;
  t0 = Clock::now();
  const DynamicsFitResult res = fit_dynamics(model, logs, o);
  t1 = Clock::now();
  std::printf(
      "fit_dynamics on %ld samples (%.0f s at %.0f Hz): %.2f s total (%.2f us per sample), Ceres "
      "%d iterations\n",
      samples, static_cast<double>(samples) / rate, rate, seconds(t0, t1),
      1e6 * seconds(t0, t1) / static_cast<double>(samples), res.ceres_iterations);
  std::printf("  %s\n", res.ceres_report.c_str());
  for (int j = 0; j < n; ++j) {
    std::printf("  joint %d: rows %zu, rms nominal %.4f corrected %.4f N*m\n", j + 1,
                res.rows[static_cast<std::size_t>(j)],
                res.fit_nominal[static_cast<std::size_t>(j)].rms,
                res.fit_corrected[static_cast<std::size_t>(j)].rms);
  }
  return 0;
}
