// Cost of one runtime detector cycle (Detector::update: observer with g, C^T dq, p, energy;
// friction model and its filter; thresholds), on a simulated 1 kHz log replayed in a loop; the
// `_terms` variants with all three friction terms (Stribeck, temperature, load) and temperatures.

#include <benchmark/benchmark.h>

#include "ident/runtime/detector.hpp"
#include "ident/sim/simulator.hpp"

namespace {

void BM_DetectorUpdate(benchmark::State& state, const char* rel, bool terms) {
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
    if (terms) {
      p.reference_temperature = 30.0;
      for (ident::FrictionSide* s : {&p.positive, &p.negative}) {
        s->stribeck_velocity = 0.03;
        s->stribeck_exponent = 1.5;  // not 2: the general power
        s->temperature = {-0.01, -0.012, {0.0, 0.0, -1e-3}};
        s->load = 0.01;
      }
    }
    f.joints.push_back(p);
  }
  if (terms) f.terms = {true, true, true};
  const Eigen::VectorXd temperature = Eigen::VectorXd::LinSpaced(n, 25.0, 40.0);
  ident::runtime::DetectorConfig c;
  c.thresholds = {Eigen::VectorXd::Constant(n, 5.0), Eigen::VectorXd::Constant(n, 5.0),
                  Eigen::VectorXd::Zero(n)};
  ident::runtime::Detector det(model, f, c);
  const auto& log = run.log;
  const auto N = static_cast<Eigen::Index>(log.n_samples());
  Eigen::Index k = 0;
  double t_offset = 0.0;
  for (auto _ : state) {
    const double t = log.t[static_cast<std::size_t>(k)] + t_offset;
    const auto& out =
        terms ? det.update(t, log.q.col(k), log.dq.col(k), log.tau.col(k), log.dq_des.col(k),
                           temperature)
              : det.update(t, log.q.col(k), log.dq.col(k), log.tau.col(k), log.dq_des.col(k));
    benchmark::DoNotOptimize(out.tau_ext.data());
    if (++k == N) {
      k = 0;
      t_offset += log.t.back() + 0.001;
      det.reset();
    }
  }
}
BENCHMARK_CAPTURE(BM_DetectorUpdate, ur10e, "models/ur10e/robot.yaml", false)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DetectorUpdate, panda, "models/panda/robot.yaml", false)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DetectorUpdate, ur10e_terms, "models/ur10e/robot.yaml", true)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DetectorUpdate, panda_terms, "models/panda/robot.yaml", true)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
