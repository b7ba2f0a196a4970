// The criterion's regressors against the model's dynamics (identities, not tolerances of a fit):
// the rigid-body base columns times the base parameters are M q'' + C q' + g; the payload columns
// times a payload's parameters are the torque that payload adds; the criterion's bookkeeping.

#include <catch2/catch.hpp>
#include <random>

#include "ident/dynamics/base_parameters.hpp"
#include "ident/excite/payload_torque.hpp"
#include "ident/excite/information.hpp"
#include "ident/model/dynamics.hpp"
#include "ident/model/payload_regressor.hpp"

using namespace ident;
using namespace ident::excite;

namespace {
std::string model_path(const char* name) {
  return std::string(IDENT_SOURCE_DIR) + "/models/" + name + "/robot.yaml";
}
Eigen::VectorXd torque(const RobotModel& m, const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                       const Eigen::VectorXd& ddq) {
  DynamicsWorkspace ws(m);
  compute_mass_matrix(m, ws, q);
  compute_gravity(m, ws, q);
  compute_coriolis(m, ws, q, dq);
  return ws.M * ddq + ws.c + ws.g;
}
}  // namespace

TEST_CASE("Dynamics columns are ident/dynamics' base regressor: Ybar (beta / U) = S^-1 tau",
          "[excite][regressor]") {
  // The criterion's `dynamics` columns, scaled by S^-1 and U, times the base parameters
  // beta = K pi_URDF of ident/dynamics (divided by the units) are the model's inverse dynamics
  // over the torque noise: the wiring of the regressor, its base set and the scaling at once.
  for (const char* name : {"ur10e", "panda"}) {
    const RobotModel m = RobotModel::load(model_path(name));
    const int n = m.dof();
    InformationOptions o;
    o.velocity_limit = Eigen::VectorXd::Constant(n, 2.0);
    InformationModel info(m, ParameterSet{false, false, true}, o);
    const BaseParameters base = compute_base_parameters(m);
    INFO(name);
    REQUIRE(info.columns() == base.rank);
    const Eigen::VectorXd beta = base.K * m.inertial_parameters();
    Eigen::VectorXd sigma(n);
    for (int j = 0; j < n; ++j)
      sigma[j] = o.noise * m.drives()[static_cast<std::size_t>(j)].torque_limit.value_or(100.0);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1.5, 1.5);
    Eigen::MatrixXd Y(n, info.columns());
    for (int trial = 0; trial < 5; ++trial) {
      Eigen::VectorXd q = Eigen::VectorXd::NullaryExpr(n, [&] { return u(rng); });
      Eigen::VectorXd dq = Eigen::VectorXd::NullaryExpr(n, [&] { return u(rng); });
      Eigen::VectorXd ddq = Eigen::VectorXd::NullaryExpr(n, [&] { return 2 * u(rng); });
      info.regressor(q, dq, ddq, nullptr, nullptr, Y);
      const Eigen::VectorXd lhs = Y * beta.cwiseQuotient(info.units());
      const Eigen::VectorXd rhs = torque(m, q, dq, ddq).cwiseQuotient(sigma);
      INFO("trial " << trial);
      // Both sides are exact (recursions, no differences): rounding only.
      CHECK((lhs - rhs).cwiseAbs().maxCoeff() < 1e-8 * (1.0 + rhs.cwiseAbs().maxCoeff()));
    }
  }
}

TEST_CASE("Payload torque columns give the torque a payload adds", "[excite][regressor]") {
  const RobotModel m = RobotModel::load(model_path("ur10e"));
  const int n = m.dof();
  const Eigen::Vector3d com(0.02, -0.03, 0.08);
  Eigen::Matrix3d Ic = Eigen::Vector3d(0.02, 0.03, 0.015).asDiagonal();
  Ic(0, 1) = Ic(1, 0) = 0.002;
  const RobotModel mp = m.with_payload(4.0, com, Ic);
  const Eigen::Matrix<double, 10, 1> pi = payload_parameters(4.0, com, Ic);
  PayloadTorqueRegressor reg(m);
  Eigen::MatrixXd Y(n, 10);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd q = Eigen::VectorXd::NullaryExpr(n, [&] { return u(rng); });
    Eigen::VectorXd dq = Eigen::VectorXd::NullaryExpr(n, [&] { return u(rng); });
    Eigen::VectorXd ddq = Eigen::VectorXd::NullaryExpr(n, [&] { return 2 * u(rng); });
    reg.compute(q, dq, ddq, Y);
    const Eigen::VectorXd d = torque(mp, q, dq, ddq) - torque(m, q, dq, ddq);
    CHECK((Y * pi - d).cwiseAbs().maxCoeff() < 1e-6 * (1.0 + d.cwiseAbs().maxCoeff()));
  }
}

TEST_CASE("Base set: the payload is not separable from the last link, friction columns kept",
          "[excite][regressor]") {
  const RobotModel m = RobotModel::load(model_path("panda"));
  InformationOptions o;
  o.velocity_limit = Eigen::VectorXd::Constant(7, 2.0);
  InformationModel payload(m, ParameterSet{false, true, false}, o);
  CHECK(payload.columns() == 10);  // a payload alone: every column identifiable
  InformationModel both(m, ParameterSet{true, true, true}, o);
  const int friction = 35;
  // The rigid-body base set of a 7-joint arm with armatures is far below 11 n = 77, and adding
  // the payload (the same columns as link 7, in its frame) adds nothing.
  InformationModel dyn(m, ParameterSet{false, false, true}, o);
  CHECK(dyn.columns() < 77);
  CHECK(dyn.columns() > 30);
  CHECK(both.columns() == friction + dyn.columns());
  InformationModel payload_dyn(m, ParameterSet{false, true, true}, o);
  CHECK(payload_dyn.columns() == dyn.columns());
}

TEST_CASE("Parameter set parsing", "[excite][regressor]") {
  ParameterSet s;
  CHECK(parse_parameter_set("friction,dynamics", s));
  CHECK((s.friction && !s.payload && s.dynamics));
  CHECK(to_string(s) == "friction,dynamics");
  CHECK_FALSE(parse_parameter_set("friction,inertia", s));
  CHECK_FALSE(parse_parameter_set("", s));
}
