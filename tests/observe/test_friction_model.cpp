// Friction models and regressors: W theta == friction_torque(theta) for every model, region and
// sign (linearity, the property the filtered fit relies on); closed-form values; theta layout.

#include <catch2/catch.hpp>

#include <random>

#include "ident/observe/friction_model.hpp"

using namespace ident;

namespace {
const FrictionModelType kAll[] = {FrictionModelType::kPaper, FrictionModelType::kOdd,
                                  FrictionModelType::kAsymmetric};
const Region kRegions[] = {Region::kStick, Region::kBreakaway, Region::kSlip};
}  // namespace

TEST_CASE("friction regressor is linear: W(dq, region, s) . theta == friction_torque(theta)",
          "[observe][friction]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> par(-3.0, 3.0), vel(-2.0, 2.0);
  for (FrictionModelType type : kAll) {
    for (bool offset : {false, true}) {
      const int m = friction_parameter_count(type, offset);
      CHECK(friction_parameter_names(type, offset).size() == static_cast<std::size_t>(m));
      Eigen::VectorXd row(m);
      for (int trial = 0; trial < 200; ++trial) {
        Eigen::VectorXd theta(m);
        for (int i = 0; i < m; ++i) theta[i] = par(rng);
        const JointFrictionParameters p = friction_parameters(type, theta, offset);
        CHECK(friction_theta(type, p, offset) == theta);
        for (Region region : kRegions) {
          for (double s : {-1.0, 0.0, 1.0}) {
            const double dq = region == Region::kSlip ? vel(rng) : 1e-4 * vel(rng);
            friction_regressor(type, offset, region, dq, s, row);
            INFO("model " << to_string(type) << " offset " << offset << " region "
                          << static_cast<int>(region) << " s " << s);
            CHECK(row.dot(theta) ==
                  Approx(friction_torque(type, p, offset, region, dq, s)).margin(1e-12));
          }
        }
        // Linear in theta: W (a theta1 + b theta2) = a W theta1 + b W theta2 (superposition of
        // torques).
        Eigen::VectorXd theta2(m);
        for (int i = 0; i < m; ++i) theta2[i] = par(rng);
        const double dq = vel(rng);
        const double lhs =
            friction_torque(type, friction_parameters(type, 2.0 * theta - 0.5 * theta2, offset),
                            offset, Region::kSlip, dq, 1.0);
        const double rhs = 2.0 * friction_torque(type, p, offset, Region::kSlip, dq, 1.0) -
                           0.5 * friction_torque(type, friction_parameters(type, theta2, offset),
                                                 offset, Region::kSlip, dq, 1.0);
        CHECK(lhs == Approx(rhs).margin(1e-12));
      }
    }
  }
}

TEST_CASE("friction models: closed-form values (Eq. 18) and the column order",
          "[observe][friction]") {
  JointFrictionParameters p;
  p.positive = {2.0, 3.0, {0.5, 0.25, 1.5}};
  p.negative = {1.0, 4.0, {0.1, 0.2, 0.3}};
  p.offset = 0.7;
  // paper: tau_c sgn(dq) + b1 dq^3 + b2 dq^2 + b3 dq; even b2 term.
  CHECK(friction_torque(FrictionModelType::kPaper, p, false, Region::kSlip, 2.0, 0.0) ==
        Approx(2.0 + 4.0 + 1.0 + 3.0));
  CHECK(friction_torque(FrictionModelType::kPaper, p, false, Region::kSlip, -2.0, 0.0) ==
        Approx(-2.0 - 4.0 + 1.0 - 3.0));
  // odd: b2 dq|dq|, so tau(-dq) = -tau(dq).
  CHECK(friction_torque(FrictionModelType::kOdd, p, false, Region::kSlip, -2.0, 0.0) ==
        Approx(-10.0));
  CHECK(friction_torque(FrictionModelType::kOdd, p, true, Region::kSlip, -2.0, 0.0) ==
        Approx(-9.3));
  // stick / breakaway: tau_c or tau_s times the holding sign.
  CHECK(friction_torque(FrictionModelType::kPaper, p, false, Region::kStick, 1e-5, -1.0) ==
        Approx(-2.0));
  CHECK(friction_torque(FrictionModelType::kPaper, p, false, Region::kBreakaway, 1e-5, 1.0) ==
        Approx(3.0));
  // asymmetric: the negative set for dq < 0 (and for a negative holding torque), magnitudes
  // positive.
  CHECK(friction_torque(FrictionModelType::kAsymmetric, p, false, Region::kSlip, -1.0, 1.0) ==
        Approx(-1.0 - 0.1 - 0.2 - 0.3));
  CHECK(friction_torque(FrictionModelType::kAsymmetric, p, false, Region::kBreakaway, 0.0, -1.0) ==
        Approx(-4.0));
  CHECK(friction_torque(FrictionModelType::kAsymmetric, p, false, Region::kStick, 0.0, 1.0) ==
        Approx(2.0));
  CHECK(friction_torque(FrictionModelType::kAsymmetric, p, false, Region::kStick, 0.0, 0.0) == 0.0);
  // Eq. 20 with w3 = 1: [sgn(dq), 0, dq^3, dq^2, dq]
  Eigen::VectorXd row(5);
  friction_regressor(FrictionModelType::kPaper, false, Region::kSlip, -0.5, 1.0, row);
  CHECK(row.isApprox((Eigen::VectorXd(5) << -1.0, 0.0, -0.125, 0.25, -0.5).finished()));
  friction_regressor(FrictionModelType::kPaper, false, Region::kBreakaway, 0.0, -1.0, row);
  CHECK(row.isApprox((Eigen::VectorXd(5) << 0.0, -1.0, 0.0, 0.0, 0.0).finished()));
  CHECK_THROWS_AS(friction_regressor(FrictionModelType::kPaper, true, Region::kSlip, 1.0, 1.0, row),
                  std::invalid_argument);
  CHECK(parse<FrictionModelType>("asymmetric") == FrictionModelType::kAsymmetric);
  CHECK_FALSE(parse<FrictionModelType>("Paper"));
}

TEST_CASE("friction terms: W . theta == friction_torque for every model and term set",
          "[observe][friction][terms]") {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> par(-3.0, 3.0), vel(-1.0, 1.0), temp(15.0, 50.0);
  for (FrictionModelType type : kAll) {
    for (int bits = 0; bits < 8; ++bits) {
      const FrictionTerms terms{(bits & 1) != 0, (bits & 2) != 0, (bits & 4) != 0};
      const bool offset = bits % 3 == 0;
      const int m = friction_parameter_count(type, terms, offset);
      REQUIRE(friction_parameter_names(type, terms, offset).size() == static_cast<std::size_t>(m));
      Eigen::VectorXd row(m), theta(m);
      for (int trial = 0; trial < 50; ++trial) {
        for (int i = 0; i < m; ++i) theta[i] = par(rng);
        JointFrictionParameters shape;
        shape.positive.stribeck_velocity = 0.01 + 0.1 * std::abs(par(rng));
        shape.negative.stribeck_velocity = 0.01 + 0.1 * std::abs(par(rng));
        shape.positive.stribeck_exponent = 0.5 + std::abs(par(rng));
        shape.negative.stribeck_exponent = 0.5 + std::abs(par(rng));
        shape.reference_temperature = temp(rng);
        const JointFrictionParameters p = friction_parameters(type, terms, theta, offset, shape);
        CHECK(friction_theta(type, terms, p, offset) == theta);
        for (Region region : kRegions) {
          for (double s : {-1.0, 0.0, 1.0}) {
            FrictionInput in;
            in.region = region;
            in.dq = region == Region::kSlip ? vel(rng) : 1e-4 * vel(rng);
            in.hold_sign = s;
            in.temperature = trial % 5 == 0 ? std::nan("") : temp(rng);
            in.load_torque = 40.0 * par(rng);
            friction_regressor(type, terms, offset, shape, in, row);
            INFO("model " << to_string(type) << " terms " << bits << " region "
                          << static_cast<int>(region) << " s " << s);
            CHECK(row.dot(theta) ==
                  Approx(friction_torque(type, terms, p, offset, in)).margin(1e-10));
          }
        }
      }
    }
  }
}

TEST_CASE("friction terms: closed-form values of the Stribeck curve, temperature and load",
          "[observe][friction][terms]") {
  JointFrictionParameters p;
  p.positive.coulomb = 2.0;
  p.positive.static_friction = 3.0;
  p.positive.viscous = {0.0, 0.0, 1.5};
  p.positive.stribeck_velocity = 0.05;
  p.positive.stribeck_exponent = 2.0;
  p.positive.temperature.coulomb = -0.04;  // N·m per °C
  p.positive.temperature.viscous = {0.0, 0.0, -0.03};
  p.positive.load = 0.01;
  p.reference_temperature = 30.0;
  const FrictionTerms all{true, true, true};
  FrictionInput in;
  in.region = Region::kSlip;
  // Stribeck only: at dq -> 0+ the static friction, at dq = v_s the curve is 1/e of the way down.
  in.dq = 1e-9;
  CHECK(friction_torque(FrictionModelType::kOdd, FrictionTerms{true, false, false}, p, false, in) ==
        Approx(3.0).epsilon(1e-6));
  in.dq = -0.05;
  CHECK(friction_torque(FrictionModelType::kOdd, FrictionTerms{true, false, false}, p, false, in) ==
        Approx(-(2.0 + 1.0 / std::exp(1.0)) - 1.5 * 0.05));
  // All terms at 40 °C with 100 N·m transmitted, fast (no Stribeck left): Coulomb 2 - 0.4 + 1,
  // viscous (1.5 - 0.3) * dq.
  in.dq = 2.0;
  in.temperature = 40.0;
  in.load_torque = -100.0;
  CHECK(friction_torque(FrictionModelType::kOdd, all, p, false, in) ==
        Approx(2.6 + 1.2 * 2.0).epsilon(1e-9));
  // Without the terms the same parameters are the base model.
  CHECK(friction_torque(FrictionModelType::kOdd, FrictionTerms{}, p, false, in) ==
        Approx(2.0 + 3.0));
  // A NaN temperature is the reference temperature.
  in.temperature = std::nan("");
  CHECK(friction_torque(FrictionModelType::kOdd, all, p, false, in) ==
        Approx(3.0 + 3.0).epsilon(1e-9));
  // Stick with load: tau_c(T, tau_l) along the holding sign.
  in.region = Region::kStick;
  in.hold_sign = -1.0;
  CHECK(friction_torque(FrictionModelType::kOdd, all, p, false, in) == Approx(-3.0));
}

TEST_CASE("friction terms: parse_friction_terms", "[observe][friction][terms]") {
  CHECK_FALSE(parse_friction_terms("").any());
  CHECK_FALSE(parse_friction_terms("none").any());
  const FrictionTerms t = parse_friction_terms("load,stribeck");
  CHECK(t.load);
  CHECK(t.stribeck);
  CHECK_FALSE(t.temperature);
  CHECK(friction_term_names(parse_friction_terms("temperature,load,stribeck")) ==
        std::vector<std::string>{"stribeck", "temperature", "load"});
  CHECK_THROWS_WITH(parse_friction_terms("stribek"), Catch::Contains("unknown term 'stribek'"));
  CHECK_THROWS_WITH(parse_friction_terms("load,load"), Catch::Contains("twice"));
  CHECK_THROWS(parse_friction_terms("load,"));
}
