// fit_friction on synthetic data generated through the real dynamics (sim.hpp):
// exact recovery with the filtered regressor (and the plain regressor's lag bias), static friction
// from breakaway events in a stick-slip simulation (and the LS mean-holding-torque trap),
// identifiability reporting, robust fits against spikes, excluded segments, several logs.
// The numbers are printed ("[numbers] ...") for docs/identification.md.

#include <catch2/catch.hpp>

#include <cstdio>
#include <random>

#include "../support/paths.hpp"
#include "ident/fit/evaluate.hpp"
#include "ident/fit/friction_fit.hpp"
#include "sim.hpp"

using namespace ident;
using Eigen::VectorXd;

namespace {

RobotModel planar2() { return RobotModel::load(test::source_path("models/planar2/robot.yaml")); }

JointFrictionParameters params(double tc, double ts, double b1, double b2, double b3) {
  JointFrictionParameters p;
  p.positive = {tc, ts, {b1, b2, b3}};
  p.negative = p.positive;
  return p;
}

/// Largest relative error of the slip parameters (coulomb, b1..b3) of `side` vs truth, relative
/// to max(|truth|, floor).
double slip_error(const FrictionSide& got, const FrictionSide& truth, double floor = 0.1) {
  double e = std::abs(got.coulomb - truth.coulomb) / std::max(std::abs(truth.coulomb), floor);
  for (std::size_t i = 0; i < 3; ++i)
    e = std::max(e, std::abs(got.viscous[i] - truth.viscous[i]) /
                        std::max(std::abs(truth.viscous[i]), floor));
  return e;
}

FrictionFitOptions options(FrictionModelType type, RegressorKind reg, double eps = 1e-9) {
  FrictionFitOptions o;
  o.model = type;
  o.regressor = reg;
  o.deadband = VectorXd::Constant(1, eps);
  o.observer.gain = VectorXd::Constant(1, 25.0);
  return o;
}

}  // namespace

TEST_CASE(
    "filtered regressor recovers the friction exactly from noise-free data, plain is lag-biased",
    "[fit][recovery]") {
  const RobotModel model = planar2();
  const test::SineMotion motion = test::random_motion(2, 21);
  for (FrictionModelType type :
       {FrictionModelType::kPaper, FrictionModelType::kOdd, FrictionModelType::kAsymmetric}) {
    for (bool offset : {false, true}) {
      test::TrueFriction truth;
      truth.type = type;
      truth.offset = offset;
      truth.joints = {params(2.0, 0.0, -0.4, 0.3, 1.5), params(0.8, 0.0, 0.2, -0.1, 0.6)};
      if (type == FrictionModelType::kAsymmetric) {
        truth.joints[0].negative = {1.6, 0.0, {-0.3, 0.5, 1.2}};
        truth.joints[1].negative = {1.1, 0.0, {0.1, 0.2, 0.9}};
      }
      if (offset) {
        truth.joints[0].offset = 0.7;
        truth.joints[1].offset = -0.3;
      }
      // 1 kHz with +-30 % jitter in the sample steps: irregular sampling throughout.
      const Log log = test::inverse_dynamics_log(model, motion, truth, 30.0, 1e-3, 0.3, 4);
      for (RegressorKind reg : {RegressorKind::kFiltered, RegressorKind::kPlain}) {
        FrictionFitOptions o = options(type, reg);
        o.offset = offset;
        const FrictionFitResult res = fit_friction(model, {log}, o);
        double worst = 0.0, worst_offset = 0.0;
        for (int j = 0; j < 2; ++j) {
          const JointFriction& jf = res.file.joints[static_cast<std::size_t>(j)];
          worst = std::max(worst, slip_error(jf.params.positive,
                                             truth.joints[static_cast<std::size_t>(j)].positive));
          if (type == FrictionModelType::kAsymmetric) {
            worst = std::max(worst, slip_error(jf.params.negative,
                                               truth.joints[static_cast<std::size_t>(j)].negative));
          }
          if (offset)
            worst_offset = std::max(
                worst_offset,
                std::abs(jf.params.offset - truth.joints[static_cast<std::size_t>(j)].offset));
          if (std::isnan(worst) || std::isnan(worst_offset))
            worst = worst_offset = 1.0;  // a NaN must not pass
          // No breakaway events in a motion that never rests: static is reported, not fitted.
          CHECK(std::isnan(jf.params.positive.static_friction));
          CHECK_FALSE(jf.fit.identifiable);
          CHECK(jf.not_identifiable.count(type == FrictionModelType::kAsymmetric ? "positive.static"
                                                                                 : "static") == 1);
        }
        std::printf(
            "[numbers] recovery model %-10s offset %d regressor %-8s: max relative error %.2e, "
            "offset error %.2e N·m, "
            "r2 %.10f\n",
            to_string(type), offset ? 1 : 0, to_string(reg), worst, worst_offset,
            res.file.joints[0].fit.r2);
        INFO("model " << to_string(type) << " offset " << offset << " regressor "
                      << to_string(reg));
        if (type == FrictionModelType::kAsymmetric && offset) {
          // offset = coulomb+ [dq > 0] + coulomb- [dq < 0] on pure slip data: one column is
          // dependent, reported as not identifiable; the fit itself is still exact.
          for (const JointFriction& jf : res.file.joints) {
            int dependent = 0;
            for (const auto& [name, why] : jf.not_identifiable)
              dependent += why.find("linearly dependent") != std::string::npos ? 1 : 0;
            CHECK(dependent == 1);
          }
          CHECK(res.file.joints[0].fit.rank ==
                8);  // 11 - 2 static (no support at rest) - 1 dependent
          if (reg == RegressorKind::kFiltered) CHECK(res.file.joints[0].fit.r2 > 1.0 - 1e-8);
        } else if (reg == RegressorKind::kFiltered) {
          CHECK(worst < 1e-3);
          CHECK(worst_offset < 1e-4);
          CHECK(res.file.joints[0].fit.r2 > 1.0 - 1e-8);
        } else {
          CHECK(worst > 1e-3);  // the lag of r vs W(k): a visible bias
        }
      }
    }
  }
}

TEST_CASE("6-DoF recovery on the UR10e model through its real dynamics", "[fit][recovery]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  const test::SineMotion motion = test::random_motion(6, 8);
  test::TrueFriction truth;
  truth.type = FrictionModelType::kOdd;
  for (int j = 0; j < 6; ++j)
    truth.joints.push_back(params(8.0 - j, 0.0, -1.0, 0.5 + 0.1 * j, 10.0 - j));
  double err[2] = {0.0, 0.0};
  const double steps[2] = {2e-3, 1e-3};
  for (int i = 0; i < 2; ++i) {
    const Log log = test::inverse_dynamics_log(model, motion, truth, 10.0, steps[i], 0.2, 3);
    const FrictionFitResult res =
        fit_friction(model, {log}, options(FrictionModelType::kOdd, RegressorKind::kFiltered));
    for (int j = 0; j < 6; ++j) {
      err[i] =
          std::max(err[i], slip_error(res.file.joints[static_cast<std::size_t>(j)].params.positive,
                                      truth.joints[static_cast<std::size_t>(j)].positive));
    }
  }
  std::printf(
      "[numbers] ur10e 6-DoF recovery (odd, filtered): max relative error %.2e at 500 Hz, %.2e at "
      "1 kHz\n",
      err[0], err[1]);
  CHECK(err[1] < 2e-3);
  CHECK(err[0] / err[1] > 3.0);  // the residual error is the O(h^2) discretisation, nothing else
}

TEST_CASE(
    "static friction from breakaway events in a stick-slip simulation, LS gives the mean holding "
    "torque",
    "[fit][static]") {
  const RobotModel model = planar2();
  test::TrueFriction truth;
  truth.type = FrictionModelType::kOdd;
  truth.joints = {params(2.0, 3.0, -0.2, 0.3, 1.5), params(0.8, 1.3, 0.1, 0.05, 0.6)};
  std::vector<test::Move> moves;
  // Each joint: 4 rest-to-rest moves, alternating direction, 1.2 s rests in between.
  for (int i = 0; i < 4; ++i) {
    moves.push_back({0, 0.6 + 2.4 * i, 1.2, i % 2 == 0 ? 0.8 : -0.8});
    moves.push_back({1, 1.5 + 2.4 * i, 1.0, i % 2 == 0 ? -0.6 : 0.6});
  }
  test::PdOptions po;
  po.T = 11.0;
  po.kp = {600.0, 150.0};
  po.kd = {60.0, 12.0};
  for (bool dq_des : {false, true}) {
    po.log_dq_des = dq_des;
    const Log log =
        test::simulate_pd(model, moves, (VectorXd(2) << 0.3, -0.4).finished(), truth, po);
    for (RestSamples rest : {RestSamples::kMeasured, RestSamples::kModel}) {
      FrictionFitOptions o = options(FrictionModelType::kOdd, RegressorKind::kFiltered);
      o.deadband = VectorXd();  // estimated: noise-free rests give the floor
      o.rest = rest;
      // The simulated dq is exact: the observer uses it. From positions (the default, made for
      // real logs whose velocity lags) the sharp rest-to-rest moves put 0.08-0.10 into slip_err.
      o.observer_velocity = ObserverVelocity::kLogged;
      const FrictionFitResult res = fit_friction(model, {log}, o);
      for (int j = 0; j < 2; ++j) {
        const JointFriction& jf = res.file.joints[static_cast<std::size_t>(j)];
        const JointFitDetail& d = res.joints[static_cast<std::size_t>(j)];
        const FrictionSide& tr = truth.joints[static_cast<std::size_t>(j)].positive;
        double peak_obs = 0.0;
        for (const BreakawayEvent& ev : d.events)
          peak_obs += ev.peak_observer / static_cast<double>(d.events.size());
        const double slip_err = slip_error(jf.params.positive, tr);
        std::printf(
            "[numbers] stick-slip joint %d (dq_des %d, rest %s): %zu events, static %.4f (true "
            "%.2f, stderr %.4f), "
            "observer peak %.3f, mean holding torque at breakaway %.3f, coulomb %.4f (true %.2f), "
            "slip error %.3f, r2 %.5f\n",
            j + 1, dq_des ? 1 : 0, rest == RestSamples::kMeasured ? "measured" : "model",
            d.events.size(), jf.params.positive.static_friction, tr.static_friction,
            jf.standard_error->positive.static_friction, peak_obs, d.static_ls[0],
            jf.params.positive.coulomb, tr.coulomb, slip_err, jf.fit.r2);
        INFO("joint " << j + 1 << " dq_des " << dq_des << " rest "
                      << (rest == RestSamples::kMeasured ? "measured" : "model"));
        // Every planned move starts with a breakaway; joint 2 also breaks away when joint 1's
        // moves push it beyond tau_s (coupling): at least 4 events, all real.
        CHECK(d.events.size() >= 4);
        CHECK(jf.fit.breakaway_events == d.events.size());  // all resolved at 1 kHz
        CHECK(jf.params.positive.static_friction == Approx(tr.static_friction).epsilon(0.03));
        CHECK(peak_obs < 0.95 * tr.static_friction);  // the lagging observer under-reads the peak
        CHECK(d.static_ls[0] < 0.9 * tr.static_friction);  // the mean holding torque is not tau_s
        if (rest == RestSamples::kMeasured) {
          CHECK(jf.params.positive.coulomb == Approx(tr.coulomb).epsilon(0.02));
          CHECK(slip_err < 0.05);
        } else {
          CHECK(slip_err > 0.1);  // the paper's stick column averages holding torques into tau_c
        }
      }
    }
  }
}

TEST_CASE("identifiability: a joint that never moved, one direction only, no breakaway events",
          "[fit][identifiability]") {
  const RobotModel model = planar2();
  // Joint 1 stands still; joint 2 always moves with dq > 0 (0.6 +- 0.4 rad/s).
  test::SineMotion motion;
  motion.q0 = {0.2, 0.0};
  motion.a = {{}, {0.4 / 1.3}};
  motion.w = {{}, {1.3}};
  motion.phi = {{}, {0.0}};
  test::TrueFriction truth;
  truth.type = FrictionModelType::kOdd;
  truth.joints = {params(2.0, 0.0, 0.0, 0.0, 1.0), params(0.8, 0.0, 0.1, 0.2, 0.6)};
  // Plus the constant drift 0.6 rad/s on joint 2 (q2 = 0.6 t + ...); friction on joint 2 only.
  std::mt19937 rng(1);
  const Log log = test::inverse_dynamics_log(
      model, test::jittered_times(20.0, 1e-3, 0.0, rng),
      [&motion](double t, VectorXd& q, VectorXd& dq, VectorXd& ddq) {
        motion.eval(t, q, dq, ddq);
        q[1] += 0.6 * t;
        dq[1] += 0.6;
      },
      [&truth](double, const VectorXd&, const VectorXd& dq, VectorXd& tau) {
        tau[1] += truth.slip(1, dq[1]);
      });
  REQUIRE(log.dq.row(1).minCoeff() > 0.1);
  FrictionFitOptions o = options(FrictionModelType::kAsymmetric, RegressorKind::kFiltered, 1e-3);
  FrictionFitResult res = fit_friction(model, {log}, o);
  const JointFriction& j1 = res.file.joints[0];
  const JointFriction& j2 = res.file.joints[1];
  CHECK_FALSE(j1.fit.identifiable);
  CHECK(std::isnan(j1.params.positive.coulomb));
  CHECK(std::isnan(j1.params.negative.viscous[2]));
  REQUIRE(j1.not_identifiable.count("positive.coulomb") == 1);
  CHECK_THAT(j1.not_identifiable.at("positive.coulomb"), Catch::Contains("never moved"));
  CHECK_FALSE(j2.fit.identifiable);
  CHECK_THAT(j2.not_identifiable.at("negative.coulomb"), Catch::Contains("no motion with dq < 0"));
  CHECK_THAT(j2.not_identifiable.at("positive.static"), Catch::Contains("no breakaway events"));
  CHECK(std::isnan(j2.params.negative.coulomb));
  // The side that moved is identified exactly.
  CHECK(slip_error(j2.params.positive, truth.joints[1].positive) < 1e-4);
  res.file.robot = "planar2/robot.yaml";
  const std::string yaml = format_friction_yaml(res.file);
  CHECK_THAT(yaml, Catch::Contains(
                       "negative: {coulomb: null, static: null, viscous: [null, null, null]}"));
  CHECK_THAT(yaml, Catch::Contains("identifiable: false"));
  CHECK(format_friction_yaml(parse_friction_yaml(yaml, "x.yaml")) == yaml);

  // A symmetric model from one direction: not identifiable, with the hint.
  o.model = FrictionModelType::kOdd;
  res = fit_friction(model, {log}, o);
  CHECK(std::isnan(res.file.joints[1].params.positive.coulomb));
  CHECK_THAT(res.file.joints[1].not_identifiable.at("coulomb"),
             Catch::Contains("one direction only"));
  CHECK_THAT(res.file.joints[1].not_identifiable.at("b3"), Catch::Contains("asymmetric"));
}

TEST_CASE("robust fits: Huber and Cauchy resist spikes on 2 % of the samples, LS does not",
          "[fit][robust]") {
  const RobotModel model = planar2();
  const test::SineMotion motion = test::random_motion(2, 33);
  test::TrueFriction truth;
  truth.type = FrictionModelType::kOdd;
  truth.joints = {params(2.0, 0.0, -0.4, 0.3, 1.5), params(0.8, 0.0, 0.2, -0.1, 0.6)};
  Log log = test::inverse_dynamics_log(model, motion, truth, 30.0, 1e-3);
  std::mt19937 rng(17);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::size_t spikes = 0;
  for (Eigen::Index k = 0; k < log.tau.cols(); ++k) {
    for (int j = 0; j < 2; ++j) {
      log.tau(j, k) += noise(rng);
      // Current spikes: 2 % of the samples, 10-30 N·m, pushing along the motion (a one-sided
      // error that biases LS; symmetric spikes would only add variance).
      if (uni(rng) < 0.02) {
        log.tau(j, k) += (10.0 + 20.0 * uni(rng)) * sign_of(log.dq(j, k));
        ++spikes;
      }
    }
  }
  double err[3] = {0, 0, 0};
  const FitMethod methods[3] = {FitMethod::kLeastSquares, FitMethod::kHuber, FitMethod::kCauchy};
  for (int mi = 0; mi < 3; ++mi) {
    FrictionFitOptions o = options(FrictionModelType::kOdd, RegressorKind::kFiltered);
    o.method = methods[mi];
    o.despike = false;  // the loss alone is under test: despiking would remove these spikes first
    // Short filter memory (K dt = 1, fine with the exact step): a spike stays within ~3 samples of
    // r. With K = 25 (40 ms) every spike would smear over 100+ samples and no loss could isolate
    // it.
    o.observer.gain = VectorXd::Constant(1, 1000.0);
    const FrictionFitResult res = fit_friction(model, {log}, o);
    for (int j = 0; j < 2; ++j) {
      const JointFriction& jf = res.file.joints[static_cast<std::size_t>(j)];
      err[mi] =
          std::max(err[mi], std::abs(jf.params.positive.coulomb -
                                     truth.joints[static_cast<std::size_t>(j)].positive.coulomb));
      if (mi > 0) CHECK(res.joints[static_cast<std::size_t>(j)].robust_used);
      CHECK(jf.fit.method == methods[mi]);
    }
    std::printf("[numbers] spikes on %.2f %% of the samples: %s max |coulomb error| %.4f N·m\n",
                100.0 * static_cast<double>(spikes) / (2.0 * static_cast<double>(log.tau.cols())),
                to_string(methods[mi]), err[mi]);
  }
  CHECK(err[0] > 0.2);  // LS: the spikes' mean goes into tau_c
  CHECK(err[1] < 0.3 * err[0]);
  CHECK(err[2] < 0.2 * err[0]);
}

TEST_CASE("excluded segments remove a contact from the fit, several logs fit as one",
          "[fit][exclude]") {
  const RobotModel model = planar2();
  test::TrueFriction truth;
  truth.type = FrictionModelType::kOdd;
  truth.joints = {params(2.0, 0.0, -0.4, 0.3, 1.5), params(0.8, 0.0, 0.2, -0.1, 0.6)};
  Log a = test::inverse_dynamics_log(model, test::random_motion(2, 5), truth, 20.0, 1e-3);
  const Log b = test::inverse_dynamics_log(model, test::random_motion(2, 6), truth, 20.0, 1e-3);
  a.path = "a.csv";
  // A 1 s contact of 8 N·m on joint 1 at t = 10 s of log a.
  for (std::size_t k = 0; k < a.t.size(); ++k) {
    if (a.t[k] >= 10.0 && a.t[k] <= 11.0) a.tau(0, static_cast<Eigen::Index>(k)) += 8.0;
  }
  FrictionFitOptions o = options(FrictionModelType::kOdd, RegressorKind::kFiltered);
  const double with_contact = slip_error(
      fit_friction(model, {a, b}, o).file.joints[0].params.positive, truth.joints[0].positive);
  o.exclude = {parse_time_segment("1:9.99:11.3")};  // log 1, through the filter's decay (8 / K)
  const FrictionFitResult res = fit_friction(model, {a, b}, o);
  const double without = slip_error(res.file.joints[0].params.positive, truth.joints[0].positive);
  std::printf("[numbers] contact in the log: error %.3g; excluded: %.3g\n", with_contact, without);
  CHECK(with_contact > 0.02);
  CHECK(without < 1e-3);
  CHECK(res.file.logs == std::vector<std::string>{"a.csv", "log 2 (in memory)"});
  CHECK(res.file.joints[0].fit.samples < a.n_samples() + b.n_samples());
  // --auto-exclude finds the same contact: one segment, on joint 1 only, around 10-11 s of log 1.
  o.exclude.clear();
  o.auto_exclude = true;
  const FrictionFitResult autox = fit_friction(model, {a, b}, o);
  const double auto_err =
      slip_error(autox.file.joints[0].params.positive, truth.joints[0].positive);
  std::printf(
      "[numbers] contact in the log, --auto-exclude: error %.3g, %zu segment(s), first %.3f-%.3f "
      "s\n",
      auto_err, autox.joints[0].auto_excluded.size(),
      autox.joints[0].auto_excluded.empty() ? 0.0 : autox.joints[0].auto_excluded[0].t0,
      autox.joints[0].auto_excluded.empty() ? 0.0 : autox.joints[0].auto_excluded[0].t1);
  CHECK(auto_err < 1e-3);
  REQUIRE(autox.joints[0].auto_excluded.size() == 1);
  CHECK(autox.joints[0].auto_excluded[0].log == 0);
  CHECK(autox.joints[0].auto_excluded[0].t0 == Approx(10.0).margin(0.2));
  CHECK(autox.joints[0].auto_excluded[0].t1 > 11.1);
  CHECK(autox.joints[0].auto_excluded[0].t1 < 11.8);
  CHECK(autox.joints[1].auto_excluded.empty());
  o.auto_exclude = false;
  CHECK_THROWS_WITH(parse_time_segment("5:3"), Catch::Contains("t1 must be greater than t0"));
  CHECK_THROWS_WITH(parse_time_segment("a:b"), Catch::Contains("not a number"));
  CHECK_THROWS_WITH(parse_time_segment("0:1:2"), Catch::Contains("log number"));
  o.exclude = {parse_time_segment("3:1:2")};
  CHECK_THROWS_WITH(fit_friction(model, {a, b}, o), Catch::Contains("only 2 logs"));
}

TEST_CASE("evaluate_friction: the fitted model predicts its own data, metrics as documented",
          "[fit][evaluate]") {
  const RobotModel model = planar2();
  test::TrueFriction truth;
  truth.type = FrictionModelType::kPaper;
  truth.joints = {params(2.0, 0.0, -0.4, 0.3, 1.5), params(0.8, 0.0, 0.2, -0.1, 0.6)};
  const Log fit_log =
      test::inverse_dynamics_log(model, test::random_motion(2, 41), truth, 20.0, 1e-3);
  const Log val_log =
      test::inverse_dynamics_log(model, test::random_motion(2, 42), truth, 10.0, 2e-3, 0.2);
  const FrictionFitResult res =
      fit_friction(model, {fit_log}, options(FrictionModelType::kPaper, RegressorKind::kFiltered));
  const FrictionEvaluation ev = evaluate_friction(model, res.file, val_log);
  for (int j = 0; j < 2; ++j) {
    const ResidualMetrics& m = ev.joints[static_cast<std::size_t>(j)].all;
    CHECK(ev.joints[static_cast<std::size_t>(j)].moving.samples == m.samples);  // never at rest
    CHECK(m.r2 > 1.0 - 1e-8);
    CHECK(m.nrmse < 1e-4);
    CHECK(m.max_error < 1e-3);
    CHECK(m.samples > 4000);
  }
  // A model with zero friction explains nothing: nrmse = 1 (no mean).
  FrictionFile zero = res.file;
  for (auto& j : zero.joints) j.params = params(0, 0, 0, 0, 0);
  const FrictionEvaluation ez = evaluate_friction(model, zero, val_log);
  CHECK(ez.joints[0].all.nrmse == Approx(1.0));
}

TEST_CASE(
    "smoothed_velocity: three-point derivative over +-w samples, exact for a parabola on any grid, "
    "averages the encoder step",
    "[fit][velocity]") {
  // Irregular grid, q = 0.3 + 1.7 t - 2.5 t^2: every interior sample exact.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.6, 1.4);
  std::vector<double> t = {0.0};
  while (t.size() < 400) t.push_back(t.back() + 1e-3 * u(rng));
  Eigen::MatrixXd q(1, static_cast<Eigen::Index>(t.size()));
  for (std::size_t k = 0; k < t.size(); ++k)
    q(0, static_cast<Eigen::Index>(k)) = 0.3 + 1.7 * t[k] - 2.5 * t[k] * t[k];
  for (double window : {0.001, 0.005, 0.02}) {
    const Eigen::MatrixXd v = smoothed_velocity(t, q, window);
    const std::size_t w = 20;  // more than any window's half-width here
    double worst = 0.0;
    for (std::size_t k = w; k + w < t.size(); ++k)
      worst = std::max(worst, std::abs(v(0, static_cast<Eigen::Index>(k)) - (1.7 - 5.0 * t[k])));
    INFO("window " << window);
    CHECK(worst < 1e-9);
  }
  // Uniform 1 kHz grid, a ramp v = 0.3 rad/s read by a 2^20 encoder: the error of a difference
  // over 2w steps is at most one encoder step / (2 w h); window 5 ms gives w = 2.
  const double h = 1e-3, enc = 2.0 * M_PI / 1048576.0, v0 = 0.3;
  std::vector<double> tu(2000);
  Eigen::MatrixXd qu(1, 2000);
  for (int k = 0; k < 2000; ++k) {
    tu[static_cast<std::size_t>(k)] = k * h;
    qu(0, k) = enc * std::round(v0 * k * h / enc);
  }
  const Eigen::MatrixXd v1 = smoothed_velocity(tu, qu, 0.002),
                        v2 = smoothed_velocity(tu, qu, 0.005);
  double e1 = 0.0, e2 = 0.0;
  for (int k = 5; k < 1995; ++k) {
    e1 = std::max(e1, std::abs(v1(0, k) - v0));
    e2 = std::max(e2, std::abs(v2(0, k) - v0));
  }
  INFO("w = 1: " << e1 << " rad/s, w = 2: " << e2 << " rad/s, encoder step " << enc);
  CHECK(e1 <= enc / (2 * h) * (1 + 1e-9));
  CHECK(e2 <= enc / (4 * h) * (1 + 1e-9));
  CHECK(e2 < 0.75 * e1);
}

TEST_CASE(
    "despike: single-sample spikes replaced by the neighbourhood's median, steps, ramps and noise "
    "kept",
    "[fit][despike]") {
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0.0, 0.05);
  const Eigen::Index N = 4000;
  Eigen::MatrixXd clean(2, N);
  for (Eigen::Index k = 0; k < N; ++k) {
    const double t = 1e-3 * static_cast<double>(k);
    clean(0, k) = 10.0 * std::sin(2.0 * M_PI * 0.7 * t) + (k >= 1500 ? 8.0 : 0.0) +
                  noise(rng);                                          // sine + a step + noise
    clean(1, k) = 0.002 * std::floor(static_cast<double>(k) / 250.0);  // flat, quantized stairs
  }
  std::size_t replaced = 1;
  const Eigen::MatrixXd same = despike(clean, 8.0, &replaced);
  CHECK(replaced == 0);  // no false spike on the noise, the step or the stairs
  CHECK((same - clean).cwiseAbs().maxCoeff() == 0.0);
  Eigen::MatrixXd dirty = clean;
  std::vector<Eigen::Index> at;
  for (Eigen::Index k = 37; k < N; k += 173) {
    dirty(0, k) += (k % 2 ? 1.0 : -1.0) * 30.0;
    at.push_back(k);
  }
  dirty(1, 1000) += 1.0;
  const Eigen::MatrixXd fixed = despike(dirty, 8.0, &replaced);
  CHECK(replaced == at.size() + 1);
  double worst = 0.0;
  for (Eigen::Index k : at) worst = std::max(worst, std::abs(fixed(0, k) - clean(0, k)));
  CHECK(worst < 0.5);  // the median of the neighbours: within a few noise sigma of the truth
  CHECK(fixed(1, 1000) == clean(1, 1000));
}
