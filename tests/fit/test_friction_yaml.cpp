// friction.yaml: byte-identical round trip, deterministic output of a fit, atomic write that never
// overwrites an input, strict reading with "path:line:col: key '...': ..." messages.

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "../support/paths.hpp"
#include "ident/core/error.hpp"
#include "ident/fit/friction_fit.hpp"
#include "ident/observe/friction_yaml.hpp"
#include "sim.hpp"

using namespace ident;

namespace {

FrictionFile sample_file(FrictionModelType type) {
  FrictionFile f;
  f.robot = "models/planar2/robot.yaml";
  f.model = type;
  f.velocity_deadband = (Eigen::VectorXd(2) << 0.002, 1.0 / 3.0).finished();
  f.observer_gain = (Eigen::VectorXd(2) << 25.0, 12.5).finished();
  f.regressor = RegressorKind::kFiltered;
  f.discretization = Discretization::kExact;
  f.logs = {"a b.csv", "run/2.csv"};
  for (int j = 0; j < 2; ++j) {
    JointFriction jf;
    jf.name = j == 0 ? "joint1" : "joint 2: odd \"name\"";
    jf.params.positive = {3.1 + j, 4.0 / 3.0, {-1e-7, 0.1 + 0.2, 1e22}};
    jf.params.negative = {2.9, 3.5, {0.0, -0.0, 7.0}};
    if (type != FrictionModelType::kAsymmetric) jf.params.negative = jf.params.positive;
    jf.standard_error->positive = {
        0.01, std::numeric_limits<double>::quiet_NaN(), {1e-3, 2e-3, 3e-3}};
    jf.standard_error->negative = type == FrictionModelType::kAsymmetric
                                      ? FrictionSide{0.02, 0.2, {1, 2, 3}}
                                      : jf.standard_error->positive;
    jf.has_offset = j == 1;
    jf.params.offset = j == 1 ? -0.25 : 0.0;
    jf.standard_error->offset = j == 1 ? 0.01 : 0.0;
    jf.fit.method = FitMethod::kHuber;
    jf.fit.samples = 51234;
    jf.fit.rms = 0.21;
    jf.fit.condition = 37.5;
    jf.fit.rank = 5;
    jf.fit.r2 = 0.98;
    jf.fit.breakaway_events = 12;
    if (j == 1) {
      jf.params.positive.static_friction = std::numeric_limits<double>::quiet_NaN();
      if (type != FrictionModelType::kAsymmetric) jf.params.negative = jf.params.positive;
      jf.not_identifiable[type == FrictionModelType::kAsymmetric ? "positive.static" : "static"] =
          "no breakaway events";
      jf.fit.identifiable = false;
    }
    f.joints.push_back(jf);
  }
  return f;
}

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

void check_same(const FrictionSide& a, const FrictionSide& b) {
  CHECK(same(a.coulomb, b.coulomb));
  CHECK(same(a.static_friction, b.static_friction));
  for (std::size_t i = 0; i < 3; ++i) CHECK(same(a.viscous[i], b.viscous[i]));
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

std::string error_of(const std::string& yaml) {
  try {
    (void)parse_friction_yaml(yaml, "f.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE(
    "friction.yaml round trip: write -> read gives the same model, write again the same bytes",
    "[fit][yaml]") {
  for (FrictionModelType type :
       {FrictionModelType::kPaper, FrictionModelType::kOdd, FrictionModelType::kAsymmetric}) {
    const FrictionFile f = sample_file(type);
    const std::string text = format_friction_yaml(f);
    const FrictionFile g = parse_friction_yaml(text, "f.yaml");
    CHECK(format_friction_yaml(g) == text);
    CHECK(g.robot == f.robot);
    CHECK(g.model == type);
    CHECK(g.velocity_deadband == f.velocity_deadband);  // bit-exact: shortest round-trip numbers
    CHECK(g.observer_gain == f.observer_gain);
    CHECK(g.logs == f.logs);
    REQUIRE(g.joints.size() == 2);
    for (std::size_t j = 0; j < 2; ++j) {
      INFO("model " << to_string(type) << " joint " << j);
      CHECK(g.joints[j].name == f.joints[j].name);
      check_same(g.joints[j].params.positive, f.joints[j].params.positive);
      check_same(g.joints[j].params.negative, f.joints[j].params.negative);
      check_same(g.joints[j].standard_error->positive, f.joints[j].standard_error->positive);
      check_same(g.joints[j].standard_error->negative, f.joints[j].standard_error->negative);
      CHECK(g.joints[j].has_offset == f.joints[j].has_offset);
      CHECK(same(g.joints[j].params.offset, f.joints[j].params.offset));
      CHECK(g.joints[j].fit.method == FitMethod::kHuber);
      CHECK(g.joints[j].fit.samples == 51234);
      CHECK(g.joints[j].fit.identifiable == f.joints[j].fit.identifiable);
      CHECK(g.joints[j].fit.breakaway_events == 12);
      CHECK(g.joints[j].not_identifiable == f.joints[j].not_identifiable);
    }
  }
  const std::string paper = format_friction_yaml(sample_file(FrictionModelType::kPaper));
  CHECK_THAT(paper,
             Catch::Contains(
                 "format: ident-friction/1\nrobot: models/planar2/robot.yaml\nmodel: paper\n"));
  CHECK_THAT(paper, Catch::Contains("velocity_deadband: [0.002, 0.3333333333333333]"));
  CHECK_THAT(paper, Catch::Contains("    static: null\n"));
  CHECK_THAT(paper, Catch::Contains("not_identifiable: {static: \"no breakaway events\"}"));
  CHECK_THAT(paper, Catch::Contains("logs: [\"a b.csv\", run/2.csv]"));
}

TEST_CASE("friction.yaml from a fit is deterministic and written atomically, never over an input",
          "[fit][yaml]") {
  const RobotModel model = RobotModel::load(test::source_path("models/planar2/robot.yaml"));
  test::TrueFriction truth;
  truth.type = FrictionModelType::kPaper;
  JointFrictionParameters p;
  p.positive = {2.0, 0.0, {-0.4, 0.3, 1.5}};
  truth.joints = {p, p};
  const Log log =
      test::inverse_dynamics_log(model, test::random_motion(2, 3), truth, 5.0, 1e-3, 0.2);
  FrictionFitOptions o;
  o.deadband = Eigen::VectorXd::Constant(1, 1e-9);
  FrictionFitResult a = fit_friction(model, {log}, o);
  FrictionFitResult b = fit_friction(model, {log}, o);
  a.file.robot = b.file.robot = "robot.yaml";
  CHECK(format_friction_yaml(a.file) == format_friction_yaml(b.file));

  const auto dir = test::scratch_dir("friction_yaml");
  const std::string out = (dir / "friction.yaml").string();
  write_friction_yaml(out, a.file);
  const FrictionFile back = read_friction_yaml(out);
  CHECK(format_friction_yaml(back) == format_friction_yaml(a.file));
  const std::string input = (dir / "log.csv").string();
  { std::ofstream(input) << "t,q1\n"; }
  CHECK_THROWS_AS(write_friction_yaml(input, a.file, {input}), InputError);
  std::ifstream in(input);
  std::stringstream ss;
  ss << in.rdbuf();
  CHECK(ss.str() == "t,q1\n");  // untouched
  CHECK_THROWS_WITH(read_friction_yaml((dir / "missing.yaml").string()),
                    Catch::Contains("missing.yaml: no such file"));
}

TEST_CASE("friction.yaml reader is strict and says where", "[fit][yaml]") {
  const std::string good = format_friction_yaml(sample_file(FrictionModelType::kPaper));
  CHECK(error_of(good) == "no error");
  CHECK(error_of(replace(good, "    coulomb: 4.1\n", "    colomb: 4.1\n")) ==
        "f.yaml:17:5: key 'joints[1].colomb': unknown key (allowed: name, coulomb, static, "
        "viscous, positive, negative, offset, "
        "stderr, fit, not_identifiable, envelope)");
  CHECK_THAT(error_of(replace(good, "format: ident-friction/1", "format: ident-friction/2")),
             Catch::StartsWith("f.yaml:1:9: key 'format': expected 'ident-friction/1'"));
  CHECK_THAT(error_of(replace(good, "model: paper", "model: linear")),
             Catch::Contains("key 'model': expected paper, odd or asymmetric, got 'linear'"));
  CHECK_THAT(error_of(replace(good, "velocity_deadband: [0.002, 0.3333333333333333]",
                              "velocity_deadband: [0.002]")),
             Catch::Contains("key 'velocity_deadband': expected 2 entries (one per joint), got 1"));
  CHECK_THAT(error_of(replace(good, "observer_gain: [25, 12.5]", "observer_gain: [25, -1]")),
             Catch::Contains("key 'observer_gain[1]': must be finite and > 0"));
  CHECK_THAT(error_of(replace(good, "    coulomb: 3.1\n", "    coulomb: abc\n")),
             Catch::Contains("key 'joints[0].coulomb': expected a number, got 'abc'"));
  CHECK_THAT(error_of(replace(good, "    coulomb: 3.1\n", "    coulomb: null\n")),
             Catch::Contains("f.yaml:11:14: key 'joints[0].coulomb': null (not identifiable) needs "
                             "a reason in not_identifiable"));
  CHECK_THAT(error_of(replace(good, "    coulomb: 3.1\n", "")),
             Catch::Contains("key 'joints[0].coulomb': missing"));
  CHECK_THAT(error_of(replace(good, "viscous: [-1e-07, 0.30000000000000004, 1e+22]\n",
                              "viscous: [1, 2]\n")),
             Catch::Contains("key 'joints[0].viscous': expected a list of 3 numbers"));
  CHECK_THAT(
      error_of(replace(good, "not_identifiable: {static:", "not_identifiable: {statik:")),
      Catch::Contains("key 'joints[1].not_identifiable.statik': not a parameter of model paper"));
  CHECK_THAT(error_of(replace(good, "method: huber", "method: l2")),
             Catch::Contains("key 'joints[0].fit.method': expected ls, huber or cauchy"));
  CHECK_THAT(error_of(replace(good, "samples: 51234", "samples: -3")),
             Catch::Contains("key 'joints[0].fit.samples': expected a non-negative integer"));
  CHECK_THAT(error_of(replace(
                 good, "  - name: joint1\n",
                 "  - name: joint1\n    positive: {coulomb: 1, static: 1, viscous: [0, 0, 0]}\n")),
             Catch::Contains("key 'joints[0].positive': only used by model asymmetric"));
  CHECK_THAT(error_of(good + "extra: 1\n"), Catch::Contains("key 'extra': unknown key"));
  CHECK_THAT(error_of("format: [\n"), Catch::StartsWith("f.yaml:2:1: YAML syntax error"));
  const std::string asym = format_friction_yaml(sample_file(FrictionModelType::kAsymmetric));
  CHECK_THAT(error_of(replace(asym, "  - name: joint1\n", "  - name: joint1\n    coulomb: 1\n")),
             Catch::Contains("key 'joints[0].coulomb': not used by model asymmetric"));
  CHECK_THAT(
      error_of(replace(asym, "positive: {coulomb: 3.1,", "positive: {coulomb: 3.1, stribeck: 1,")),
      Catch::Contains("key 'joints[0].positive.stribeck': given, but the file's terms does not "
                      "list stribeck"));
}

TEST_CASE("friction.yaml time-alignment keys: round trip, absent in older files, strict values",
          "[fit][yaml]") {
  FrictionFile f = sample_file(FrictionModelType::kOdd);
  const std::string old_text = format_friction_yaml(f);
  CHECK(old_text.find("torque_timing") == std::string::npos);  // not written when unset
  const FrictionFile old = parse_friction_yaml(old_text, "f.yaml");
  CHECK_FALSE(old.torque_timing);
  CHECK_FALSE(old.observer_velocity);
  CHECK_FALSE(old.regressor_velocity);
  CHECK(old.velocity_window == 0.0);
  f.torque_timing = TorqueTiming::kHeld;
  f.observer_velocity = ObserverVelocity::kLagCorrected;
  f.regressor_velocity = RegressorVelocity::kFromPositions;
  f.velocity_window = 0.005;
  const std::string text = format_friction_yaml(f);
  CHECK_THAT(text, Catch::Contains(
                       "torque_timing: held\nobserver_velocity: lag_corrected\nregressor_velocity: "
                       "from_positions\nvelocity_window: 0.005\n"));
  const FrictionFile g = parse_friction_yaml(text, "f.yaml");
  CHECK(g.torque_timing == TorqueTiming::kHeld);
  CHECK(g.observer_velocity == ObserverVelocity::kLagCorrected);
  CHECK(g.regressor_velocity == RegressorVelocity::kFromPositions);
  CHECK(g.velocity_window == 0.005);
  CHECK(format_friction_yaml(g) == text);
  CHECK_THAT(error_of(replace(text, "torque_timing: held", "torque_timing: zoh")),
             Catch::Contains("key 'torque_timing': expected one of sampled, held, got 'zoh'"));
  // '-' reads as '_' (docs/formats.md "Enum spellings"); the file is written back with '_'.
  const FrictionFile hyphen = parse_friction_yaml(
      replace(text, "observer_velocity: lag_corrected", "observer_velocity: from-positions"),
      "f.yaml");
  CHECK(hyphen.observer_velocity == ObserverVelocity::kFromPositions);
  CHECK(format_friction_yaml(hyphen) ==
        replace(text, "observer_velocity: lag_corrected", "observer_velocity: from_positions"));
  CHECK_THAT(error_of(replace(text, "observer_velocity: lag_corrected",
                              "observer_velocity: lag corrected")),
             Catch::Contains("key 'observer_velocity': expected one of logged, from_positions, "
                             "lag_corrected, got 'lag corrected'"));
  CHECK_THAT(
      error_of(replace(text, "regressor_velocity: from_positions", "regressor_velocity: smooth")),
      Catch::Contains(
          "key 'regressor_velocity': expected one of logged, from_positions, got 'smooth'"));
  CHECK_THAT(error_of(replace(text, "velocity_window: 0.005", "velocity_window: -1")),
             Catch::Contains("key 'velocity_window': expected a number > 0 (s)"));
}

TEST_CASE("friction.yaml read options: round trip, absent in older files, strict keys",
          "[fit][yaml]") {
  FrictionFile f = sample_file(FrictionModelType::kOdd);
  CHECK(format_friction_yaml(f).find("read:") == std::string::npos);
  CHECK_FALSE(parse_friction_yaml(format_friction_yaml(f), "f.yaml").read);
  f.read = LogReadOptions{"maps/ur 10e.yaml", 19, false, true};
  const std::string text = format_friction_yaml(f);
  CHECK_THAT(text, Catch::Contains("read: {columns: \"maps/ur 10e.yaml\", skip_rows: 19, "
                                   "allow_nan: false, drop_invalid_rows: true}\n"));
  const FrictionFile g = parse_friction_yaml(text, "f.yaml");
  REQUIRE(g.read);
  CHECK(g.read->columns == "maps/ur 10e.yaml");
  CHECK(g.read->skip_rows == 19);
  CHECK_FALSE(g.read->allow_nan);
  CHECK(g.read->drop_invalid_rows);
  CHECK(format_friction_yaml(g) == text);
  CHECK_THAT(error_of(replace(text, "skip_rows: 19", "skip_row: 19")),
             Catch::Contains("key 'read.skip_row'"));
  CHECK_THAT(error_of(replace(text, "skip_rows: 19", "skip_rows: -1")),
             Catch::Contains("key 'read.skip_rows'"));
}

namespace {
// Every name of E parses back to its value, with '-' for '_' too; nothing else parses.
template <typename E>
void check_names_round_trip() {
  for (const auto& [value, name] : EnumNames<E>::kNames) {
    CHECK(std::string(to_string(value)) == name);
    CHECK(parse<E>(name) == value);
    std::string hyphen = name;
    for (char& c : hyphen) c = c == '_' ? '-' : c;
    CHECK(parse<E>(hyphen) == value);
    CHECK_FALSE(parse<E>(std::string(name) + "x"));
    CHECK(std::string(name).find('-') == std::string::npos);
  }
  CHECK_FALSE(parse<E>(""));
}
}  // namespace

TEST_CASE("option enums: one spelling each, '-' read as '_'", "[friction][yaml]") {
  check_names_round_trip<FrictionModelType>();
  check_names_round_trip<FitMethod>();
  check_names_round_trip<RegressorKind>();
  check_names_round_trip<RestSamples>();
  check_names_round_trip<FrictionSource>();
  check_names_round_trip<ObserverVelocity>();
  check_names_round_trip<RegressorVelocity>();
  check_names_round_trip<Discretization>();
  check_names_round_trip<TorqueTiming>();
  CHECK(parse<FrictionSource>("torque-sensor") == FrictionSource::kTorqueSensor);
  CHECK_FALSE(parse<FrictionModelType>("Paper"));
  CHECK(enum_choices<ObserverVelocity>() == "logged, from_positions or lag_corrected");
  CHECK_THROWS_WITH(parse_or_throw<TorqueTiming>("zoh", "--torque-timing"),
                    "--torque-timing 'zoh': expected sampled or held");
}

namespace {

/// sample_file with all three terms, awkward doubles in every term parameter; joint 1 has a
/// Stribeck velocity and a temperature coefficient that could not be identified.
FrictionFile terms_file(FrictionModelType type) {
  FrictionFile f = sample_file(type);
  f.terms = {true, true, true};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t j = 0; j < 2; ++j) {
    JointFriction& jf = f.joints[j];
    jf.params.reference_temperature = j == 0 ? 31.5 : 1.0 / 3.0;
    for (FrictionSide* s : {&jf.params.positive, &jf.params.negative}) {
      const double k = s == &jf.params.positive ? 1.0 : 0.7;
      s->stribeck_velocity = 0.031 * k + 1e-17;
      s->stribeck_exponent = j == 0 ? 2.0 : 0.1 + 0.2;
      s->temperature = {-0.021 * k, -1.0 / 30.0, {0.0, -0.0, -4e-3 * k}};
      s->load = 0.012 * k / 7.0;
    }
    for (FrictionSide* s : {&jf.standard_error->positive, &jf.standard_error->negative}) {
      s->stribeck_velocity = 1e-3;
      s->stribeck_exponent = nan;
      s->temperature = {1e-4, 2e-4, {nan, 3e-300, 5e-5}};
      s->load = 1.0 / 3e3;
    }
    if (type != FrictionModelType::kAsymmetric) {
      jf.params.negative = jf.params.positive;
      jf.standard_error->negative = jf.standard_error->positive;
    }
  }
  JointFriction& j1 = f.joints[1];
  const bool asym = type == FrictionModelType::kAsymmetric;
  j1.params.positive.stribeck_velocity = nan;
  j1.params.positive.temperature.coulomb = nan;
  if (!asym) j1.params.negative = j1.params.positive;
  j1.not_identifiable[asym ? "positive.stribeck.velocity" : "stribeck.velocity"] =
      "no low-speed samples";
  j1.not_identifiable[asym ? "positive.temperature.coulomb" : "temperature.coulomb"] =
      "one temperature";
  return f;
}

void check_same_terms(const FrictionSide& a, const FrictionSide& b) {
  check_same(a, b);
  CHECK(same(a.stribeck_velocity, b.stribeck_velocity));
  CHECK(same(a.stribeck_exponent, b.stribeck_exponent));
  CHECK(same(a.temperature.coulomb, b.temperature.coulomb));
  CHECK(same(a.temperature.static_friction, b.temperature.static_friction));
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(same(a.temperature.viscous[i], b.temperature.viscous[i]));
  }
  CHECK(same(a.load, b.load));
}

}  // namespace

TEST_CASE("friction.yaml terms: write -> read -> write is the identity, every term value exact",
          "[fit][yaml][terms]") {
  for (FrictionModelType type :
       {FrictionModelType::kPaper, FrictionModelType::kOdd, FrictionModelType::kAsymmetric}) {
    INFO("model " << to_string(type));
    const FrictionFile f = terms_file(type);
    const std::string text = format_friction_yaml(f);
    const FrictionFile g = parse_friction_yaml(text, "f.yaml");
    CHECK(format_friction_yaml(g) == text);
    CHECK(g.terms == f.terms);
    REQUIRE(g.joints.size() == 2);
    for (std::size_t j = 0; j < 2; ++j) {
      INFO("joint " << j);
      const JointFriction& a = g.joints[j];
      const JointFriction& b = f.joints[j];
      check_same_terms(a.params.positive, b.params.positive);
      check_same_terms(a.params.negative, b.params.negative);
      check_same_terms(a.standard_error->positive, b.standard_error->positive);
      check_same_terms(a.standard_error->negative, b.standard_error->negative);
      CHECK(a.params.reference_temperature == b.params.reference_temperature);
      CHECK(a.not_identifiable == b.not_identifiable);
    }
    // Each subset of the terms round-trips too (the keys of absent terms are not written).
    for (int mask = 0; mask < 8; ++mask) {
      FrictionFile h = f;
      h.terms = {(mask & 1) != 0, (mask & 2) != 0, (mask & 4) != 0};
      for (JointFriction& jf : h.joints) {
        jf.not_identifiable.clear();
        jf.fit.identifiable = true;
        jf.params.positive.stribeck_velocity = 0.05;
        jf.params.positive.temperature.coulomb = -0.01;
        jf.params.positive.static_friction = 4.5;
        if (type != FrictionModelType::kAsymmetric) jf.params.negative = jf.params.positive;
      }
      const std::string t = format_friction_yaml(h);
      INFO(t);
      CHECK(format_friction_yaml(parse_friction_yaml(t, "h.yaml")) == t);
      CHECK((t.find("stribeck:") != std::string::npos) == h.terms.stribeck);
      CHECK((t.find("reference_temperature:") != std::string::npos) == h.terms.temperature);
      CHECK((t.find("load:") != std::string::npos) == h.terms.load);
      CHECK((t.find("terms:") != std::string::npos) == h.terms.any());
    }
  }
  const std::string odd = format_friction_yaml(terms_file(FrictionModelType::kOdd));
  CHECK_THAT(odd, Catch::Contains("model: odd\nterms: [stribeck, temperature, load]\n"));
  CHECK_THAT(odd, Catch::Contains("    viscous: [-1e-07, 0.30000000000000004, 1e+22]\n"
                                  "    stribeck: {velocity: 0.03100000000000001, exponent: 2}\n"
                                  "    reference_temperature: 31.5\n"
                                  "    temperature: {coulomb: -0.021, static: "
                                  "-0.03333333333333333, viscous: [0, 0, -0.004]}\n"
                                  "    load: 0.0017142857142857144\n"));
  CHECK_THAT(odd, Catch::Contains("stribeck: {velocity: null, exponent: 0.30000000000000004}"));
  const std::string asym = format_friction_yaml(terms_file(FrictionModelType::kAsymmetric));
  CHECK_THAT(asym, Catch::Contains("    negative: {coulomb: 2.9, static: 3.5, viscous: [0, 0, 7], "
                                   "stribeck: {velocity: 0.021700000000000007, exponent: 2}, "
                                   "temperature: "));
  CHECK_THAT(asym, Catch::Contains("}\n    reference_temperature: 31.5\n    stderr: {positive: "
                                   "{coulomb: 0.01, static: null, viscous: [0.001, 0.002, "
                                   "0.003], stribeck: {velocity: 0.001, exponent: null}"));
}

TEST_CASE("friction.yaml terms: strict reader names the key", "[fit][yaml][terms]") {
  const std::string odd = format_friction_yaml(terms_file(FrictionModelType::kOdd));
  const std::string asym = format_friction_yaml(terms_file(FrictionModelType::kAsymmetric));
  CHECK(error_of(odd) == "no error");
  CHECK(error_of(asym) == "no error");
  // terms: unknown name, repeat, wrong type.
  CHECK(error_of(replace(odd, "terms: [stribeck, temperature, load]",
                         "terms: [stribeck, heat, load]")) ==
        "f.yaml:4:19: key 'terms[1]': expected one of stribeck, temperature, load, got 'heat'");
  CHECK_THAT(error_of(replace(odd, "terms: [stribeck, temperature, load]",
                              "terms: [load, temperature, load]")),
             Catch::Contains("key 'terms[2]': 'load' listed twice"));
  CHECK_THAT(error_of(replace(odd, "terms: [stribeck, temperature, load]", "terms: stribeck")),
             Catch::Contains("key 'terms': expected a list of terms"));
  // A term key while terms does not list the term.
  CHECK(error_of(
            replace(odd, "terms: [stribeck, temperature, load]", "terms: [temperature, load]")) ==
        "f.yaml:15:15: key 'joints[0].stribeck': given, but the file's terms does not list "
        "stribeck (add it to terms: or remove this key)");
  CHECK_THAT(
      error_of(replace(odd, "terms: [stribeck, temperature, load]", "terms: [stribeck, load]")),
      Catch::Contains("f.yaml:16:28: key 'joints[0].reference_temperature': given, but the "
                      "file's terms does not list temperature"));
  CHECK_THAT(error_of(replace(asym, "terms: [stribeck, temperature, load]",
                              "terms: [stribeck, temperature]")),
             Catch::Contains("key 'joints[0].positive.load': given, but the file's terms does "
                             "not list load"));
  // A listed term's key missing.
  CHECK_THAT(error_of(replace(odd, "    load: 0.0017142857142857144\n", "")),
             Catch::Contains("key 'joints[0].load': missing"));
  CHECK_THAT(error_of(replace(odd, "    reference_temperature: 31.5\n", "")),
             Catch::Contains("key 'joints[0].reference_temperature': missing (°C, required with "
                             "the temperature term)"));
  // Values: v_s <= 0, exponent, wrong type, unknown key inside a term.
  CHECK(error_of(replace(odd, "velocity: 0.03100000000000001", "velocity: -0.01")) ==
        "f.yaml:15:26: key 'joints[0].stribeck.velocity': must be finite and > 0 (rad/s, the "
        "Stribeck velocity v_s; null, with a reason in not_identifiable, when it could not be "
        "found)");
  CHECK_THAT(error_of(replace(odd, "velocity: 0.03100000000000001", "velocity: 0")),
             Catch::Contains("key 'joints[0].stribeck.velocity': must be finite and > 0"));
  CHECK_THAT(error_of(replace(odd, "velocity: 0.03100000000000001, exponent: 2",
                              "velocity: 0.03100000000000001, exponent: 0")),
             Catch::Contains("key 'joints[0].stribeck.exponent': must be finite and > 0"));
  CHECK_THAT(error_of(replace(odd, "velocity: 0.03100000000000001", "velosity: 0.03")),
             Catch::Contains("key 'joints[0].stribeck.velosity': unknown key (allowed: velocity, "
                             "exponent)"));
  CHECK_THAT(error_of(replace(odd, "    load: 0.0017142857142857144\n", "    load: [1]\n")),
             Catch::Contains("key 'joints[0].load': expected a number"));
  CHECK_THAT(error_of(replace(odd, "    reference_temperature: 31.5\n",
                              "    reference_temperature: warm\n")),
             Catch::Contains("key 'joints[0].reference_temperature': expected a number, got "
                             "'warm'"));
  CHECK_THAT(error_of(replace(odd, "temperature: {coulomb: -0.021,", "temperature: {c: -0.021,")),
             Catch::Contains("key 'joints[0].temperature.c': unknown key"));
  CHECK_THAT(
      error_of(replace(odd, "temperature: {coulomb: -0.021,", "temperature: {coulomb: null,")),
      Catch::Contains("key 'joints[0].temperature.coulomb': null (not identifiable) needs "
                      "a reason in not_identifiable"));
  // Null Stribeck velocity: its reason must be there; not_identifiable names are the terms'.
  CHECK_THAT(error_of(replace(odd, "stribeck.velocity: \"no low-speed samples\", ", "")),
             Catch::Contains("key 'joints[1].stribeck.velocity': null (not identifiable) needs a "
                             "reason"));
  CHECK_THAT(error_of(replace(odd, "stribeck.velocity: \"no", "stribeck.exponent: \"no")),
             Catch::Contains("key 'joints[1].not_identifiable.stribeck.exponent': not a parameter "
                             "of model odd with terms [stribeck, temperature, load]"));
  // Per side keys: not at the joint level for asymmetric; stderr has the same shape.
  CHECK_THAT(error_of(replace(asym, "    reference_temperature: 31.5\n",
                              "    reference_temperature: 31.5\n    load: 0.1\n")),
             Catch::Contains("key 'joints[0].load': not used by model asymmetric"));
  CHECK_THAT(error_of(replace(odd, "stribeck: {velocity: 0.001, exponent: null}, ", "")),
             Catch::Contains("key 'joints[0].stderr.stribeck': missing"));
  // An old file (no terms) still rejects the new keys.
  const std::string old = format_friction_yaml(sample_file(FrictionModelType::kOdd));
  CHECK_THAT(error_of(replace(old, "  - name: joint1\n", "  - name: joint1\n    load: 0.1\n")),
             Catch::Contains("key 'joints[0].load': given, but the file's terms does not list "
                             "load"));
}
