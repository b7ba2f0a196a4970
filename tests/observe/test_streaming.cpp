// The block-by-block forms the fits stream a log through (no n x N matrix): stream_observer
// against MomentumObserver fed sample by sample, for any block size and thread count;
// despike_row, classify_regions from velocity blocks and the breakaway windows against their
// definitions, computed here directly.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "../support/paths.hpp"
#include "../support/synthetic_log.hpp"
#include "ident/core/parallel.hpp"
#include "ident/observe/despike.hpp"
#include "ident/observe/momentum_observer.hpp"
#include "ident/observe/observer_run.hpp"
#include "ident/observe/regions.hpp"

using namespace ident;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

/// A moving UR10e log with irregular steps (2 s at ~1 kHz).
Log moving_log(const RobotModel& model) {
  std::mt19937 rng(7);
  test::SineMotion m;
  for (int j = 0; j < 6; ++j) {
    m.q0.push_back(0.2 * j - 0.5);
    m.a.push_back({0.4, 0.1});
    m.w.push_back({2.0 + 0.3 * j, 7.0});
    m.phi.push_back({0.1 * j, 1.0});
  }
  return test::inverse_dynamics_log(model, test::jittered_times(2.0, 1e-3, 0.3, rng), m,
                                    [](double t, const VectorXd&, const VectorXd&, VectorXd& tau) {
                                      tau.array() += std::sin(5.0 * t);
                                    });
}

/// A log of n joints with N samples at 1 kHz and nothing else (t and n_joints only).
Log clock_log(int n, Eigen::Index N) {
  Log log;
  log.n_joints = n;
  log.t = test::regular_times(N, 1e-3);
  return log;
}

/// Restores the thread count when a test ends.
struct Threads {
  explicit Threads(int n) { set_thread_count(n); }
  ~Threads() { set_thread_count(0); }
};

}  // namespace

TEST_CASE("stream_observer: MomentumObserver sample by sample, bit for bit, for any block size",
          "[observe][observer][stream]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  const Log log = moving_log(model);
  const auto N = static_cast<Eigen::Index>(log.n_samples());
  for (const TorqueTiming timing : {TorqueTiming::kSampled, TorqueTiming::kHeld}) {
    ObserverOptions opt;
    opt.gain = VectorXd::LinSpaced(6, 10.0, 60.0);
    opt.torque_timing = timing;
    // The reference: one update per sample, u_direct = beta - (p_k - p_{k-1}) / h_k.
    MomentumObserver obs(model, opt);
    MatrixXd r(6, N), u(6, N);
    std::vector<double> sigma(static_cast<std::size_t>(N));
    VectorXd prev_p;
    for (Eigen::Index k = 0; k < N; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      obs.update(log.t[ks], log.q.col(k), log.dq.col(k), log.tau.col(k));
      r.col(k) = obs.residual();
      u.col(k) =
          k == 0 ? VectorXd(obs.beta())
                 : VectorXd(obs.beta() - (obs.momentum() - prev_p) / (log.t[ks] - log.t[ks - 1]));
      prev_p = obs.momentum();
      sigma[ks] = obs.energy_residual();
    }
    for (const int threads : {1, 2}) {
      const Threads t(threads);
      for (const Eigen::Index block : {Eigen::Index{1}, Eigen::Index{7}, Eigen::Index{500}, N}) {
        INFO("timing " << static_cast<int>(timing) << ", threads " << threads << ", block "
                       << block);
        MatrixXd rs(6, N), us(6, N);
        std::vector<double> ss(static_cast<std::size_t>(N));
        Eigen::Index next = 0;
        bool in_order = true;
        stream_observer(
            model, log, opt,
            [&](Eigen::Index k0, Eigen::Index nb, MatrixXd& dq, MatrixXd& tau) {
              dq = log.dq.middleCols(k0, nb);
              tau = log.tau.middleCols(k0, nb);
            },
            [&](const ObserverBlock& b) {
              in_order = in_order && b.k0 == next && b.r.cols() <= block;
              next = b.k0 + b.r.cols();
              rs.middleCols(b.k0, b.r.cols()) = b.r;
              us.middleCols(b.k0, b.r.cols()) = b.u_direct;
              std::copy(b.sigma.begin(), b.sigma.end(), ss.begin() + b.k0);
            },
            block);
        CHECK(in_order);
        CHECK(next == N);
        Eigen::Index bad = -1;
        for (Eigen::Index k = 0; k < N && bad < 0; ++k)
          if (!(rs.col(k).array() == r.col(k).array()).all()) bad = k;
        INFO("first differing sample " << bad << " of " << N << ", max diff "
                                       << (rs - r).cwiseAbs().maxCoeff());
        CHECK((rs.array() == r.array()).all());
        CHECK((us.array() == u.array()).all());
        CHECK(ss == sigma);
      }
    }
  }
}

TEST_CASE("stream_observer over a sample range: a MomentumObserver started there, bit for bit",
          "[observe][observer][stream]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  const Log log = moving_log(model);
  const auto N = static_cast<Eigen::Index>(log.n_samples());
  const Eigen::Index b = 300, e = N - 200;  // a piece between two gaps, as the envelope runs it
  ObserverOptions opt;
  opt.gain = VectorXd::LinSpaced(6, 10.0, 60.0);
  opt.torque_timing = TorqueTiming::kHeld;  // the first sample of the range holds nothing
  MomentumObserver obs(model, opt);
  MatrixXd r(6, e - b), u(6, e - b);
  VectorXd prev_p;
  for (Eigen::Index k = b; k < e; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    obs.update(log.t[ks], log.q.col(k), log.dq.col(k), log.tau.col(k));
    r.col(k - b) = obs.residual();
    u.col(k - b) =
        k == b ? VectorXd(obs.beta())
               : VectorXd(obs.beta() - (obs.momentum() - prev_p) / (log.t[ks] - log.t[ks - 1]));
    prev_p = obs.momentum();
  }
  auto input = [&](Eigen::Index k0, Eigen::Index nb, MatrixXd& dq, MatrixXd& tau) {
    dq = log.dq.middleCols(k0, nb);
    tau = log.tau.middleCols(k0, nb);
  };
  for (const int threads : {1, 2}) {
    const Threads t(threads);
    MatrixXd rs = MatrixXd::Constant(6, e - b, std::numeric_limits<double>::quiet_NaN());
    MatrixXd us = rs;
    Eigen::Index next = b;
    stream_observer(
        model, log, opt, input,
        [&](const ObserverBlock& blk) {
          CHECK(blk.k0 == next);  // the log's sample indices
          next = blk.k0 + blk.r.cols();
          rs.middleCols(blk.k0 - b, blk.r.cols()) = blk.r;
          us.middleCols(blk.k0 - b, blk.r.cols()) = blk.u_direct;
        },
        97, SampleRange{b, e});
    CHECK(next == e);
    CHECK((rs.array() == r.array()).all());
    CHECK((us.array() == u.array()).all());
  }
  auto none = [](const ObserverBlock&) {};
  CHECK_THROWS_AS(stream_observer(model, log, opt, input, none, 97, SampleRange{e, b}),
                  std::invalid_argument);
  CHECK_THROWS_AS(stream_observer(model, log, opt, input, none, 97, SampleRange{0, N + 1}),
                  std::invalid_argument);
}

TEST_CASE(
    "stream_observer: a time that goes back throws, as the observer does, on any thread count",
    "[observe][observer][stream]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  Log log = moving_log(model);
  log.t[1200] = log.t[1199];  // in the third block of 500
  ObserverOptions opt;
  auto input = [&](Eigen::Index k0, Eigen::Index nb, MatrixXd& dq, MatrixXd& tau) {
    dq = log.dq.middleCols(k0, nb);
    tau = log.tau.middleCols(k0, nb);
  };
  for (const int threads : {1, 2}) {
    const Threads t(threads);
    Eigen::Index seen = 0;
    CHECK_THROWS_AS(
        stream_observer(
            model, log, opt, input, [&](const ObserverBlock& b) { seen = b.k0 + b.r.cols(); }, 500),
        std::invalid_argument);
    CHECK(seen <= 1000);  // no block past the bad sample reached the sink
    // A sink's own error comes out too.
    CHECK_THROWS_AS(stream_observer(
                        model, moving_log(model), opt, input,
                        [](const ObserverBlock& b) {
                          if (b.k0 > 0) throw std::runtime_error("sink");
                        },
                        500),
                    std::runtime_error);
  }
}

TEST_CASE("despike_row: the samples far from their 7-sample median, and nothing else",
          "[observe][despike][stream]") {
  const Eigen::Index N = 400, n = 3;
  MatrixXd x(n, N);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (Eigen::Index k = 0; k < N; ++k)
    for (Eigen::Index j = 0; j < n; ++j)
      x(j, k) = std::sin(0.05 * static_cast<double>(k) + static_cast<double>(j)) + noise(rng);
  const std::vector<Eigen::Index> spikes{0, 57, 200, 201 + 5, N - 1};
  for (Eigen::Index k : spikes) x(1, k) += 3.0;
  std::vector<std::pair<Eigen::Index, double>> got;
  const std::size_t count = despike_row(x.data() + 1, N, n, 8.0,
                                        [&](Eigen::Index k, double m) { got.emplace_back(k, m); });
  REQUIRE(count == got.size());
  REQUIRE(got.size() == spikes.size());
  for (std::size_t i = 0; i < spikes.size(); ++i) {
    const Eigen::Index k = spikes[i];
    CHECK(got[i].first == k);
    // The median of the neighbourhood k-3..k+3, shifted inside at the ends.
    const Eigen::Index a = std::clamp<Eigen::Index>(k - 3, 0, N - 7);
    std::vector<double> w;
    for (Eigen::Index d = 0; d < 7; ++d) w.push_back(x(1, a + d));
    std::nth_element(w.begin(), w.begin() + 3, w.end());
    CHECK(got[i].second == w[3]);
  }
  // The clean rows: nothing.
  CHECK(despike_row(x.data(), N, n, 8.0, [](Eigen::Index, double) {}) == 0);
}

TEST_CASE("classify_regions from velocity blocks: slip, stick, breakaway by their definitions",
          "[observe][regions][stream]") {
  const int n = 2;
  const Eigen::Index N = 3000;
  const Log log = clock_log(n, N);
  // Velocity: rests and motions of different lengths per joint (not stored in the log).
  MatrixXd v(n, N);
  for (Eigen::Index k = 0; k < N; ++k) {
    v(0, k) = std::sin(0.004 * static_cast<double>(k)) > 0.3 ? 0.2 : 0.0;
    v(1, k) = (k / 250) % 3 == 0 ? -0.05 : 1e-4;
  }
  RegionOptions ro;
  ro.eps = VectorXd::Constant(n, 0.01);
  ro.lookahead = 0.05;
  for (const Eigen::Index block : {Eigen::Index{1}, Eigen::Index{333}, N}) {
    const RegionMap map = classify_regions(
        log, ro, [&](Eigen::Index k0, Eigen::Index nb, MatrixXd& dq) { dq = v.middleCols(k0, nb); },
        block);
    bool ok = true;
    for (int j = 0; j < n; ++j) {
      for (Eigen::Index k = 0; k < N; ++k) {
        Region expected = Region::kSlip;
        if (std::abs(v(j, k)) < ro.eps[j]) {
          expected = Region::kStick;
          for (Eigen::Index i = k; i < N && log.t[i] - log.t[k] <= ro.lookahead; ++i)
            if (std::abs(v(j, i)) >= ro.eps[j]) expected = Region::kBreakaway;
        }
        ok = ok && map.at(j, static_cast<std::size_t>(k)) == expected;
      }
    }
    INFO("block " << block);
    CHECK(ok);
  }
}

TEST_CASE("breakaway windows hold every sample an event's values read",
          "[observe][regions][stream]") {
  const int n = 2;
  const Eigen::Index N = 4000;
  Log log = clock_log(n, N);
  log.dq = MatrixXd::Zero(n, N);
  for (Eigen::Index k = 0; k < N; ++k) {
    log.dq(0, k) = (k / 700) % 2 == 1 ? 0.3 : 0.0;
    log.dq(1, k) = (k / 450) % 2 == 1 ? -0.2 : 0.0;
  }
  std::mt19937 rng(11);
  std::normal_distribution<double> z(0.0, 1.0);
  MatrixXd u(n, N), r(n, N);
  for (Eigen::Index k = 0; k < N; ++k)
    for (int j = 0; j < n; ++j) {
      // A ramp that grows over each rest, with noise: the ramp fit has something to follow.
      u(j, k) = 0.002 * static_cast<double>(k % 450) + 0.05 * z(rng);
      r(j, k) = z(rng);
    }
  RegionOptions ro;
  ro.eps = VectorXd::Constant(n, 0.01);
  const RegionMap regions = classify_regions(log, ro);
  const VectorXd gain = VectorXd::Constant(n, 25.0);
  BreakawayOptions bo;
  const std::vector<BreakawayWindow> windows = breakaway_windows(log, regions, gain, bo);
  REQUIRE(windows.size() >= 6);
  for (const BreakawayWindow& w : windows) {
    const BreakawayEvent& e = w.event;
    const auto j = static_cast<Eigen::Index>(e.joint);
    INFO("joint " << e.joint + 1 << " sample " << e.sample);
    // The definitions over the whole rows.
    double peak_direct = -std::numeric_limits<double>::infinity();
    for (std::size_t i = e.rest_start; i < e.sample; ++i)
      if (i + 1 == e.sample || log.t[i] >= e.t - bo.pre_window)
        peak_direct = std::max(peak_direct, e.direction * u(j, static_cast<Eigen::Index>(i)));
    double peak_observer = -std::numeric_limits<double>::infinity();
    for (std::size_t i = e.rest_start; i < static_cast<std::size_t>(N); ++i)
      if (log.t[i] >= e.t - bo.pre_window && log.t[i] <= e.t + bo.lag_periods / gain[j])
        peak_observer = std::max(peak_observer, e.direction * r(j, static_cast<Eigen::Index>(i)));
    std::vector<double> row;
    for (std::size_t i = e.rest_start; i < e.sample; ++i)
      row.push_back(u(j, static_cast<Eigen::Index>(i)));
    const double ramp =
        holding_ramp_end(log.t, row.data(), e.rest_start, e.rest_start, e.sample, e.direction, bo);
    // Only the windows' samples (a read outside them is out of bounds): the same values.
    std::vector<double> uw, rw;
    for (std::size_t i = w.u_begin; i < e.sample; ++i)
      uw.push_back(u(j, static_cast<Eigen::Index>(i)));
    for (std::size_t i = w.r_begin; i < w.r_end; ++i)
      rw.push_back(r(j, static_cast<Eigen::Index>(i)));
    const BreakawayEvent f = finish_breakaway(w, log.t, uw.data(), rw.data(), bo);
    CHECK(f.peak_direct == peak_direct);
    CHECK(f.peak_observer == peak_observer);
    CHECK(std::isfinite(ramp));
    CHECK(f.hold_ramp == ramp);
    // holding_ramp_begin is the first sample the ramp reads: u from there gives the same value,
    // u from one sample later cannot give one.
    const std::size_t b = holding_ramp_begin(log.t, e.rest_start, e.sample, bo);
    REQUIRE(b >= e.rest_start);
    REQUIRE(b < e.sample);
    CHECK(holding_ramp_end(log.t, row.data() + (b - e.rest_start), b, e.rest_start, e.sample,
                           e.direction, bo) == ramp);
    CHECK(std::isnan(holding_ramp_end(log.t, row.data() + (b + 1 - e.rest_start), b + 1,
                                      e.rest_start, e.sample, e.direction, bo)));
  }
}
