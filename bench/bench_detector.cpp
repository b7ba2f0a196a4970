// Cost of one runtime detector cycle (Detector::update: observer with g, C^T dq, p, energy;
// friction model and its filter; thresholds), on a simulated 1 kHz log replayed in a loop.

#include <benchmark/benchmark.h>

#include "ident/runtime/detector.hpp"
#include "ident/sim/simulator.hpp"

namespace {

void BM_DetectorUpdate(benchmark::State& state, const char* rel) {
  const auto model = ident::RobotModel::load(std::string(IDENT_SOURCE_DIR) + "/" + rel);
  const int n = model.dof();
  ident::sim::SimOptions o;
  o.duration = 5.0;
  o.excitation = ident::sim::Excitation::kCollision;
  o.sensors.log_current = false;
  const auto run = ident::sim::simulate(model, o);
  ident::runtime::FrictionSet f;
  f.model = ident::FrictionModelType::kOdd;
  f.velocity_deadband = Eigen::VectorXd::Constant(n, 0.01);
  for (const auto& j : run.friction) {
    ident::JointFrictionParameters p;
    p.positive = {j.positive.coulomb, j.positive.static_friction, j.positive.viscous};
    p.negative = p.positive;
    f.joints.push_back(p);
  }
  ident::runtime::DetectorConfig c;
  c.thresholds = {Eigen::VectorXd::Constant(n, 5.0), Eigen::VectorXd::Constant(n, 5.0),
                  Eigen::VectorXd::Zero(n)};
  ident::runtime::Detector det(model, f, c);
  const auto& log = run.log;
  const auto N = static_cast<Eigen::Index>(log.n_samples());
  Eigen::Index k = 0;
  double t_offset = 0.0;
  for (auto _ : state) {
    const auto& out = det.update(log.t[static_cast<std::size_t>(k)] + t_offset, log.q.col(k),
                                 log.dq.col(k), log.tau.col(k), log.dq_des.col(k));
    benchmark::DoNotOptimize(out.tau_ext.data());
    if (++k == N) {
      k = 0;
      t_offset += log.t.back() + 0.001;
      det.reset();
    }
  }
}
BENCHMARK_CAPTURE(BM_DetectorUpdate, ur10e, "models/ur10e/robot.yaml")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DetectorUpdate, panda, "models/panda/robot.yaml")
    ->Unit(benchmark::kMicrosecond);

}  // namespace
