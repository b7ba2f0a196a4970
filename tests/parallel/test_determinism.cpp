// Results do not depend on the thread count (ident/core/parallel.hpp, docs/performance.md
// "Parallel evaluation"): every parallel step is run with 1, 2 and 3 threads and compared bit for
// bit, and the parallel observer against the streaming MomentumObserver it replaces.

#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "../support/paths.hpp"
#include "../support/synthetic_log.hpp"
#include "ident/core/parallel.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/momentum_observer.hpp"
#include "ident/observe/observer_run.hpp"

using namespace ident;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

/// Restores the default thread count when a test ends, also by an exception.
struct ThreadCount {
  explicit ThreadCount(int n) { set_thread_count(n); }
  ~ThreadCount() { set_thread_count(0); }
  ThreadCount(const ThreadCount&) = delete;
  ThreadCount& operator=(const ThreadCount&) = delete;
};

bool same_bits(const MatrixXd& a, const MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), static_cast<std::size_t>(a.size()) * sizeof(double)) == 0;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

/// 6-DoF motion over `samples` samples at 1 kHz with a smooth friction-like u; not at rest, so that
/// C^T dq and p matter.
Log moving_log(const RobotModel& model, Eigen::Index samples) {
  test::SineMotion motion;
  for (int j = 0; j < model.dof(); ++j) {
    motion.q0.push_back(0.1 * j);
    motion.a.push_back({0.8, 0.1});
    motion.w.push_back({0.7 + 0.2 * j, 5.0 + j});
    motion.phi.push_back({0.3 * j, 1.0});
  }
  return test::inverse_dynamics_log(
      model, test::regular_times(samples, 1e-3), motion,
      [](double, const VectorXd&, const VectorXd& dq, VectorXd& tau) {
        for (Eigen::Index j = 0; j < dq.size(); ++j) tau[j] += 2.0 * std::tanh(dq[j] / 0.01) + dq[j];
      });
}

}  // namespace

TEST_CASE("parallel_for covers every index once, in chunks of consecutive indices",
          "[parallel]") {
  for (int threads : {1, 2, 3, 7}) {
    ThreadCount tc(threads);
    CHECK(thread_count() == threads);
    for (std::ptrdiff_t n : {0, 1, 5, 1000}) {
      std::vector<int> hits(static_cast<std::size_t>(n), 0);
      parallel_for(n, [&](std::ptrdiff_t b, std::ptrdiff_t e) {
        for (std::ptrdiff_t i = b; i < e; ++i) ++hits[static_cast<std::size_t>(i)];
      });
      for (int h : hits) REQUIRE(h == 1);
    }
    // The first failing index's exception, as a serial loop would throw it.
    CHECK_THROWS_WITH(parallel_for(100,
                                   [](std::ptrdiff_t b, std::ptrdiff_t e) {
                                     for (std::ptrdiff_t i = b; i < e; ++i) {
                                       if (i >= 40) throw std::runtime_error(std::to_string(i));
                                     }
                                   }),
                      "40");
  }
  CHECK_THROWS_AS(set_thread_count(-1), std::invalid_argument);
  set_thread_count(0);
  CHECK(thread_count() >= 1);
}

TEST_CASE("run_observer: bit-identical for 1, 2 and 3 threads and to the streaming observer",
          "[parallel][observer]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  const Log log = moving_log(model, 9000);
  for (TorqueTiming timing : {TorqueTiming::kSampled, TorqueTiming::kHeld}) {
    for (Discretization disc : {Discretization::kExact, Discretization::kEuler}) {
      ObserverOptions opt;
      opt.gain = VectorXd::LinSpaced(6, 10.0, 60.0);
      opt.torque_timing = timing;
      opt.discretization = disc;
      // The reference: MomentumObserver fed sample by sample.
      MomentumObserver obs(model, opt);
      MatrixXd r(6, log.q.cols());
      std::vector<double> sigma(log.n_samples());
      for (Eigen::Index k = 0; k < log.q.cols(); ++k) {
        obs.update(log.t[static_cast<std::size_t>(k)], log.q.col(k), log.dq.col(k),
                   log.tau.col(k));
        r.col(k) = obs.residual();
        sigma[static_cast<std::size_t>(k)] = obs.energy_residual();
      }
      ObserverRun first;
      for (int threads : {1, 2, 3}) {
        ThreadCount tc(threads);
        const ObserverRun run = run_observer(model, log, opt);
        CHECK(same_bits(run.r, r));
        CHECK(same_bits(run.sigma, sigma));
        CHECK(run.max_gain_step == obs.max_gain_step());
        if (threads == 1) {
          first = run;
        } else {
          CHECK(same_bits(run.u_direct, first.u_direct));
        }
      }
      CHECK(first.r.cwiseAbs().maxCoeff() > 0.1);  // the comparison saw a signal
    }
  }
}

TEST_CASE("run_observer: a long log, 2 threads against 1 (workspaces share no KDL state)",
          "[parallel][observer]") {
  // KDL::Joint caches its last pose: workspaces sharing one KDL::Chain raced and gave results
  // that changed from run to run on long logs. Each workspace has its own chain.
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  // Two blocks of the parallel evaluation (65536 samples each, the second one partial).
  const Log log = moving_log(model, 70000);
  ObserverOptions opt;
  ObserverRun serial;
  {
    ThreadCount tc(1);
    serial = run_observer(model, log, opt);
  }
  for (int repeat = 0; repeat < 2; ++repeat) {
    ThreadCount tc(2);
    const ObserverRun run = run_observer(model, log, opt);
    CHECK(same_bits(run.r, serial.r));
    CHECK(same_bits(run.u_direct, serial.u_direct));
    CHECK(same_bits(run.sigma, serial.sigma));
  }
}
