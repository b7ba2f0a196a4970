// Friction that changes (friction_truth.hpp, docs/simulator.md "Friction that changes"): in slip
// the applied friction is the law with temperature, load and Stribeck terms, written out here
// independently and compared with the fit's model (observe/friction_model.hpp); the temp<j>
// columns follow the warm-up curve; truth.yaml's term keys read back exactly and strictly.

#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>

#include "../cli/run.hpp"
#include "../support/paths.hpp"
#include "ident/core/error.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/observe/friction_model.hpp"
#include "ident/sim/simulator.hpp"

using namespace ident;
using namespace ident::sim;
using Eigen::VectorXd;

namespace {

constexpr double kCoefficient = -0.01;  // 1/°C: -20 % over the 20 °C rise
constexpr double kReference = 25.0;     // °C

const RobotModel& ur10e() {
  static const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  return model;
}

/// Ideal sensors, one physics step per sample, torques logged without noise: the log's tau is
/// the drive torque tau_m and the truth's tau_f the friction applied at the logged velocity.
SimOptions warm_options() {
  SimOptions o;
  o.excitation = Excitation::kFriction;
  o.duration = 12.0;
  o.whole_patterns = false;
  o.substeps = 1;
  o.seed = 7;
  o.sensors.encoder_counts_per_rev = 0;
  o.sensors.velocity_filter_hz = 0;
  o.sensors.current_noise = 0;
  o.sensors.current_resolution = 0;
  o.sensors.log_current = false;
  o.truth_columns = true;
  o.stribeck = true;
  o.friction_form = FrictionForm::kAsymmetric;
  const int n = ur10e().dof();
  WarmUp w;
  w.start = VectorXd::LinSpaced(n, 22.0, 27.0);
  w.rise = VectorXd::Constant(n, 20.0);
  w.time_constant = VectorXd::LinSpaced(n, 3.0, 6.0);
  o.warmup = w;
  o.friction_terms.temperature_coefficient = VectorXd::Constant(n, kCoefficient);
  o.friction_terms.reference_temperature = kReference;
  o.friction_terms.load = VectorXd::LinSpaced(n, 0.01, 0.04);
  o.friction_terms.stribeck_exponent = 1.5;
  return o;
}

const SimResult& warm_run() {
  static const SimResult r = simulate(ur10e(), warm_options());
  return r;
}

/// The law of friction_truth.hpp with p_T = k p: every parameter scaled by 1 + k (T - T_ref).
double law(const JointFriction& f, double dq, double temperature, double tau_l) {
  const FrictionBranch& b = dq > 0.0 ? f.positive : f.negative;
  const double scale = 1.0 + kCoefficient * (temperature - kReference);
  const double tc = scale * b.coulomb + b.load * std::abs(tau_l);
  const double ts = scale * b.static_friction;
  const double e = std::exp(-std::pow(std::abs(dq) / b.stribeck_velocity, b.stribeck_exponent));
  const double viscous =
      scale * (b.viscous[0] * dq * dq * dq + b.viscous[1] * dq * std::abs(dq) + b.viscous[2] * dq);
  return (dq > 0.0 ? 1.0 : -1.0) * (tc + (ts - tc) * e) + viscous;
}

/// The truth in the fit's parametrization (friction.yaml's keys).
JointFrictionParameters as_fit_parameters(const JointFriction& f) {
  auto side = [](const FrictionBranch& b) {
    FrictionSide s(b.coulomb, b.static_friction, b.viscous);
    s.stribeck_velocity = b.stribeck_velocity;
    s.stribeck_exponent = b.stribeck_exponent;
    s.temperature = b.temperature;
    s.load = b.load;
    return s;
  };
  JointFrictionParameters p;
  p.positive = side(f.positive);
  p.negative = side(f.negative);
  p.reference_temperature = f.reference_temperature;
  return p;
}

}  // namespace

TEST_CASE("in slip the simulated friction follows the temperature, load and Stribeck law",
          "[sim][terms]") {
  const SimResult& r = warm_run();
  const Log& log = r.log;
  const int n = log.n_joints;
  REQUIRE(log.has_temperature);
  const FrictionTerms all{true, true, true};
  std::size_t slip_samples = 0;
  double worst_law = 0.0;    // against the law written out above
  double worst_fit = 0.0;    // against the fit's model with the truth's parameters
  double term_effect = 0.0;  // what the terms change against the base law
  for (std::size_t k = 1; k < log.n_samples(); ++k) {
    const auto c = static_cast<Eigen::Index>(k);
    for (int j = 0; j < n; ++j) {
      const double dq = log.dq(j, c);
      if (dq == 0.0) continue;  // stuck, or breaking away at this step
      ++slip_samples;
      const JointFriction& f = r.friction[static_cast<std::size_t>(j)];
      const double T = log.temperature(j, c);
      // tau_l: the previous step's drive torque minus its friction.
      const double tau_l = log.tau(j, c - 1) - r.tau_f(j, c - 1);
      const double tau_f = r.tau_f(j, c);
      worst_law = std::max(worst_law, std::abs(tau_f - law(f, dq, T, tau_l)));
      const FrictionInput in{Region::kSlip, dq, 0.0, T, tau_l};
      const double fit =
          friction_torque(FrictionModelType::kAsymmetric, all, as_fit_parameters(f), false, in);
      worst_fit = std::max(worst_fit, std::abs(tau_f - fit));
      term_effect = std::max(term_effect, std::abs(tau_f - f.slip(dq)));
    }
  }
  INFO("slip samples " << slip_samples << ", breakaways " << r.breakaway_events);
  CHECK(slip_samples > log.n_samples());
  CHECK(r.breakaway_events > 5);
  // Round-off of friction ~10 N·m computed in another order.
  CHECK(worst_law <= 1e-9);
  CHECK(worst_fit <= 1e-9);
  CHECK(term_effect > 0.5);  // the terms are on: N·m, not round-off
  // Every parameter's coefficient is k times the parameter (both branches).
  for (const JointFriction& f : r.friction) {
    CHECK(f.reference_temperature == kReference);
    CHECK(f.positive.temperature.coulomb == kCoefficient * f.positive.coulomb);
    CHECK(f.negative.temperature.viscous[2] == kCoefficient * f.negative.viscous[2]);
    CHECK(f.positive.stribeck_exponent == 1.5);
    CHECK(f.positive.load > 0.0);
  }
}

TEST_CASE("the temp<j> columns follow the warm-up curve, in memory and in the written log",
          "[sim][terms]") {
  const SimResult& r = warm_run();
  const SimOptions o = warm_options();
  const Log& log = r.log;
  const int n = log.n_joints;
  double worst = 0.0;
  for (std::size_t k = 0; k < log.n_samples(); ++k) {
    const double t = log.t[k];
    for (int j = 0; j < n; ++j) {
      const WarmUp& w = *o.warmup;
      const double expected = w.start[j] + w.rise[j] * (1.0 - std::exp(-t / w.time_constant[j]));
      const double logged = log.temperature(j, static_cast<Eigen::Index>(k));
      worst = std::max(worst, std::abs(logged - expected));
    }
  }
  CHECK(worst <= 1e-12);
  // After ~1.8 time constants of the slowest joint (6 s), > 80 % of its 20 °C rise is there.
  const auto last = static_cast<Eigen::Index>(log.n_samples() - 1);
  CHECK(log.t.back() > 10.0);
  CHECK(log.temperature(n - 1, last) - o.warmup->start[n - 1] > 0.8 * 20.0);

  const auto dir = test::scratch_dir("sim_terms");
  const std::string path = (dir / "warm.csv").string();
  write_sim_log(path, r, o, "test");
  LogOptions lo;
  lo.n_joints = n;
  const Log back = read_log(path, lo);
  REQUIRE(back.has_temperature);
  REQUIRE(back.n_samples() == log.n_samples());
  // Written at 1 m°C.
  CHECK((back.temperature - log.temperature).cwiseAbs().maxCoeff() <= 5e-4 + 1e-9);
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line) && line[0] == '#') {
  }
  CHECK(line.find(",temp1,temp2,temp3,temp4,temp5,temp6") != std::string::npos);
}

TEST_CASE("truth.yaml's term keys read back exactly, and strictly", "[sim][terms]") {
  const SimResult& r = warm_run();
  const SimOptions o = warm_options();
  const auto dir = test::scratch_dir("sim_terms_truth");
  const std::string path = (dir / "warm.truth.yaml").string();
  write_truth(path, ur10e(), r, o, "test");
  std::vector<std::string> names;
  for (const auto& d : ur10e().drives()) names.push_back(d.name);
  const std::vector<JointFriction> f = read_friction_truth(path, names);
  REQUIRE(f.size() == r.friction.size());
  auto same = [](const FrictionBranch& a, const FrictionBranch& b) {
    return a.coulomb == b.coulomb && a.static_friction == b.static_friction &&
           a.viscous == b.viscous && a.stribeck_velocity == b.stribeck_velocity &&
           a.stribeck_exponent == b.stribeck_exponent && a.load == b.load &&
           a.temperature.coulomb == b.temperature.coulomb &&
           a.temperature.static_friction == b.temperature.static_friction &&
           a.temperature.viscous == b.temperature.viscous;
  };
  for (std::size_t i = 0; i < f.size(); ++i) {
    INFO(f[i].name);
    CHECK(f[i].form == FrictionForm::kAsymmetric);
    CHECK(f[i].reference_temperature == r.friction[i].reference_temperature);
    CHECK(same(f[i].positive, r.friction[i].positive));
    CHECK(same(f[i].negative, r.friction[i].negative));
  }

  // Symmetric, in friction.yaml's layout; a term's key without the term, and the other way round.
  auto write = [&](const std::string& name, const std::string& joint) {
    const std::string p = (dir / name).string();
    std::ofstream(p) << "format: ident-truth/1\nfriction:\n  format: ident-friction/1\n"
                        "  model: odd\n"
                     << joint;
    return p;
  };
  const std::string good =
      write("good.yaml",
            "  terms: [load, stribeck, temperature]\n  joints:\n    - name: a\n      coulomb: 2\n"
            "      static: 3\n      viscous: [0, 0, 1]\n"
            "      stribeck: {velocity: 0.04, exponent: 1.2}\n      reference_temperature: 30\n"
            "      temperature: {coulomb: -0.02, static: -0.03, viscous: [0, 0, -0.01]}\n"
            "      load: 0.05\n");
  const auto g = read_friction_truth(good, {"a"});
  CHECK(g[0].positive.stribeck_velocity == 0.04);
  CHECK(g[0].negative.stribeck_exponent == 1.2);
  CHECK(g[0].reference_temperature == 30.0);
  CHECK(g[0].positive.temperature.static_friction == -0.03);
  CHECK(g[0].negative.load == 0.05);
  const std::string unlisted =
      write("unlisted.yaml",
            "  joints:\n    - {name: a, coulomb: 2, static: 3, viscous: [0, 0, 1], load: 0.1}\n");
  CHECK_THROWS_WITH(read_friction_truth(unlisted, {"a"}),
                    Catch::Contains(unlisted + ":6:") &&
                        Catch::Contains("the 'load' term is not in friction.terms"));
  const std::string missing = write(
      "missing.yaml",
      "  terms: [load]\n  joints:\n    - {name: a, coulomb: 2, static: 3, viscous: [0, 0, 1]}\n");
  CHECK_THROWS_WITH(read_friction_truth(missing, {"a"}),
                    Catch::Contains(missing) && Catch::Contains("load': missing"));
  const std::string twice =
      write("twice.yaml",
            "  terms: [load, load]\n  joints:\n    - {name: a, coulomb: 2, static: 3, "
            "viscous: [0, 0, 1], load: 0.1}\n");
  CHECK_THROWS_WITH(read_friction_truth(twice, {"a"}), Catch::Contains("listed twice"));
  const std::string old_key =
      write("old.yaml",
            "  terms: [stribeck]\n  joints:\n    - {name: a, coulomb: 2, static: 3, "
            "viscous: [0, 0, 1], stribeck_velocity: 0.1}\n");
  CHECK_THROWS_WITH(read_friction_truth(old_key, {"a"}), Catch::Contains("stribeck_velocity"));
}

TEST_CASE("ident simulate: warm-up, temperature coefficient and load options, one truth reused",
          "[sim][terms][cli]") {
  const auto dir = test::scratch_dir("sim_terms_cli");
  const std::string robot = test::source_path("models/planar2/robot.yaml");
  const std::string cold = (dir / "cold.csv").string();
  const auto r = test::run_ident("simulate --robot " + robot +
                                 " --excitation fourier --duration 2 --seed 3 --log-torque "
                                 "--temperature-start 30,35 --temperature-rise 10 --warmup-time 1 "
                                 "--temperature-coefficient -0.01 --load-friction 0.02 --out " +
                                 cold);
  REQUIRE(r.code == 0);
  LogOptions lo;
  lo.n_joints = 2;
  const Log log = read_log(cold, lo);
  REQUIRE(log.has_temperature);
  CHECK(log.temperature(0, 0) == 30.0);
  CHECK(log.temperature(1, 0) == 35.0);
  const double t_end = log.t.back();
  CHECK(log.temperature(1, static_cast<Eigen::Index>(log.n_samples() - 1)) ==
        Approx(35.0 + 10.0 * (1.0 - std::exp(-t_end))).margin(5e-4));
  const std::vector<JointFriction> a =
      read_friction_truth((dir / "cold.truth.yaml").string(), {"joint1", "joint2"});
  CHECK(a[0].positive.temperature.coulomb == Approx(-0.01 * a[0].positive.coulomb));
  CHECK(a[1].positive.load == 0.02);

  // The same truth, warm: its coefficients come from the file.
  const std::string warm = (dir / "warm.csv").string();
  const auto w = test::run_ident("simulate --robot " + robot +
                                 " --excitation fourier --duration 2 --seed 4 "
                                 "--temperature-start 50 --friction-truth " +
                                 (dir / "cold.truth.yaml").string() + " --out " + warm);
  REQUIRE(w.code == 0);
  const std::vector<JointFriction> b =
      read_friction_truth((dir / "warm.truth.yaml").string(), {"joint1", "joint2"});
  for (std::size_t j = 0; j < 2; ++j) {
    CHECK(b[j].positive.coulomb == a[j].positive.coulomb);
    CHECK(b[j].positive.temperature.viscous == a[j].positive.temperature.viscous);
    CHECK(b[j].positive.load == a[j].positive.load);
    CHECK(b[j].reference_temperature == a[j].reference_temperature);
  }

  // One value or one per joint; nothing is written otherwise.
  const std::string bad = (dir / "bad.csv").string();
  const auto e = test::run_ident("simulate --robot " + robot +
                                 " --duration 1 --temperature-start 20,30,40 --out " + bad);
  CHECK(e.code != 0);
  CHECK_THAT(e.err, Catch::Contains("--temperature-start: expected 1 value or 2 (one per joint), "
                                    "got 3"));
  CHECK_FALSE(std::filesystem::exists(bad));
}
