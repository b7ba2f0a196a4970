#pragma once
// Ratios measured in the same run, so that they stay comparable on a shared, noisy machine:
// each iteration of a benchmark times `work` with one thread and with every core
// (ident/core/parallel.hpp), alternately, and the counters report the two wall times (best of
// the iterations) and serial / parallel.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <limits>

#include "ident/core/parallel.hpp"

namespace ident::bench {

/// Wall time of one call of f, s.
template <typename F>
double wall_seconds(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Times `work` with 1 thread, then with every core, in each iteration (the benchmark's own time
/// is the sum); counters serial_ms, parallel_ms (best of the iterations), speedup and threads.
template <typename F>
void serial_vs_parallel(benchmark::State& state, F&& work) {
  double serial = std::numeric_limits<double>::infinity(), parallel = serial;
  for (auto _ : state) {
    set_thread_count(1);
    serial = std::min(serial, wall_seconds(work));
    set_thread_count(0);
    parallel = std::min(parallel, wall_seconds(work));
  }
  state.counters["serial_ms"] = 1e3 * serial;
  state.counters["parallel_ms"] = 1e3 * parallel;
  state.counters["speedup"] = serial / parallel;
  state.counters["threads"] = thread_count();
}

}  // namespace ident::bench
