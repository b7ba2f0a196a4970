// Payload identification on MuJoCo simulations (ident::sim::simulate, docs/simulator.md), as a
// user would do it: friction identified first (ident::fit_friction, model odd) on a payload-free
// friction run of the same robot, then the payload from a payload run (~10 poses reached by slow
// moves, 2 s rests) of the same robot (same friction truth) with the payload on the flange.
// Default sensors (2^20-count encoder, 200 Hz velocity filter, 0.2 % current noise, 1 mA
// resolution, 5 % controller model error); 500 Hz control and log (UR's RTDE rate) to keep each
// case at a few seconds. Seeds other than the shipped datasets'.
//
// Claims (docs/payload.md §6): mass within 2 %, centre of mass within 5 mm, both methods, on the
// UR10e-class arm and the Panda, 0.5-6 kg, CoM offsets up to 0.15 m. Lines starting "[payload-sim]"
// are the numbers the docs quote, including the sensitivity to friction error and pose count.

#include <catch2/catch.hpp>

#include <cstdio>
#include <map>

#include "../support/paths.hpp"
#include "ident/fit/friction_fit.hpp"
#include "ident/payload/payload_fit.hpp"
#include "ident/sim/simulator.hpp"

using namespace ident;

namespace {

struct FrictionRun {
  std::vector<sim::JointFriction> truth;
  FrictionFile file;
};

sim::SimOptions base_options(const std::string& robot, std::uint64_t seed) {
  sim::SimOptions o;
  o.rate = 500.0;
  o.seed = seed;
  o.sensors.log_current =
      robot != "panda";  // the Panda's robot.yaml has no drive gains: joint torques
  return o;
}

RobotModel load(const std::string& robot) {
  return RobotModel::load(test::source_path("models/" + robot + "/robot.yaml"));
}

/// The payload-free friction run and its fit, once per robot and process.
const FrictionRun& friction_run(const std::string& robot) {
  static std::map<std::string, FrictionRun> cache;
  auto it = cache.find(robot);
  if (it != cache.end()) return it->second;
  const RobotModel model = load(robot);
  sim::SimOptions o = base_options(robot, robot == "panda" ? 201 : 101);
  o.excitation = sim::Excitation::kFriction;
  o.duration = 40.0;
  const sim::SimResult res = sim::simulate(model, o);
  FrictionFitOptions fo;
  fo.model = FrictionModelType::kOdd;
  FrictionRun run;
  run.truth = res.friction;
  run.file = fit_friction(model, {res.log}, fo).file;
  return cache.emplace(robot, std::move(run)).first->second;
}

sim::SimResult payload_run(const std::string& robot, const RobotModel& model, const sim::Payload& p,
                           std::uint64_t seed,
                           sim::Excitation excitation = sim::Excitation::kPayload,
                           double duration = 100.0) {
  sim::SimOptions o = base_options(robot, seed);
  o.excitation = excitation;
  o.duration = duration;
  o.friction = friction_run(robot).truth;  // the same robot
  o.payload = p;
  return sim::simulate(model, o);
}

sim::Payload payload(double m, const Eigen::Vector3d& c,
                     const Eigen::Vector3d& inertia_diag = Eigen::Vector3d(0.006, 0.006, 0.004)) {
  sim::Payload p;
  p.mass = m;
  p.com = c;
  p.inertia = inertia_diag.asDiagonal();
  return p;
}

double com_mm(const PayloadFitResult& r, const sim::Payload& p) {
  return 1000.0 * (r.value.com - p.com).norm();
}
double mass_pct(const PayloadFitResult& r, const sim::Payload& p) {
  return 100.0 * (r.value.mass / p.mass - 1.0);
}

void check_case(const std::string& robot, const sim::Payload& p, std::uint64_t seed) {
  const RobotModel model = load(robot);
  const FrictionRun& fr = friction_run(robot);
  const sim::SimResult run = payload_run(robot, model, p, seed);
  for (const PayloadMethod method : {PayloadMethod::kStatic, PayloadMethod::kDynamic}) {
    PayloadFitOptions o;
    o.method = method;
    const PayloadFitResult r = fit_payload(model, {run.log}, fr.file, o);
    std::printf(
        "[payload-sim] %-6s %.1f kg com (%+.2f, %+.2f, %+.2f) seed %2llu %-7s: mass %.4f (%+.2f "
        "%%, ±%.4f), com err %.2f mm "
        "(±%.2f), %zu rows, condition %.3g, rest poses %zu (holding within tau_s %zu/%zu)\n",
        robot.c_str(), p.mass, p.com.x(), p.com.y(), p.com.z(),
        static_cast<unsigned long long>(seed), to_string(method), r.value.mass, mass_pct(r, p),
        r.standard_error.mass, com_mm(r, p), 1000.0 * r.standard_error.com.norm(), r.rows,
        r.condition, r.rest.poses.size(), r.rest.within_band, r.rest.checked);
    INFO(robot << " " << to_string(method) << " " << p.mass << " kg");
    REQUIRE(r.identifiable);
    CHECK(std::abs(mass_pct(r, p)) <= 2.0);
    CHECK(com_mm(r, p) <= 5.0);
    CHECK(r.physical.consistent);
    CHECK(r.condition < 10.0);
  }
}

/// The first part of a log, up to time t_end.
Log truncate(const Log& log, double t_end) {
  Eigen::Index N = 0;
  while (N < static_cast<Eigen::Index>(log.n_samples()) &&
         log.t[static_cast<std::size_t>(N)] <= t_end)
    ++N;
  Log out = log;
  out.t.resize(static_cast<std::size_t>(N));
  out.q = log.q.leftCols(N);
  out.dq = log.dq.leftCols(N);
  out.tau = log.tau.leftCols(N);
  if (log.has_dq_des) out.dq_des = log.dq_des.leftCols(N);
  if (log.has_q_des) out.q_des = log.q_des.leftCols(N);
  if (log.has_tau_j) out.tau_j = log.tau_j.leftCols(N);
  if (!log.contact.empty()) out.contact.resize(static_cast<std::size_t>(N));
  update_time_steps(out);
  return out;
}

FrictionFile scaled(FrictionFile f, double s) {
  for (JointFriction& j : f.joints) {
    for (FrictionSide* side : {&j.params.positive, &j.params.negative}) {
      side->coulomb *= s;
      side->static_friction *= s;
      for (double& b : side->viscous) b *= s;
    }
    j.params.offset *= s;
  }
  return f;
}

/// The payload log of a sensitivity study (>= 10 poses), once per robot and process.
const sim::SimResult& sensitivity_run(const std::string& robot, const sim::Payload& p,
                                      std::uint64_t seed) {
  static std::map<std::string, sim::SimResult> cache;
  auto it = cache.find(robot);
  if (it == cache.end())
    it = cache
             .emplace(robot,
                      payload_run(robot, load(robot), p, seed, sim::Excitation::kPayload, 130.0))
             .first;
  return it->second;
}

void friction_sensitivity(const std::string& robot, const sim::Payload& p, std::uint64_t seed) {
  const RobotModel model = load(robot);
  const FrictionRun& fr = friction_run(robot);
  const sim::SimResult& run = sensitivity_run(robot, p, seed);
  for (const PayloadMethod method : {PayloadMethod::kStatic, PayloadMethod::kDynamic}) {
    PayloadFitOptions o;
    o.method = method;
    std::map<double, PayloadFitResult> by_scale;
    for (const double s : {0.8, 0.9, 1.0, 1.1, 1.2}) {
      by_scale.emplace(s, fit_payload(model, {run.log}, scaled(fr.file, s), o));
      const PayloadFitResult& r = by_scale.at(s);
      std::printf(
          "[payload-sim] sensitivity %-6s %-7s friction x %.1f: mass %+.2f %%, com err %.1f mm\n",
          robot.c_str(), to_string(method), s, mass_pct(r, p), com_mm(r, p));
    }
    // A friction model 20 % off costs more than one that is right, in both directions.
    CHECK(std::abs(mass_pct(by_scale.at(0.8), p)) + com_mm(by_scale.at(0.8), p) >
          std::abs(mass_pct(by_scale.at(1.0), p)) + com_mm(by_scale.at(1.0), p));
    CHECK(std::abs(mass_pct(by_scale.at(1.2), p)) + com_mm(by_scale.at(1.2), p) >
          std::abs(mass_pct(by_scale.at(1.0), p)) + com_mm(by_scale.at(1.0), p));
  }
}

void pose_sensitivity(const std::string& robot, const sim::Payload& p, std::uint64_t seed) {
  const RobotModel model = load(robot);
  const FrictionRun& fr = friction_run(robot);
  const sim::SimResult& run = sensitivity_run(robot, p, seed);
  for (const PayloadMethod method : {PayloadMethod::kStatic, PayloadMethod::kDynamic}) {
    PayloadFitOptions o;
    o.method = method;
    // Fewer poses: cut the log after the N-th pose's rest (holds[0] is the initial rest).
    for (const int poses : {4, 6, 10}) {
      REQUIRE(run.holds.size() > static_cast<std::size_t>(poses));
      const Log part = truncate(run.log, run.holds[static_cast<std::size_t>(poses)].second);
      const PayloadFitResult r = fit_payload(model, {part}, fr.file, o);
      std::printf(
          "[payload-sim] sensitivity %-6s %-7s %2d poses (%.0f s): mass %+.2f %%, com err %.2f mm, "
          "condition %.3g, %s\n",
          robot.c_str(), to_string(method), poses, part.t.back(), mass_pct(r, p), com_mm(r, p),
          r.condition, r.identifiable ? "identifiable" : "NOT identifiable");
      CHECK(r.identifiable);
      if (poses >= 6) {
        CHECK(std::abs(mass_pct(r, p)) <= 2.0);
        CHECK(com_mm(r, p) <= 5.0);
      }
    }
  }
}

}  // namespace

TEST_CASE("UR10e, 0.5 kg at 0.11 m", "[payload][sim]") {
  check_case("ur10e", payload(0.5, {0.05, 0.10, 0.02}), 31);
}
TEST_CASE("UR10e, 2.5 kg at 0.15 m", "[payload][sim]") {
  check_case("ur10e", payload(2.5, {0.02, -0.03, 0.145}), 32);
}
TEST_CASE("UR10e, 6 kg at 0.15 m", "[payload][sim]") {
  check_case("ur10e", payload(6.0, {-0.10, 0.05, 0.10}), 33);
}
TEST_CASE("Panda, 0.5 kg at 0.15 m", "[payload][sim]") {
  check_case("panda", payload(0.5, {0.15, 0.0, 0.0}), 41);
}
TEST_CASE("Panda, 3 kg at 0.15 m", "[payload][sim]") {
  check_case("panda", payload(3.0, {-0.10, 0.05, 0.10}), 42);
}
TEST_CASE("Panda, 6 kg at 0.15 m", "[payload][sim]") {
  check_case("panda", payload(6.0, {0.10, -0.10, 0.05}), 43);
}

TEST_CASE("UR10e, inertia from a Fourier excitation (dynamic method, --inertia)",
          "[payload][sim]") {
  const RobotModel model = load("ur10e");
  const sim::Payload p = payload(6.0, {-0.10, 0.05, 0.10}, {0.05, 0.04, 0.03});
  const sim::SimResult run = payload_run("ur10e", model, p, 34, sim::Excitation::kFourier, 60.0);
  PayloadFitOptions o;
  o.inertia = true;
  const PayloadFitResult r = fit_payload(model, {run.log}, friction_run("ur10e").file, o);
  std::printf(
      "[payload-sim] ur10e 6.0 kg fourier dynamic+inertia: mass %+.2f %%, com err %.2f mm, inertia "
      "about com [%.4f %.4f %.4f %.4f %.4f %.4f] "
      "(true [0.05 0.04 0.03 0 0 0], ±[%.4f %.4f %.4f]), reference condition %.3g\n",
      mass_pct(r, p), com_mm(r, p), r.value.inertia[0], r.value.inertia[1], r.value.inertia[2],
      r.value.inertia[3], r.value.inertia[4], r.value.inertia[5], r.standard_error.inertia[0],
      r.standard_error.inertia[1], r.standard_error.inertia[2], r.reference_condition);
  REQUIRE(r.identifiable);
  CHECK(std::abs(mass_pct(r, p)) <= 2.0);
  CHECK(com_mm(r, p) <= 5.0);
  Eigen::Matrix<double, 6, 1> truth;
  truth << 0.05, 0.04, 0.03, 0.0, 0.0, 0.0;
  CHECK((r.value.inertia - truth).cwiseAbs().maxCoeff() < 0.006);
  CHECK(r.physical.consistent);
  // The slow payload excitation does not turn the wrist enough: inertia reported not identifiable.
  const sim::SimResult slow = payload_run("ur10e", model, p, 35);
  const PayloadFitResult rs = fit_payload(model, {slow.log}, friction_run("ur10e").file, o);
  CHECK_FALSE(rs.identifiable);
  bool inertia_flagged = false;
  for (const auto& [name, reason] : rs.not_identifiable)
    inertia_flagged = inertia_flagged || name.rfind("inertia.", 0) == 0;
  CHECK(inertia_flagged);
  CHECK(rs.not_identifiable.count("mass") == 0);
  CHECK(std::abs(mass_pct(rs, p)) <= 2.0);
}

const sim::Payload kSensitivityUr = payload(2.5, {0.02, -0.03, 0.145});
const sim::Payload kSensitivityPanda = payload(2.0, {0.05, 0.05, 0.10});

TEST_CASE("UR10e sensitivity to friction error", "[payload][sim][sensitivity]") {
  friction_sensitivity("ur10e", kSensitivityUr, 36);
}
TEST_CASE("UR10e sensitivity to the number of poses", "[payload][sim][sensitivity]") {
  pose_sensitivity("ur10e", kSensitivityUr, 36);
}
TEST_CASE("Panda sensitivity to friction error", "[payload][sim][sensitivity]") {
  friction_sensitivity("panda", kSensitivityPanda, 44);
}
TEST_CASE("Panda sensitivity to the number of poses", "[payload][sim][sensitivity]") {
  pose_sensitivity("panda", kSensitivityPanda, 44);
}
