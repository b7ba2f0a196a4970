// Simulator speed: seconds of simulated 1 kHz motion per wall-clock second (real-time factor),
// friction excitation with default sensors and 4 physics steps per cycle.

#include <benchmark/benchmark.h>

#include "ident/sim/simulator.hpp"

namespace {

void BM_Simulate(benchmark::State& state, const char* rel) {
  const auto model = ident::RobotModel::load(std::string(IDENT_SOURCE_DIR) + "/" + rel);
  ident::sim::SimOptions o;
  o.duration = 20.0;
  o.sensors.log_current = model.current_gains().allFinite();
  double simulated = 0.0;
  for (auto _ : state) {
    const auto r = ident::sim::simulate(model, o);
    simulated += r.log.t.back();
    benchmark::DoNotOptimize(r.log.q.data());
  }
  state.counters["realtime_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_Simulate, ur10e, "models/ur10e/robot.yaml")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_Simulate, panda, "models/panda/robot.yaml")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

}  // namespace
