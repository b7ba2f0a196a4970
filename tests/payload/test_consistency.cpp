// Physical consistency of a payload estimate: what passes, and what is reported in words.

#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <limits>

#include "ident/payload/consistency.hpp"

using namespace ident;

namespace {
/// Inertia of a solid box (kg, m) about its centre: always physical.
Eigen::Matrix3d box(double m, double a, double b, double c) {
  return Eigen::Vector3d(m * (b * b + c * c) / 12.0, m * (a * a + c * c) / 12.0,
                         m * (a * a + b * b) / 12.0)
      .asDiagonal();
}
}  // namespace

TEST_CASE("a rigid body passes every check", "[payload][consistency]") {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(-1.1, Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  const Eigen::Matrix3d I = R * box(2.0, 0.1, 0.2, 0.05) * R.transpose();
  const PhysicalCheck c = check_payload_consistency(2.0, Eigen::Vector3d(0.01, 0.0, 0.1), &I);
  CHECK(c.consistent);
  CHECK(c.violations.empty());
  CHECK(c.checked == std::vector<std::string>{"mass", "com", "inertia"});
  // A thin rod meets the triangle inequality with equality: still physical.
  const Eigen::Matrix3d rod = Eigen::Vector3d(0.0, 1.0 / 12.0, 1.0 / 12.0).asDiagonal();
  const Eigen::Matrix3d rod_eps = rod + 1e-6 * Eigen::Matrix3d::Identity();
  CHECK(check_payload_consistency(1.0, Eigen::Vector3d::Zero(), &rod_eps).consistent);
}

TEST_CASE("violations are reported, one sentence each", "[payload][consistency]") {
  const PhysicalCheck neg =
      check_payload_consistency(-0.02, Eigen::Vector3d(0.0, 0.0, 0.05), nullptr);
  REQUIRE_FALSE(neg.consistent);
  REQUIRE(neg.violations.size() == 1);
  CHECK(neg.violations[0] ==
        "mass -0.02 kg is not positive (no payload, or the fit absorbed a model error)");
  const PhysicalCheck far =
      check_payload_consistency(1.0, Eigen::Vector3d(0.3, 0.4, 0.3), nullptr, 0.5);
  REQUIRE(far.violations.size() == 1);
  CHECK(far.violations[0] ==
        "centre of mass 0.5831 m from the tip frame's origin, beyond the plausible radius 0.5 m");
  CHECK(check_payload_consistency(1.0, Eigen::Vector3d(0.3, 0.4, 0.3), nullptr, 0.6).consistent);
  const Eigen::Matrix3d indefinite = Eigen::Vector3d(0.01, 0.01, -0.001).asDiagonal();
  const PhysicalCheck pd = check_payload_consistency(1.0, Eigen::Vector3d::Zero(), &indefinite);
  // A negative principal moment always breaks the triangle inequality too (p0 + p1 < p1 <= p2).
  REQUIRE(pd.violations.size() == 2);
  CHECK(
      pd.violations[0].find("not positive definite (principal moments -0.001, 0.01, 0.01 kg·m²)") !=
      std::string::npos);
  CHECK(pd.violations[1].find("triangle inequality") != std::string::npos);
  const Eigen::Matrix3d tri = Eigen::Vector3d(0.01, 0.01, 0.03).asDiagonal();  // 0.01 + 0.01 < 0.03
  const PhysicalCheck t = check_payload_consistency(1.0, Eigen::Vector3d::Zero(), &tri);
  REQUIRE(t.violations.size() == 1);
  CHECK(t.violations[0].find("triangle inequality") != std::string::npos);
  Eigen::Matrix3d asym = box(1.0, 0.1, 0.1, 0.1);
  asym(0, 1) = 1e-3;
  CHECK(check_payload_consistency(1.0, Eigen::Vector3d::Zero(), &asym).violations.at(0) ==
        "inertia tensor is not symmetric");
}

TEST_CASE("unknown values are not checked", "[payload][consistency]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const PhysicalCheck c = check_payload_consistency(nan, Eigen::Vector3d(nan, 0.0, 0.0), nullptr);
  CHECK(c.consistent);
  CHECK(c.checked.empty());
}
