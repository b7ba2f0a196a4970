// Trust checks (fit/trust.hpp): each check on a law built to fail it and one built to pass; on
// the shipped simulated datasets' fits no flag fires; on the real UR10e (skipped without
// ../shared/data) the flags the issue found by hand fire: static below Coulomb with 1-3 events on
// the guide's one-log fit, a cubic law that blows up beyond the jointwise data, and R² that means
// nothing on the rest-only validation logs.

#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>

#include "../support/paths.hpp"
#include "ident/fit/friction_fit.hpp"
#include "ident/fit/trust.hpp"
#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"

using namespace ident;

namespace {

// One odd-model joint with eps = 0.01 rad/s and `events` breakaway events.
FrictionFile one_joint(double tc, double ts, double b1, double b2, double b3,
                       std::size_t events = 20) {
  FrictionFile f;
  f.model = FrictionModelType::kOdd;
  f.velocity_deadband = Eigen::VectorXd::Constant(1, 0.01);
  f.observer_gain = Eigen::VectorXd::Constant(1, 25.0);
  JointFriction j;
  j.name = "j1";
  j.params.positive = {tc, ts, {b1, b2, b3}};
  j.standard_error = JointFrictionParameters{};
  j.standard_error->positive = {0.05, 0.1, {0.0, 0.0, 0.0}};
  j.fit.breakaway_events = events;
  f.joints.push_back(j);
  return f;
}

std::vector<TrustCheck> checks(const JointTrust& t) {
  std::vector<TrustCheck> out;
  for (const TrustFlag& f : t.flags) out.push_back(f.check);
  return out;
}

const Eigen::VectorXd kSeen = Eigen::VectorXd::Constant(1, 1.0);   // data up to 1 rad/s
const Eigen::VectorXd kLimit = Eigen::VectorXd::Constant(1, 3.0);  // velocity limit 3 rad/s

}  // namespace

TEST_CASE("trust: each check fires on the law built to fail it, not on its neighbour",
          "[fit][trust]") {
  // A plausible law: tau_s > tau_c, 20 events, viscous rising in both directions.
  CHECK(assess_friction(one_joint(2.0, 2.5, 0.0, 0.1, 1.0), kSeen, kLimit)[0].trusted());

  SECTION("static below coulomb, beyond 2 sigma only") {
    // sigma of the difference: hypot(0.1, 0.05) = 0.112 N·m; 2 sigma = 0.224 N·m.
    const auto low = assess_friction(one_joint(2.0, 1.7, 0, 0.1, 1.0), kSeen, kLimit)[0];
    CHECK(checks(low) == std::vector<TrustCheck>{TrustCheck::kStaticBelowCoulomb});
    CHECK(low.flags[0].parameter == "static");
    CHECK(assess_friction(one_joint(2.0, 1.8, 0, 0.1, 1.0), kSeen, kLimit)[0].trusted());
  }
  SECTION("too few breakaway events: 10 needed") {
    const auto few = assess_friction(one_joint(2.0, 2.5, 0, 0.1, 1.0, 9), kSeen, kLimit)[0];
    CHECK(checks(few) == std::vector<TrustCheck>{TrustCheck::kFewBreakawayEvents});
    CHECK_THAT(few.flags[0].message, Catch::Matchers::Contains("9 breakaway events"));
    CHECK_THAT(few.flags[0].message, Catch::Matchers::Contains("10 needed"));
    CHECK(assess_friction(one_joint(2.0, 2.5, 0, 0.1, 1.0, 10), kSeen, kLimit)[0].trusted());
    // With too few events the static sigma is not known: static < coulomb is then strict.
    const auto both = assess_friction(one_joint(2.0, 1.9, 0, 0.1, 1.0, 3), kSeen, kLimit)[0];
    CHECK(checks(both) == std::vector<TrustCheck>{TrustCheck::kStaticBelowCoulomb,
                                                  TrustCheck::kFewBreakawayEvents});
  }
  SECTION("the paper model's even b2 term: each direction on its own") {
    // paper: tau = 2 sgn(dq) + b2 dq^2 + b3 dq with b2 = 1, b3 = 1: for dq < 0 the magnitude is
    // 2 - v^2 + v, which falls by 0.25 N·m from 0.5 to 1 rad/s; for dq > 0 it rises.
    FrictionFile f = one_joint(2.0, 2.5, 0.0, 1.0, 1.0);
    f.model = FrictionModelType::kPaper;
    const auto t = assess_friction(f, kSeen, {})[0];
    REQUIRE(checks(t) == std::vector<TrustCheck>{TrustCheck::kSlipNotMonotonic});
    CHECK_THAT(t.flags[0].message, Catch::Matchers::Contains("(dq < 0)"));
  }
  SECTION("slip law falling inside the data") {
    // tau = 2 + b2 v^2 + b3 v with b2 = -1, b3 = 1: slope 1 - 2 v < 0 above 0.5 rad/s; over
    // [0.5, 1] it falls by 0.25 N·m, 10 % of its largest value 2.25 (tolerance 2 %).
    const auto t = assess_friction(one_joint(2.0, 2.5, 0, -1.0, 1.0), kSeen, kLimit)[0];
    CHECK(checks(t) == std::vector<TrustCheck>{TrustCheck::kSlipNotMonotonic});  // odd: one law
    // A fall of 0.04 N·m (b2 = -0.4 over [0.5/0.4.., 1]) is 1.6 % of 2.5: within tolerance.
    // tau = 2 + 1 v - 0.55 v^2: peak at 0.909 (2.4545), at 1: 2.45, fall 0.0045 N·m.
    CHECK_FALSE(assess_friction(one_joint(2.0, 2.5, 0, -0.55, 1.0), kSeen, {})[0].has(
        TrustCheck::kSlipNotMonotonic));
  }
  SECTION("beyond the data: bends over, or blows up as dq^3") {
    // Rising to 1 rad/s, falling beyond: tau = 2 + v - 0.4 v^2 peaks at 1.25 rad/s.
    const auto bends = assess_friction(one_joint(2.0, 2.5, 0, -0.4, 1.0), kSeen, kLimit)[0];
    CHECK(checks(bends) == std::vector<TrustCheck>{TrustCheck::kBeyondData});
    CHECK_THAT(bends.flags[0].message, Catch::Matchers::Contains("bends over"));
    // Without a velocity limit nothing is looked at beyond the data.
    CHECK(assess_friction(one_joint(2.0, 2.5, 0, -0.4, 1.0), kSeen, {})[0].trusted());
    // b1 = 2: 2 + 0.5 v + 2 v^3 is 4.5 N·m at 1 rad/s with slope 6.5: 17.5 continued to 3 rad/s,
    // 57.5 on the law (3.3 x).
    const auto blows = assess_friction(one_joint(2.0, 2.5, 2.0, 0.0, 0.5), kSeen, kLimit)[0];
    CHECK(checks(blows) == std::vector<TrustCheck>{TrustCheck::kBeyondData});
    CHECK_THAT(blows.flags[0].message, Catch::Matchers::Contains("grows beyond the data"));
    // b1 = 0.1: 14.2 N·m against 13.6 continued: a curve, not an extrapolation artefact.
    CHECK(assess_friction(one_joint(2.0, 2.5, 0.1, 0.0, 4.0), kSeen, kLimit)[0].trusted());
  }
  SECTION("not identifiable parameters are not checked") {
    FrictionFile f = one_joint(NAN, NAN, NAN, NAN, NAN, 0);
    f.joints[0].params.positive.static_friction = NAN;
    CHECK(checks(assess_friction(f, kSeen, kLimit)[0]) ==
          std::vector<TrustCheck>{});  // events 0 with static NaN: identifiability says it
  }
}

TEST_CASE("trust: metrics without motion and logs faster than the fit", "[fit][trust]") {
  FrictionEvaluation ev;
  ev.joints.resize(2);
  ev.joints[0].moving.samples = 0;
  ev.joints[1].moving.samples = 20;
  const Eigen::VectorXd log_speed = (Eigen::VectorXd(2) << 0.5, 1.2).finished();
  const Eigen::VectorXd fit_speed = (Eigen::VectorXd(2) << 1.0, 1.0).finished();
  const auto t = assess_metrics(ev, log_speed, fit_speed);
  CHECK(checks(t[0]) == std::vector<TrustCheck>{TrustCheck::kNoMotion});
  CHECK_THAT(t[0].flags[0].message,
             Catch::Matchers::StartsWith("R² not meaningful: 0 moving samples"));
  CHECK(checks(t[1]) == std::vector<TrustCheck>{TrustCheck::kBeyondData});
  CHECK(assess_metrics(ev, log_speed, {})[1].trusted());
}

TEST_CASE("trust: no flag on the shipped simulated datasets' fits", "[fit][trust][datasets]") {
  for (const std::string robot : {"planar2", "ur10e", "panda"}) {
    const RobotModel model = RobotModel::load(test::source_path("models/" + robot + "/robot.yaml"));
    LogOptions lo;
    lo.n_joints = model.dof();
    lo.current_gain = model.current_gains();
    const Log log = read_log(test::source_path("datasets/" + robot + "_friction.csv"), lo);
    for (FrictionModelType type : {FrictionModelType::kOdd, FrictionModelType::kPaper}) {
      FrictionFitOptions o;
      o.model = type;
      const FrictionFitResult res = fit_friction(model, {log}, o);
      const Eigen::VectorXd seen = speeds_seen({&log});
      const auto trust = assess_friction(res.file, seen, velocity_limits(model));
      const auto metrics = assess_metrics(evaluate_friction(model, res.file, log), seen, seen);
      for (int j = 0; j < model.dof(); ++j) {
        INFO(robot << " " << to_string(type) << " joint " << j + 1 << " seen " << seen[j]);
        for (const TrustFlag& f : trust[static_cast<std::size_t>(j)].flags) INFO(f.message);
        CHECK(trust[static_cast<std::size_t>(j)].trusted());
        CHECK(metrics[static_cast<std::size_t>(j)].trusted());
      }
    }
  }
}

namespace {

bool have_ur10e() {
  return test::shared_data_available() &&
         std::filesystem::exists(test::shared_path("ur10e/ur10e.robot.yaml"));
}

struct Ur10e {
  RobotModel model = RobotModel::load(test::shared_path("ur10e/ur10e.robot.yaml"));
  ColumnMap map = load_column_map(test::shared_path("ur10e/ur10e.columns.yaml"));
  Log read(const std::string& rel) const {
    LogOptions lo;
    lo.n_joints = 6;
    lo.current_gain = model.current_gains();
    lo.columns = &map;
    lo.drop_invalid_rows = true;
    return read_log(test::shared_path("ur10e/" + rel), lo);
  }
};

}  // namespace

TEST_CASE("trust: the real UR10e fits the guide shows as 'identifiable yes' are flagged",
          "[fit][trust][real]") {
  if (!have_ur10e()) {
    WARN("skipped: no real recordings at " << IDENT_SHARED_DATA);
    return;
  }
  const Ur10e u;
  SECTION("docs/guide.md's one-log fit: static below coulomb, 1-3 events, on every joint") {
    const Log log = u.read("identification/ur-20_02_12-50sec_12harm.csv");
    FrictionFitOptions o;
    o.model = FrictionModelType::kOdd;
    const FrictionFitResult res = fit_friction(u.model, {log}, o);
    const auto trust = assess_friction(res.file, speeds_seen({&log}), velocity_limits(u.model));
    for (int j = 0; j < 6; ++j) {
      INFO("joint " << j + 1);
      const auto& t = trust[static_cast<std::size_t>(j)];
      for (const TrustFlag& f : t.flags)
        std::printf("[trust] guide fit j%d: %s\n", j + 1, f.message.c_str());
      CHECK(res.file.joints[static_cast<std::size_t>(j)].fit.identifiable);  // rank sense: yes
      CHECK(t.has(TrustCheck::kStaticBelowCoulomb));
      CHECK(t.has(TrustCheck::kFewBreakawayEvents));
    }
  }
  SECTION("the jointwise logs together: wrist 2's cubic law blows up beyond its data") {
    std::vector<Log> logs;
    for (int k = 1; k <= 6; ++k)
      logs.push_back(u.read("jointwise/ur-20_01_22-joint_" + std::to_string(k) + ".csv"));
    FrictionFitOptions o;
    o.model = FrictionModelType::kOdd;
    const FrictionFitResult res = fit_friction(u.model, logs, o);
    std::vector<const Log*> ptrs;
    for (const Log& l : logs) ptrs.push_back(&l);
    const auto trust = assess_friction(res.file, speeds_seen(ptrs), velocity_limits(u.model));
    for (int j = 0; j < 6; ++j) {
      for (const TrustFlag& f : trust[static_cast<std::size_t>(j)].flags)
        std::printf("[trust] jointwise j%d: %s\n", j + 1, f.message.c_str());
    }
    const FrictionSide& w2 = res.file.joints[4].params.positive;
    CHECK(w2.viscous[0] == Approx(23.3).margin(0.5));  // the b1 = 23.3, b2 = -20.6
    CHECK(w2.viscous[1] == Approx(-20.6).margin(0.5));
    CHECK(trust[4].has(TrustCheck::kBeyondData));
    CHECK(trust[4].has(TrustCheck::kFewBreakawayEvents));
  }
  SECTION("rest-only validation logs: R² not meaningful; the point-to-point log: meaningful") {
    const Log fit_log = u.read("identification/ur-20_02_12-50sec_12harm.csv");
    const FrictionFitResult res = fit_friction(u.model, {fit_log}, FrictionFitOptions{});
    const Eigen::VectorXd fit_speed = speeds_seen({&fit_log});
    for (const char* name : {"p1", "p3", "p6", "p10"}) {
      const Log log = u.read(std::string("validation/ur-20_01_17-") + name + ".csv");
      const FrictionEvaluation ev = evaluate_friction(u.model, res.file, log);
      const auto t = assess_metrics(ev, speeds_seen({&log}), fit_speed);
      for (int j = 0; j < 6; ++j) {
        INFO(name << " joint " << j + 1 << ": moving samples "
                  << ev.joints[static_cast<std::size_t>(j)].moving.samples << ", r2 "
                  << ev.joints[static_cast<std::size_t>(j)].all.r2);
        CHECK(t[static_cast<std::size_t>(j)].has(TrustCheck::kNoMotion));
      }
    }
    const Log ptp = u.read("validation/ur-20_01_17-ptp_10_points.csv");
    const auto t =
        assess_metrics(evaluate_friction(u.model, res.file, ptp), speeds_seen({&ptp}), fit_speed);
    for (int j = 0; j < 6; ++j)
      CHECK_FALSE(t[static_cast<std::size_t>(j)].has(TrustCheck::kNoMotion));
  }
}
