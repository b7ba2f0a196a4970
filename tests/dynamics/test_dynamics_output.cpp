// The corrected URDF keeps every byte outside the chain's <inertial> elements, the corrected
// robot.yaml + URDF load with the ordinary reader and give back the identified parameters.

#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

#include "../support/paths.hpp"
#include "ident/dynamics/dynamics_output.hpp"
#include "ident/dynamics/pseudo_inertia.hpp"
#include "synthetic_log.hpp"

using namespace ident;
using Eigen::VectorXd;

namespace {

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

/// The text with every <inertial>...</inertial> element removed.
std::string without_inertials(std::string s) {
  for (std::size_t p = s.find("<inertial>"); p != std::string::npos; p = s.find("<inertial>")) {
    const std::size_t e = s.find("</inertial>", p);
    s.erase(p, e + 11 - p);
  }
  return s;
}

}  // namespace

TEST_CASE("replace_link_inertial edits one element and nothing else", "[dynamics][output]") {
  const std::string urdf =
      "<robot name=\"r\">\n  <!-- <link name=\"a\"> in a comment -->\n  <link name=\"a\">\n    "
      "<inertial>\n      <mass value=\"1\"/>\n"
      "    </inertial>\n    <visual/>\n  </link>\n  <link name=\"b\"/>\n</robot>\n";
  const std::string out =
      replace_link_inertial(urdf, "a", "<inertial><mass value=\"2\"/></inertial>", "x.urdf");
  CHECK(out ==
        "<robot name=\"r\">\n  <!-- <link name=\"a\"> in a comment -->\n  <link name=\"a\">\n    "
        "<inertial><mass value=\"2\"/></inertial>\n"
        "    <visual/>\n  </link>\n  <link name=\"b\"/>\n</robot>\n");
  const std::string inserted = replace_link_inertial(urdf, "b", "<inertial/>", "x.urdf");
  CHECK(inserted.find("<link name=\"b\">\n    <inertial/>\n  </link>") != std::string::npos);
  const std::string removed = replace_link_inertial(urdf, "a", "", "x.urdf");
  CHECK(removed.find("<inertial>") == std::string::npos);
  CHECK(removed.find("<visual/>") != std::string::npos);
  CHECK_THROWS_WITH(replace_link_inertial(urdf, "c", "", "x.urdf"),
                    Catch::Contains("x.urdf") && Catch::Contains("\"c\""));
}

TEST_CASE("corrected robot.yaml + URDF load and carry the identified parameters",
          "[dynamics][output]") {
  for (const char* name : {"models/ur10e/robot.yaml", "models/panda/robot.yaml"}) {
    INFO(name);
    const RobotModel nominal = RobotModel::load(test::source_path(name));
    const int n = nominal.dof();
    const VectorXd pi_true = test::perturbed_parameters(nominal, 5);
    test::SyntheticFriction fr{VectorXd::Constant(n, 2.0), VectorXd::Constant(n, 1.0)};
    const std::vector<Log> logs = {test::synthetic_log(nominal, pi_true, fr, 30.0, 200.0, 0.02, 9)};
    DynamicsFitOptions o;
    o.base.samples = 500;
    const DynamicsFitResult res = fit_dynamics(nominal, logs, o);
    const auto dir = test::scratch_dir("dynamics-output");
    DynamicsOutputInputs in;
    in.model = &nominal;
    in.fit = &res;
    in.urdf_file_name = "R2.urdf";
    const std::string urdf = format_corrected_urdf(in);
    write((dir / "R2.urdf").string(), urdf);
    write((dir / "R2.robot.yaml").string(), format_corrected_robot_yaml(in));
    const RobotModel corrected = RobotModel::load((dir / "R2.robot.yaml").string());
    const VectorXd back = corrected.inertial_parameters();
    for (int k = 0; k < n; ++k) {
      const Vector10d a = back.segment<10>(10 * k), b = res.corrected.pi.segment<10>(10 * k);
      CHECK((a - b).norm() <= 1e-8 * b.norm());
      CHECK(realizability_margin(a) > 0.0);
    }
    CHECK((back.tail(n) - res.corrected.pi.tail(n)).norm() <=
          1e-9 * (1.0 + res.corrected.pi.tail(n).norm()));
    // Everything but the inertials is the input's text, byte for byte.
    CHECK(without_inertials(urdf) == without_inertials(read(nominal.urdf_path())));
    CHECK(corrected.notes().size() == nominal.notes().size());
    const std::string base = format_base_parameter_yaml(in);
    CHECK(base.find("rank: " + std::to_string(res.base.rank)) != std::string::npos);
    CHECK(base.find("combination: \"" + res.base.names[0] + "\"") != std::string::npos);
  }
}
