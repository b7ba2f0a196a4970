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
