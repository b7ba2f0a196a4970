// Throughput of the log reader and writer (bytes of CSV per second).
//   ReadLog/6dof_100MB : a generated ~100 MB 6-DoF log (t, q, dq, tau; 19 columns, 6 decimals,
//                        like the UR logs), written once into /tmp; wall time (the pass is
//                        parallel). ..._SerialVsParallel: 1 thread and every core, same run.
//   ReadLog/ur10e_map  : a real UR10e log (31 columns, headerless, column map, currents), when
//                        ../shared/data is present.
//   WriteLog/6dof      : write_log of 50k samples (shortest round-trip formatting, atomic write).
// Run: build/bench/ident_bench --benchmark_filter=Log

#include <benchmark/benchmark.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/io/log_writer.hpp"
#include "bench_ratio.hpp"

namespace {

constexpr std::size_t kTargetBytes = 100'000'000;

void append_fixed(std::string& out, double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 6);
  out.append(buf, res.ptr);
}

// Deterministic content: smooth joint motion plus a fast ripple, 1 kHz with a jitter pattern.
const std::string& generated_log() {
  static const std::string path = [] {
    std::string text =
        "# robot: bench6\nt,q1,q2,q3,q4,q5,q6,dq1,dq2,dq3,dq4,dq5,dq6,tau1,tau2,"
        "tau3,tau4,tau5,tau6\n";
    text.reserve(kTargetBytes + 4096);
    double t = 100.0;
    for (std::size_t k = 0; text.size() < kTargetBytes; ++k) {
      t += 1e-3 + ((k % 7 == 0) ? 2e-4 : 0.0);
      append_fixed(text, t);
      for (int j = 0; j < 6; ++j) {
        text += ',';
        append_fixed(text, 1.5 * std::sin(0.3 * (j + 1) * t) + 1e-4 * std::sin(50.0 * t));
      }
      for (int j = 0; j < 6; ++j) {
        text += ',';
        append_fixed(text, 0.45 * (j + 1) * std::cos(0.3 * (j + 1) * t));
      }
      for (int j = 0; j < 6; ++j) {
        text += ',';
        append_fixed(text, (60.0 / (j + 1)) * std::sin(0.2 * t + j));
      }
      text += '\n';
    }
    const std::string p =
        (std::filesystem::temp_directory_path() / "ident_bench_log_6dof.csv").string();
    std::error_code ec;
    if (std::filesystem::file_size(p, ec) != text.size()) {
      std::ofstream(p, std::ios::binary) << text;
    }
    return p;
  }();
  return path;
}

void ReadLog_6dof_100MB(benchmark::State& state) {
  const std::string& path = generated_log();
  ident::LogOptions opts;
  opts.n_joints = 6;
  std::size_t samples = 0;
  for (auto _ : state) {
    const ident::Log log = ident::read_log(path, opts);
    samples = log.n_samples();
    benchmark::DoNotOptimize(log.q.data());
  }
  const auto bytes = static_cast<std::int64_t>(std::filesystem::file_size(path));
  state.SetBytesProcessed(state.iterations() * bytes);
  state.counters["samples"] = static_cast<double>(samples);
  state.counters["MB"] = static_cast<double>(bytes) / 1e6;
}
BENCHMARK(ReadLog_6dof_100MB)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

// The same read with 1 thread and with every core in each iteration: MB/s of both and the ratio.
void ReadLog_6dof_100MB_SerialVsParallel(benchmark::State& state) {
  const std::string& path = generated_log();
  ident::LogOptions opts;
  opts.n_joints = 6;
  ident::bench::serial_vs_parallel(state, [&] {
    const ident::Log log = ident::read_log(path, opts);
    benchmark::DoNotOptimize(log.q.data());
  });
  const double mb = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
  state.counters["serial_MB/s"] = mb / (1e-3 * state.counters["serial_ms"]);
  state.counters["parallel_MB/s"] = mb / (1e-3 * state.counters["parallel_ms"]);
}
BENCHMARK(ReadLog_6dof_100MB_SerialVsParallel)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5)
    ->UseRealTime();

void ReadLog_ur10e_map(benchmark::State& state) {
  const std::string data = std::string(IDENT_SOURCE_DIR) + "/../shared/data/ur10e/";
  const std::string path = data + "jointwise/ur-20_01_22-joint_6.csv";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("../shared/data not found");
    return;
  }
  const ident::ColumnMap map = ident::load_column_map(data + "ur10e.columns.yaml");
  ident::LogOptions opts;
  opts.n_joints = 6;
  opts.columns = &map;
  opts.current_gain = Eigen::VectorXd::Constant(6, 10.0);
  for (auto _ : state) {
    const ident::Log log = ident::read_log(path, opts);
    benchmark::DoNotOptimize(log.tau.data());
  }
  state.SetBytesProcessed(state.iterations() *
                          static_cast<std::int64_t>(std::filesystem::file_size(path)));
}
BENCHMARK(ReadLog_ur10e_map)->Unit(benchmark::kMillisecond);

void WriteLog_6dof(benchmark::State& state) {
  constexpr int kN = 50'000;
  ident::Log log;
  log.n_joints = 6;
  log.t.resize(kN);
  log.q.resize(6, kN);
  log.dq.resize(6, kN);
  log.tau.resize(6, kN);
  for (int k = 0; k < kN; ++k) {
    const double t = 1e-3 * k;
    log.t[static_cast<std::size_t>(k)] = t;
    for (int j = 0; j < 6; ++j) {
      log.q(j, k) = std::sin(0.3 * (j + 1) * t);
      log.dq(j, k) = 0.3 * (j + 1) * std::cos(0.3 * (j + 1) * t);
      log.tau(j, k) = 10.0 * std::sin(t + j);
    }
  }
  const std::string path =
      (std::filesystem::temp_directory_path() / "ident_bench_write_6dof.csv").string();
  for (auto _ : state) ident::write_log(path, log);
  state.SetBytesProcessed(state.iterations() *
                          static_cast<std::int64_t>(std::filesystem::file_size(path)));
  std::filesystem::remove(path);
}
BENCHMARK(WriteLog_6dof)->Unit(benchmark::kMillisecond);

}  // namespace
