// The residual envelope (fit/residual_envelope.hpp) on the shipped simulated UR10e friction log:
// its residual against runtime::Detector's own (replay), its bins, its robustness to a contact in
// the fit log; and the friction.yaml `envelope:` key (round trip, strict reader).

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "../support/paths.hpp"
#include "ident/core/error.hpp"
#include "ident/fit/friction_fit.hpp"
#include "ident/fit/residual_envelope.hpp"
#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/runtime/detector_config.hpp"

using namespace ident;

namespace {

/// The envelope keeps |tau_ext| in float (residual_envelope.cpp): its quantiles are the double
/// ones rounded to float and read back from the shortest decimal, within one float ulp.
bool float_close(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::abs(a - b) <= 1.2e-7 * std::max(std::abs(a), std::abs(b)) + 1e-12;
}

struct Fitted {
  RobotModel model;
  Log log;
  FrictionFile file;
};

/// datasets/ur10e_friction.csv (60 s at 100 Hz, `ident simulate`) and its friction fit (odd).
const Fitted& ur10e() {
  static const Fitted f = [] {
    const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
    LogOptions lo;
    lo.n_joints = model.dof();
    lo.current_gain = model.current_gains();
    Log log = read_log(test::source_path("datasets/ur10e_friction.csv"), lo);
    FrictionFitOptions o;
    o.model = FrictionModelType::kOdd;
    FrictionFile file = fit_friction(model, {log}, o).file;
    return Fitted{model, std::move(log), std::move(file)};
  }();
  return f;
}

/// The detector's quantiles straight from a replay: rest (where the detector applied its rest
/// threshold: in the deadband for 3/K) and the envelope's bins.
ResidualEnvelope replay_envelope(const runtime::ReplayResult& r, const Log& log,
                                 const ResidualEnvelope& bins, int j) {
  std::vector<double> rest;
  std::vector<std::vector<double>> moving(static_cast<std::size_t>(bins.speed.size()));
  for (Eigen::Index k = 1; k < r.tau_ext.cols(); ++k) {
    const double v = std::abs(log.dq(j, k)), a = std::abs(r.tau_ext(j, k));
    if (r.settled(j, k)) {
      rest.push_back(a);
      continue;
    }
    Eigen::Index b = 0;
    while (b + 1 < bins.speed.size() && v > bins.speed[b]) ++b;
    moving[static_cast<std::size_t>(b)].push_back(a);
  }
  ResidualEnvelope e;
  e.rest_samples = rest.size();
  e.rest = envelope_quantile(rest, bins.quantile);
  e.moving.resize(bins.speed.size());
  for (std::size_t b = 0; b < moving.size(); ++b) {
    e.moving_samples.push_back(moving[b].size());
    e.moving[static_cast<Eigen::Index>(b)] = envelope_quantile(moving[b], bins.quantile);
  }
  return e;
}

/// The detector's quantiles over several logs, from Detector::update itself (valid samples only:
/// a gap's flagged samples and each restart's first are not), in the bins of `bins`.
std::vector<ResidualEnvelope> detector_envelopes(const RobotModel& model, const FrictionFile& file,
                                                 const std::vector<const Log*>& logs,
                                                 const std::vector<ResidualEnvelope>& bins) {
  const int n = model.dof();
  runtime::DetectorConfig cfg;
  cfg.observer_gain = file.observer_gain;
  cfg.discretization = file.discretization.value_or(Discretization::kExact);
  cfg.thresholds.rest = Eigen::VectorXd::Constant(n, 1e9);
  cfg.thresholds.moving = Eigen::VectorXd::Constant(n, 1e9);
  cfg.velocity_margin = 0.0;  // the envelope does not replay the plausibility faults
  runtime::Detector det(model, runtime::friction_set(file), cfg);
  std::vector<std::vector<double>> rest(static_cast<std::size_t>(n));
  std::vector<std::vector<std::vector<double>>> moving(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j)
    moving[static_cast<std::size_t>(j)].resize(
        static_cast<std::size_t>(bins[static_cast<std::size_t>(j)].speed.size()));
  for (const Log* log : logs) {
    det.reset();
    const Eigen::MatrixXd& dq_des = log->has_dq_des ? log->dq_des : log->dq;
    for (Eigen::Index k = 0; k < static_cast<Eigen::Index>(log->n_samples()); ++k) {
      const runtime::DetectorOutput& o =
          det.update(log->t[static_cast<std::size_t>(k)], log->q.col(k), log->dq.col(k),
                     log->tau.col(k), dq_des.col(k));
      if (!o.valid) continue;
      for (int j = 0; j < n; ++j) {
        const auto ju = static_cast<std::size_t>(j);
        const double a = std::abs(o.tau_ext[j]), v = std::abs(log->dq(j, k));
        if (o.settled[j]) {
          rest[ju].push_back(a);
          continue;
        }
        const Eigen::VectorXd& edges = bins[ju].speed;
        Eigen::Index b = 0;
        while (b + 1 < edges.size() && v > edges[b]) ++b;
        moving[ju][static_cast<std::size_t>(b)].push_back(a);
      }
    }
  }
  std::vector<ResidualEnvelope> out(static_cast<std::size_t>(n));
  for (std::size_t j = 0; j < out.size(); ++j) {
    const double q = bins[j].quantile;
    out[j].rest_samples = rest[j].size();
    out[j].rest = envelope_quantile(rest[j], q);
    out[j].moving.resize(static_cast<Eigen::Index>(moving[j].size()));
    for (std::size_t b = 0; b < moving[j].size(); ++b) {
      out[j].moving_samples.push_back(moving[j][b].size());
      out[j].moving[static_cast<Eigen::Index>(b)] = envelope_quantile(moving[j][b], q);
    }
  }
  return out;
}

/// Envelope (unscreened) against the detector's own quantiles, joint by joint.
void check_against_detector(const RobotModel& model, const FrictionFile& file,
                            const std::vector<const Log*>& logs, double q) {
  EnvelopeOptions o;
  o.screen = false;
  o.stops.enabled = false;  // the detector counts every valid sample
  o.quantile = q;
  const EnvelopeResult env = residual_envelope(model, file, logs, o);
  const std::vector<ResidualEnvelope> d = detector_envelopes(model, file, logs, env.joints);
  for (std::size_t j = 0; j < d.size(); ++j) {
    INFO("joint " << j + 1);
    const ResidualEnvelope& e = env.joints[j];
    CHECK(d[j].rest_samples == e.rest_samples);
    CHECK(d[j].moving_samples == e.moving_samples);
    CHECK(float_close(d[j].rest, e.rest));
    REQUIRE(d[j].moving.size() == e.moving.size());
    for (Eigen::Index b = 0; b < e.moving.size(); ++b)
      CHECK(float_close(d[j].moving[b], e.moving[b]));
  }
}

/// A half-sine pulse of `peak` N·m and `duration` s added to joint j's drive torque from t0: what a
/// contact on the arm looks like to the observer (it sees the drive torque the contact does not
/// explain).
Log with_pulse(Log log, int j, double t0, double duration, double peak) {
  for (std::size_t k = 0; k < log.n_samples(); ++k) {
    const double s = (log.t[k] - t0) / duration;
    if (s > 0.0 && s < 1.0) log.tau(j, static_cast<Eigen::Index>(k)) += peak * std::sin(M_PI * s);
  }
  return log;
}

/// Start of the first `duration` s window after 5 s where joint j is moving (|dq| >= 20 eps) or
/// at rest (|dq| < eps) throughout, with `duration` s of the same before and after.
double find_window(const Log& log, int j, double eps, bool moving, double duration, double K) {
  // At rest the detector's rest bound applies after 3/K in the deadband.
  const double settle = moving ? 0.0 : 3.0 / K;
  std::size_t start = 0;
  bool in = false;
  for (std::size_t k = 0; k < log.n_samples(); ++k) {
    const double v = std::abs(log.dq(j, static_cast<Eigen::Index>(k)));
    const bool ok = log.t[k] > 5.0 && (moving ? v >= 20.0 * eps : v < eps);
    if (!ok) {
      in = false;
      continue;
    }
    if (!in) start = k;
    in = true;
    if (log.t[k] - log.t[start] >= settle + 3.0 * duration) return log.t[start] + settle + duration;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

FrictionFile file_with_envelopes() {
  FrictionFile f;
  f.robot = "robot.yaml";
  f.model = FrictionModelType::kOdd;
  f.velocity_deadband = Eigen::Vector2d(0.001, 0.002);
  f.observer_gain = Eigen::Vector2d(25, 25);
  for (int j = 0; j < 2; ++j) {
    JointFriction jf;
    jf.name = "joint" + std::to_string(j + 1);
    jf.params.positive.coulomb = 2.0 + j;
    jf.params.positive.static_friction = 3.0;
    jf.params.positive.viscous = {0.0, 0.1, 1.0 / 3.0};
    jf.params.negative = jf.params.positive;
    jf.standard_error.reset();
    jf.has_fit = false;
    ResidualEnvelope e;
    e.quantile = 0.999;
    if (j == 0) {
      e.rest = 0.1 + 0.2;  // 0.30000000000000004: written in the shortest form that reads back
      e.rest_samples = 1234;
      e.speed = Eigen::Vector3d(0.05, 0.2, 1.7);
      e.moving = Eigen::Vector3d(1.5, 2.25, 4.0);
      e.moving_samples = {5000, 6001, 7002};
    } else {
      e.rest = std::numeric_limits<double>::quiet_NaN();  // never at rest: `rest: null`
      e.rest_samples = 0;
    }
    jf.envelope = e;
    f.joints.push_back(jf);
  }
  return f;
}

std::string error_of(const std::string& text) {
  try {
    (void)parse_friction_yaml(text, "f.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

/// `log` without the samples `drop` selects (t, q, dq, tau, dq_des; no contact column).
template <class Drop>
Log without(const Log& log, Drop drop) {
  std::vector<Eigen::Index> kept;
  for (Eigen::Index k = 0; k < static_cast<Eigen::Index>(log.n_samples()); ++k)
    if (!drop(k)) kept.push_back(k);
  const auto N = static_cast<Eigen::Index>(kept.size());
  Log g = log;
  g.t.clear();
  for (Eigen::Index i = 0; i < N; ++i) {
    const Eigen::Index k = kept[static_cast<std::size_t>(i)];
    g.t.push_back(log.t[static_cast<std::size_t>(k)]);
    g.q.col(i) = log.q.col(k);
    g.dq.col(i) = log.dq.col(k);
    g.tau.col(i) = log.tau.col(k);
    if (g.has_dq_des) g.dq_des.col(i) = log.dq_des.col(k);
  }
  g.q.conservativeResize(Eigen::NoChange, N);
  g.dq.conservativeResize(Eigen::NoChange, N);
  g.tau.conservativeResize(Eigen::NoChange, N);
  if (g.has_dq_des) g.dq_des.conservativeResize(Eigen::NoChange, N);
  g.contact.clear();
  return g;
}

}  // namespace

TEST_CASE("envelope_quantile: the ceil(q N)-th smallest", "[fit][envelope]") {
  std::vector<double> x;
  for (int i = 1000; i >= 1; --i) x.push_back(i);
  CHECK(envelope_quantile(x, 0.999) == 999.0);
  CHECK(envelope_quantile(x, 1.0) == 1000.0);
  CHECK(envelope_quantile(x, 0.5) == 500.0);
  std::vector<double> few = {3.0, 1.0, 2.0};
  CHECK(envelope_quantile(few, 0.999) == 3.0);  // fewer than 1 / (1 - q) samples: the largest
  std::vector<double> none;
  CHECK(std::isnan(envelope_quantile(none, 0.999)));
}

TEST_CASE("envelope residual is the runtime detector's tau_ext (replay of the fit log)",
          "[fit][envelope]") {
  const Fitted& f = ur10e();
  const int n = f.model.dof();
  runtime::DetectorConfig cfg;
  cfg.observer_gain = f.file.observer_gain;
  cfg.discretization = f.file.discretization.value_or(Discretization::kExact);
  cfg.thresholds.rest = Eigen::VectorXd::Constant(n, 1e9);
  cfg.thresholds.moving = Eigen::VectorXd::Constant(n, 1e9);
  runtime::Detector det(f.model, runtime::friction_set(f.file), cfg);
  const runtime::ReplayResult r = runtime::replay(det, f.log, 0.2);
  REQUIRE(r.faults == 0);
  const Eigen::MatrixXd tau_ext = detector_residual(f.model, f.file, f.log);
  // Both run the same observer and the same filter steps in the same order: equal to rounding.
  // The quantile is 1-Lipschitz in the largest difference, so the envelopes agree as closely.
  const Eigen::Index valid = tau_ext.cols() - 1;  // the first sample is not valid in either
  const double diff = (tau_ext.rightCols(valid) - r.tau_ext.rightCols(valid)).cwiseAbs().maxCoeff();
  std::printf("[numbers] envelope vs detector replay: max |tau_ext difference| %.3g N·m\n", diff);
  CHECK(diff <= 1e-9);
  EnvelopeOptions o;
  o.screen = false;
  o.quantile = 0.99;  // several speed bins on this 60 s log
  const EnvelopeResult env = residual_envelope(f.model, f.file, {&f.log}, o);
  for (int j = 0; j < n; ++j) {
    INFO("joint " << j + 1);
    const ResidualEnvelope& e = env.joints[static_cast<std::size_t>(j)];
    const ResidualEnvelope d = replay_envelope(r, f.log, e, j);
    CHECK(d.rest_samples == e.rest_samples);
    CHECK(float_close(d.rest, e.rest));
    REQUIRE(d.moving.size() == e.moving.size());
    CHECK(d.moving_samples == e.moving_samples);
    for (Eigen::Index b = 0; b < e.moving.size(); ++b) CHECK(float_close(d.moving[b], e.moving[b]));
    CHECK(env.max_moving[j] == Approx(r.max_moving[j]).margin(1e-9));
    CHECK(env.max_rest[j] == Approx(r.max_rest[j]).margin(1e-9));
  }
}

TEST_CASE("envelope across a gap: the detector's restart, its flagged samples not counted",
          "[fit][envelope]") {
  const Fitted& f = ur10e();
  // 0.2 s of samples taken out at t = 30 s: a step of 0.21 s, longer than max_step (0.05 s).
  const Log g = without(f.log, [&](Eigen::Index k) {
    const double t = f.log.t[static_cast<std::size_t>(k)];
    return t > 30.0 && t < 30.2;
  });
  const auto N = static_cast<Eigen::Index>(g.n_samples());
  const EnvelopeResult env = residual_envelope(f.model, f.file, {&g});
  // One sample before the gap's three fewer than without a gap would count (N - 1 - 3).
  CHECK(env.joints[0].rest_samples + env.joints[0].moving_samples[0] + env.screened[0] ==
        static_cast<std::size_t>(N) - 4);
  check_against_detector(f.model, f.file, {&g}, 0.99);
}

TEST_CASE("envelope across a second gap while the first confirms, and a gap next to the end",
          "[fit][envelope]") {
  const Fitted& f = ur10e();
  // Gaps at t = 30 s and one sample later (the detector is still confirming the first: no piece
  // between them), and one sample before the log's last: the pieces are [0, a), [a + 1 + 2, N - 1)
  // and nothing after the last gap.
  Eigen::Index a = 0;
  while (f.log.t[static_cast<std::size_t>(a)] < 30.2) ++a;  // the first sample kept after 30 s
  const auto N0 = static_cast<Eigen::Index>(f.log.n_samples());
  const Log g = without(f.log, [&](Eigen::Index k) {
    const double t = f.log.t[static_cast<std::size_t>(k)];
    return (t > 30.0 && t < 30.2) || (k > a && k < a + 100) || (k > N0 - 100 && k < N0 - 1);
  });
  const auto M = static_cast<Eigen::Index>(g.n_samples());
  const EnvelopeResult env = residual_envelope(f.model, f.file, {&g});
  // [0, p) and [p + 3, M - 1) with p the sample after the first gap, each without its first
  // sample: (p - 1) + (M - p - 5) = M - 6.
  CHECK(env.joints[0].rest_samples + env.joints[0].moving_samples[0] + env.screened[0] ==
        static_cast<std::size_t>(M) - 6);
  check_against_detector(f.model, f.file, {&g}, 0.99);
}

TEST_CASE("envelope on the real UR10e Fourier logs: the detector's quantiles, nothing screened",
          "[fit][envelope][real]") {
  if (!test::shared_data_available() ||
      !std::filesystem::exists(test::shared_path("ur10e/ur10e.robot.yaml"))) {
    WARN("skipped: no real recordings at " << IDENT_SHARED_DATA);
    return;
  }
  const RobotModel model = RobotModel::load(test::shared_path("ur10e/ur10e.robot.yaml"));
  const ColumnMap map = load_column_map(test::shared_path("ur10e/ur10e.columns.yaml"));
  LogOptions lo;
  lo.n_joints = 6;
  lo.current_gain = model.current_gains();
  lo.columns = &map;
  std::vector<Log> logs;
  for (const char* name : {"ur-20_02_12-50sec_12harm.csv", "ur-20_02_19_14harm50sec.csv",
                           "ur-20_02_10-30sec_12harm.csv"})
    logs.push_back(read_log(test::shared_path(std::string("ur10e/identification/") + name), lo));
  FrictionFitOptions fo;
  fo.model = FrictionModelType::kOdd;
  const FrictionFile file = fit_friction(model, logs, fo).file;
  std::vector<const Log*> ptrs;
  for (const Log& l : logs) ptrs.push_back(&l);
  check_against_detector(model, file, ptrs, 0.999);
  // Collision-free logs: the screening leaves the plain quantiles as they are.
  const EnvelopeResult env = residual_envelope(model, file, ptrs);
  std::string line = "[real] envelope 3 Fourier logs, rest | moving (N·m):";
  for (int j = 0; j < 6; ++j) {
    INFO("joint " << j + 1);
    CHECK(env.screened[static_cast<std::size_t>(j)] == 0);
    const ResidualEnvelope& e = env.joints[static_cast<std::size_t>(j)];
    CHECK(e.speed.size() >= 1);
    char buf[96];
    std::snprintf(buf, sizeof buf, " j%d %.3g |", j + 1, e.rest);
    line += buf;
    for (Eigen::Index b = 0; b < e.moving.size(); ++b) {
      std::snprintf(buf, sizeof buf, " %.3g", e.moving[b]);
      line += buf;
    }
  }
  std::printf("%s\n", line.c_str());
}

TEST_CASE("envelope bins: geometric from the deadband, merged to a meaningful size",
          "[fit][envelope]") {
  const Fitted& f = ur10e();
  for (double q : {0.999, 0.99}) {
    EnvelopeOptions o;
    o.quantile = q;
    const EnvelopeResult env = residual_envelope(f.model, f.file, {&f.log}, o);
    const double min_samples = std::ceil(o.min_tail / (1.0 - q));
    std::string line = "[numbers] envelope q " + std::to_string(q) + ":";
    for (int j = 0; j < f.model.dof(); ++j) {
      INFO("q " << q << " joint " << j + 1);
      const ResidualEnvelope& e = env.joints[static_cast<std::size_t>(j)];
      const double eps = f.file.velocity_deadband[j];
      const double v_max = f.log.dq.row(j).cwiseAbs().maxCoeff();
      REQUIRE(e.speed.size() >= 1);
      CHECK(e.speed[e.speed.size() - 1] == v_max);
      std::size_t moving = 0;
      for (Eigen::Index b = 0; b < e.speed.size(); ++b) {
        CHECK(e.speed[b] > (b == 0 ? eps : e.speed[b - 1]));
        // Every bin holds min_tail / (1 - q) samples, unless the joint has fewer in all.
        if (e.speed.size() > 1)
          CHECK(static_cast<double>(e.moving_samples[static_cast<std::size_t>(b)]) >= min_samples);
        moving += e.moving_samples[static_cast<std::size_t>(b)];
        CHECK(e.moving[b] >= 0.0);
        CHECK(e.moving[b] <= env.max_moving[j]);
      }
      // Every counted sample is at rest or in a bin (the first sample is never counted).
      CHECK(moving + e.rest_samples + env.screened[static_cast<std::size_t>(j)] ==
            f.log.n_samples() - 1);
      char buf[64];
      std::snprintf(buf, sizeof buf, " j%d %zu bin(s)", j + 1,
                    static_cast<std::size_t>(e.speed.size()));
      line += buf;
    }
    std::printf("%s\n", line.c_str());
  }
}

TEST_CASE("envelope is robust: a contact in the fit log moves the max, not the bound",
          "[fit][envelope]") {
  const Fitted& f = ur10e();
  const int j = 1;  // shoulder lift
  const double eps = f.file.velocity_deadband[j];
  const EnvelopeResult clean = residual_envelope(f.model, f.file, {&f.log});
  EnvelopeOptions plain;
  plain.screen = false;
  const EnvelopeResult clean_plain = residual_envelope(f.model, f.file, {&f.log}, plain);
  for (const bool moving : {true, false}) {
    for (const double duration : {0.05, 0.3}) {
      // A 25 N push about 1 m from the shoulder while moving; at rest 80 N: the joint holds
      // -10 N·m there, and the detector sees only what goes beyond its static friction (14.6 N·m;
      // a 50 N, 50 ms push stays inside it).
      const double peak = moving ? 25.0 : 80.0;
      const double t0 = find_window(f.log, j, eps, moving, duration, f.file.observer_gain[j]);
      REQUIRE(std::isfinite(t0));
      const Log hit = with_pulse(f.log, j, t0, duration, peak);
      const EnvelopeResult env = residual_envelope(f.model, f.file, {&hit});
      const EnvelopeResult env_plain = residual_envelope(f.model, f.file, {&hit}, plain);
      const ResidualEnvelope& a = clean.joints[j];
      const ResidualEnvelope& b = env.joints[j];
      INFO((moving ? "moving" : "at rest") << ", pulse of " << duration << " s at t = " << t0);
      const double before = moving ? a.moving.maxCoeff() : a.rest;
      const double after = moving ? b.moving.maxCoeff() : b.rest;
      const double max_before = moving ? clean.max_moving[j] : clean.max_rest[j];
      const double max_after = moving ? env.max_moving[j] : env.max_rest[j];
      const double plain_after =
          moving ? env_plain.joints[j].moving.maxCoeff() : env_plain.joints[j].rest;
      const double plain_before =
          moving ? clean_plain.joints[j].moving.maxCoeff() : clean_plain.joints[j].rest;
      std::printf(
          "[numbers] envelope, contact %s %.2f s: bound %.3f -> %.3f N·m (unscreened %.3f -> "
          "%.3f), max %.3f -> %.3f, %zu samples screened\n",
          moving ? "moving" : "at rest", duration, before, after, plain_before, plain_after,
          max_before, max_after, env.screened[j]);
      // The contact sets the max (the half-sine filtered by the observer's K/(s+K), K = 25/s:
      // about 45 % of the peak for 50 ms, 90 % for 300 ms) ...
      CHECK(max_after > max_before + 5.0);
      // ... and the bound moves by less than 0.1 N·m (the screening leaves out the contact and
      // 3/K around it, ~0.3 s of ordinary samples: the quantile moves to a neighbouring rank).
      CHECK(std::abs(after - before) <= 0.1);
      CHECK(b.speed.size() == a.speed.size());
      CHECK(env.screened[j] > 0);
      // Without the screening a 300 ms contact alone is more than 1 - q of its class.
      if (duration >= 0.3) CHECK(plain_after > plain_before + 5.0);
    }
  }
}

TEST_CASE("friction.yaml envelope: round trip, absent in older files, strict reader",
          "[fit][yaml][envelope]") {
  const FrictionFile f = file_with_envelopes();
  const std::string text = format_friction_yaml(f);
  CHECK_THAT(text, Catch::Contains("    envelope:\n      quantile: 0.999\n      rest: "
                                   "0.30000000000000004\n      rest_samples: 1234\n      speed: "
                                   "[0.05, 0.2, 1.7]\n      moving: [1.5, 2.25, 4]\n      "
                                   "moving_samples: [5000, 6001, 7002]\n"));
  CHECK_THAT(text, Catch::Contains("      rest: null\n      rest_samples: 0\n      speed: []\n"));
  const FrictionFile g = parse_friction_yaml(text, "f.yaml");
  CHECK(format_friction_yaml(g) == text);
  REQUIRE(g.joints[0].envelope);
  const ResidualEnvelope& e = *g.joints[0].envelope;
  CHECK(e.rest == 0.1 + 0.2);
  CHECK(e.speed == f.joints[0].envelope->speed);
  CHECK(e.moving == f.joints[0].envelope->moving);
  CHECK(e.moving_samples == f.joints[0].envelope->moving_samples);
  REQUIRE(g.joints[1].envelope);
  CHECK(std::isnan(g.joints[1].envelope->rest));
  CHECK(g.joints[1].envelope->speed.size() == 0);

  // A file without the key reads as before (no envelope) and writes back without it.
  FrictionFile old = f;
  for (auto& j : old.joints) j.envelope.reset();
  const std::string old_text = format_friction_yaml(old);
  CHECK(old_text.find("envelope") == std::string::npos);
  const FrictionFile h = parse_friction_yaml(old_text, "f.yaml");
  CHECK_FALSE(h.joints[0].envelope);
  CHECK(format_friction_yaml(h) == old_text);

  auto edited = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const std::size_t at = t.find(from);
    REQUIRE(at != std::string::npos);
    return error_of(t.replace(at, from.size(), to));
  };
  CHECK_THAT(edited("moving: [1.5, 2.25, 4]", "moving: [1.5, 2.25]"),
             Catch::Contains("key 'joints[0].envelope.moving': expected a list of 3 numbers "
                             "(N·m, one per entry of speed), got 2"));
  CHECK_THAT(edited("speed: [0.05, 0.2, 1.7]", "speed: [0.05, 0.2, 0.2]"),
             Catch::Contains("key 'joints[0].envelope.speed[2]': must be larger than the entry "
                             "before"));
  CHECK_THAT(edited("moving: [1.5, 2.25, 4]", "moving: [1.5, -2.25, 4]"),
             Catch::Contains("key 'joints[0].envelope.moving[1]': must be finite and >= 0"));
  CHECK_THAT(edited("rest: 0.30000000000000004", "rest: -1"),
             Catch::Contains("key 'joints[0].envelope.rest': must be finite and >= 0"));
  CHECK_THAT(edited("moving_samples: [5000, 6001, 7002]", "moving_samples: [5000, 6001]"),
             Catch::Contains("key 'joints[0].envelope.moving_samples': expected a list of 3 "
                             "counts"));
  CHECK_THAT(edited("quantile: 0.999\n      rest: 0.3", "quantile: 1.5\n      rest: 0.3"),
             Catch::Contains("key 'joints[0].envelope.quantile': expected a number in (0, 1]"));
  CHECK_THAT(edited("rest_samples: 1234", "rest_sample: 1234"),
             Catch::Contains("key 'joints[0].envelope.rest_sample': unknown key (allowed: "
                             "quantile, rest, rest_samples, speed, moving, moving_samples)"));
  CHECK_THAT(edited("rest: null", "rest: 0.5"),
             Catch::Contains("key 'joints[1].envelope.rest': given, but rest_samples is 0"));
  CHECK_THAT(edited("speed: [0.05,", "speed: [0,"),
             Catch::Contains("key 'joints[0].envelope.speed[0]': must be > 0"));
}

TEST_CASE("envelope residual with the friction terms is the runtime detector's tau_ext",
          "[fit][envelope][terms]") {
  // The fit's model with a temperature, load and Stribeck term added by hand, the log warming
  // from 25 to 45 °C: the rest band (tau_s at the sample's temperature), the slip law and the
  // transmitted torque must be the detector's in every sample.
  const Fitted& f = ur10e();
  const int n = f.model.dof();
  FrictionFile file = f.file;
  file.terms = {true, true, true};
  for (JointFriction& jf : file.joints) {
    jf.params.reference_temperature = 30.0;
    FrictionSide& s = jf.params.positive;
    s.temperature = {-0.01 * s.coulomb, -0.012 * s.static_friction, {0.0, 0.0, 0.0}};
    s.stribeck_velocity = 0.03;
    s.stribeck_exponent = 2.0;
    s.load = 0.01;
    jf.params.negative = s;
  }
  Log log = f.log;
  log.has_temperature = true;
  log.temperature.resize(n, static_cast<Eigen::Index>(log.n_samples()));
  for (Eigen::Index k = 0; k < log.temperature.cols(); ++k)
    log.temperature.col(k).setConstant(25.0 + 20.0 * static_cast<double>(k) /
                                                  static_cast<double>(log.temperature.cols()));
  runtime::DetectorConfig cfg = runtime::detector_config(file);
  cfg.thresholds.rest = Eigen::VectorXd::Constant(n, 1e9);
  cfg.thresholds.moving = Eigen::VectorXd::Constant(n, 1e9);
  runtime::Detector det(f.model, runtime::friction_set(file), cfg);
  const runtime::ReplayResult r = runtime::replay(det, log, 0.2);
  REQUIRE(r.faults == 0);
  const Eigen::MatrixXd tau_ext = detector_residual(f.model, file, log);
  const Eigen::Index valid = tau_ext.cols() - 1;
  const double diff = (tau_ext.rightCols(valid) - r.tau_ext.rightCols(valid)).cwiseAbs().maxCoeff();
  std::printf("[numbers] envelope vs detector replay, with terms: max |difference| %.3g N·m\n",
              diff);
  CHECK(diff <= 1e-9);
}
