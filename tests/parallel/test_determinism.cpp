// Results do not depend on the thread count (ident/core/parallel.hpp, docs/performance.md
// "Parallel evaluation"): every parallel step is run with 1, 2 and 3 threads and compared bit for
// bit, the parallel observer against the streaming MomentumObserver it replaces, and the log
// reader's parallel pass against its serial pass on files with errors, comments and drops.

#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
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
  return test::inverse_dynamics_log(model, test::regular_times(samples, 1e-3), motion,
                                    [](double, const VectorXd&, const VectorXd& dq, VectorXd& tau) {
                                      for (Eigen::Index j = 0; j < dq.size(); ++j)
                                        tau[j] += 2.0 * std::tanh(dq[j] / 0.01) + dq[j];
                                    });
}

}  // namespace

TEST_CASE("parallel_for covers every index once, in chunks of consecutive indices", "[parallel]") {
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
        obs.update(log.t[static_cast<std::size_t>(k)], log.q.col(k), log.dq.col(k), log.tau.col(k));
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

namespace {

/// A 6-DoF CSV of `rows` rows (t, q, dq, tau; 6 decimals, ~186 bytes a row, as the UR logs),
/// 1 kHz with a 5 ms gap at row 1000; row `reset` (if < rows) starts again 1 s earlier.
std::string csv_text(std::size_t rows, std::size_t reset = static_cast<std::size_t>(-1)) {
  std::string text =
      "# robot: determinism\nt,q1,q2,q3,q4,q5,q6,dq1,dq2,dq3,dq4,dq5,dq6,"
      "tau1,tau2,tau3,tau4,tau5,tau6\n";
  text.reserve(rows * 190 + 200);
  char buf[64];
  double t = 10.0;
  for (std::size_t k = 0; k < rows; ++k) {
    t += k == 1000 ? 5e-3 : 1e-3;
    if (k == reset) t -= 1.0;
    std::snprintf(buf, sizeof buf, "%.6f", t);
    text += buf;
    for (int c = 0; c < 18; ++c) {
      const double v = (c < 6 ? 1.5 : c < 12 ? 0.4 : 40.0) * std::sin(0.3 * (c + 1) * t + c);
      std::snprintf(buf, sizeof buf, ",%.6f", v);
      text += buf;
    }
    text += '\n';
  }
  return text;
}

/// The row index that starts chunk `c` of `chunks` in read_log's parallel pass (first '\n' at or
/// after an even split of the data rows' bytes).
std::size_t chunk_start_row(const std::string& text, std::size_t c, std::size_t chunks) {
  const std::size_t begin = text.find('\n', text.find("t,q1")) + 1;
  const std::size_t at = begin + c * ((text.size() - begin) / chunks);
  const std::size_t nl = text.find('\n', at);
  const auto from = text.begin() + static_cast<std::ptrdiff_t>(begin);
  return static_cast<std::size_t>(
             std::count(from, text.begin() + static_cast<std::ptrdiff_t>(nl), '\n')) +
         1;
}

std::string write_text(const std::filesystem::path& dir, const std::string& name,
                       const std::string& text) {
  const std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

/// read_log's result, or its error message ("error: ..."), as one comparable value.
struct ReadOutcome {
  Log log;
  std::string error;
};

ReadOutcome read_outcome(const std::string& path, const LogOptions& opts) {
  ReadOutcome out;
  try {
    out.log = read_log(path, opts);
  } catch (const std::exception& e) {
    out.error = std::string("error: ") + e.what();
  }
  return out;
}

void check_same(const ReadOutcome& a, const ReadOutcome& b) {
  REQUIRE(a.error == b.error);
  if (!a.error.empty()) return;
  CHECK(same_bits(a.log.t, b.log.t));
  CHECK(same_bits(a.log.q, b.log.q));
  CHECK(same_bits(a.log.dq, b.log.dq));
  CHECK(same_bits(a.log.tau, b.log.tau));
  CHECK(a.log.comments == b.log.comments);
  CHECK(a.log.metadata == b.log.metadata);
  REQUIRE(a.log.gaps.size() == b.log.gaps.size());
  for (std::size_t i = 0; i < a.log.gaps.size(); ++i) {
    CHECK(a.log.gaps[i].index == b.log.gaps[i].index);
    CHECK(a.log.gaps[i].line == b.log.gaps[i].line);
  }
  REQUIRE(a.log.dropped_rows.size() == b.log.dropped_rows.size());
  for (std::size_t i = 0; i < a.log.dropped_rows.size(); ++i) {
    CHECK(a.log.dropped_rows[i].line == b.log.dropped_rows[i].line);
    CHECK(a.log.dropped_rows[i].field == b.log.dropped_rows[i].field);
  }
  CHECK(a.log.dt_median == b.log.dt_median);
}

}  // namespace

TEST_CASE("read_log: the parallel pass gives the serial result, errors and drops included",
          "[parallel][io]") {
  // 80000 rows (~15 MB): 3 chunks of the parallel pass (at least 4 MB each) for 2 and 3 threads.
  constexpr std::size_t kRows = 80000;
  const auto dir = test::scratch_dir("determinism-read");
  const std::string clean = csv_text(kRows);
  std::vector<std::pair<std::string, std::string>> files = {{"clean.csv", clean}};
  {  // a comment and a blank line half-way
    std::string text = clean;
    const std::size_t at = text.find('\n', text.size() / 2) + 1;
    text.insert(at, "# a note half-way\n\n");
    files.emplace_back("comment.csv", text);
  }
  {  // a ragged row near the end
    std::string text = clean;
    const std::size_t at = text.rfind('\n', text.size() - 5000);
    text.insert(at, ",7.0");
    files.emplace_back("ragged.csv", text);
  }
  // The clock reset 1 s back exactly at the first row of the second and the third chunk: only the
  // check across chunks sees it; and inside a chunk.
  REQUIRE(clean.size() / (std::size_t{4} << 20) == 3);
  files.emplace_back("reset_at_chunk1.csv", csv_text(kRows, chunk_start_row(clean, 1, 3)));
  files.emplace_back("reset_at_chunk2.csv", csv_text(kRows, chunk_start_row(clean, 2, 3)));
  files.emplace_back("reset_inside.csv", csv_text(kRows, 60123));
  {  // a duplicate timestamp (dropped with drop_invalid_rows)
    std::string text = clean;
    std::size_t at = 0;
    for (int line = 0; line < 50002; ++line) at = text.find('\n', at) + 1;
    const std::size_t end = text.find('\n', at);
    const std::size_t prev = text.rfind('\n', at - 2) + 1;
    text.replace(at, text.find(',', at) - at, text.substr(prev, text.find(',', prev) - prev));
    REQUIRE(end > at);
    files.emplace_back("duplicate_t.csv", text);
  }
  for (bool drop : {false, true}) {
    for (const auto& [name, text] : files) {
      CAPTURE(name, drop);
      const std::string path = write_text(dir, name, text);
      LogOptions opts;
      opts.n_joints = 6;
      opts.drop_invalid_rows = drop;
      ReadOutcome serial;
      {
        ThreadCount tc(1);
        serial = read_outcome(path, opts);
      }
      if (name == "clean.csv") {
        REQUIRE(serial.error.empty());
        CHECK(serial.log.n_samples() == kRows);
        REQUIRE(serial.log.gaps.size() == 1);
        CHECK(serial.log.gaps[0].line == 1003);  // comment, header, then row 1000 (0-based)
      }
      if (name != "clean.csv" && name != "comment.csv" && !drop) CHECK(!serial.error.empty());
      for (int threads : {2, 3}) {
        ThreadCount tc(threads);
        check_same(serial, read_outcome(path, opts));
      }
      // Chunks of at most 4 MB (4 of them, copied into buffers, on one thread too) and the
      // line-by-line pass dropping the pages it has read, on 1 to 3 threads: the same result.
      LogOptions streamed = opts;
      streamed.stream_from_bytes = std::size_t{1} << 20;
      for (int threads : {1, 2, 3}) {
        ThreadCount tc(threads);
        check_same(serial, read_outcome(path, streamed));
      }
    }
  }
  std::filesystem::remove_all(dir);
}
