// Loading robot.yaml + URDF: what is accepted, what is folded, and every error by its message.

#include <catch2/catch.hpp>

#include <fstream>

#include "../support/paths.hpp"
#include "ident/core/error.hpp"
#include "ident/model/dynamics.hpp"
#include "ident/model/robot_model.hpp"

using namespace ident;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

void write(const std::filesystem::path& p, const std::string& text) { std::ofstream(p) << text; }

// A 2-joint arm whose second link is split in two by a fixed joint, with a side branch.
const char* kSplitUrdf = R"(<?xml version="1.0"?>
<robot name="split">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
  </joint>
  <link name="a">
    <inertial><origin xyz="0.2 0 0" rpy="0 0 0"/><mass value="1.0"/>
      <inertia ixx="0.001" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="a"/><child link="b1"/>
    <origin xyz="0.4 0 0" rpy="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
  </joint>
  <link name="b1">
    <inertial><origin xyz="0.1 0 0" rpy="0 0 0"/><mass value="0.5"/>
      <inertia ixx="0.0005" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="b_fixed" type="fixed">
    <parent link="b1"/><child link="b2"/>
    <origin xyz="0.2 0 0" rpy="0 0.4 0.2"/>
  </joint>
  <link name="b2">
    <inertial><origin xyz="0.05 0.01 0" rpy="0.1 0.2 0.3"/><mass value="0.7"/>
      <inertia ixx="0.0007" iyy="0.003" izz="0.0025" ixy="0.0001" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="sensor_mount" type="fixed">
    <parent link="a"/><child link="sensor"/>
    <origin xyz="0.1 0.05 0" rpy="0 0 0"/>
  </joint>
  <link name="sensor">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.2"/>
      <inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="tip_joint" type="fixed">
    <parent link="b2"/><child link="tip"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tip"/>
</robot>
)";

const char* kYaml = R"(format: ident-robot/1
urdf: arm.urdf
base_link: base
tip_link: tip
joints:
  - {name: j1, gear_ratio: 50, torque_constant: 0.2}
  - {name: j2, drive_gain: 7.5, armature: 0.01}
)";

struct Fixture {
  std::filesystem::path dir;
  explicit Fixture(const std::string& name, const std::string& yaml = kYaml,
                   const std::string& urdf = kSplitUrdf)
      : dir(test::scratch_dir(name)) {
    write(dir / "robot.yaml", yaml);
    write(dir / "arm.urdf", urdf);
  }
  [[nodiscard]] std::string yaml() const { return (dir / "robot.yaml").string(); }
  [[nodiscard]] std::string urdf() const { return (dir / "arm.urdf").string(); }
};

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  REQUIRE(pos != std::string::npos);
  return s.replace(pos, from.size(), to);
}

}  // namespace

TEST_CASE(
    "loads a chain, folds fixed joints and side branches, resolves the URDF beside robot.yaml",
    "[model][load]") {
  Fixture f("load_ok");
  const RobotModel m = RobotModel::load(f.yaml());
  REQUIRE(m.dof() == 2);
  CHECK(m.bodies()[0].link == "a");
  CHECK(m.bodies()[1].link == "b1");
  CHECK(m.bodies()[0].folded_links == std::vector<std::string>{"sensor"});
  CHECK(m.total_mass() == Approx(1.0 + 0.2 + 0.5 + 0.7));
  CHECK(m.drives()[0].current_gain().value() == Approx(10.0));
  CHECK(m.drives()[1].current_gain().value() == Approx(7.5));
  CHECK(m.armature()[1] == 0.01);
  CHECK(m.tip_offset().translation().norm() > 0.2);  // tip is two fixed joints beyond b1
  CHECK(m.urdf_path() == (f.dir / "arm.urdf").lexically_normal().string());
}

TEST_CASE("folding a fixed joint gives the same dynamics as the merged link", "[model][load]") {
  // Merge b1 and b2 by hand (independently of the loader): the composite inertia is computed
  // here with the parallel-axis theorem and written as a single link.
  Fixture split("fold_split");
  const RobotModel a = RobotModel::load(split.yaml());

  const Eigen::Isometry3d t_b1_b2 = Eigen::Translation3d(0.2, 0, 0) *
                                    Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(0.0, Eigen::Vector3d::UnitX());
  const Eigen::Isometry3d t_b2_in = Eigen::Translation3d(0.05, 0.01, 0) *
                                    Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX());
  Eigen::Matrix3d i2;
  i2 << 0.0007, 0.0001, 0, 0.0001, 0.003, 0, 0, 0, 0.0025;
  const Eigen::Isometry3d t = t_b1_b2 * t_b2_in;
  const Eigen::Vector3d c1(0.1, 0, 0), c2 = t.translation();
  const double m1 = 0.5, m2 = 0.7, mt = m1 + m2;
  const Eigen::Vector3d c = (m1 * c1 + m2 * c2) / mt;
  auto pa = [](double m, const Eigen::Vector3d& d) {
    return m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  };
  const Eigen::Matrix3d i1 = Eigen::Vector3d(0.0005, 0.002, 0.002).asDiagonal();
  const Eigen::Matrix3d ic =
      i1 + pa(m1, c1 - c) + t.linear() * i2 * t.linear().transpose() + pa(m2, c2 - c);

  auto num = [](double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return std::string(buf);
  };
  const std::string merged_link =
      "  <link name=\"b1\">\n    <inertial><origin xyz=\"" + num(c.x()) + " " + num(c.y()) + " " +
      num(c.z()) + "\" rpy=\"0 0 0\"/><mass value=\"" + num(mt) + "\"/>\n      <inertia ixx=\"" +
      num(ic(0, 0)) + "\" iyy=\"" + num(ic(1, 1)) + "\" izz=\"" + num(ic(2, 2)) + "\" ixy=\"" +
      num(ic(0, 1)) + "\" ixz=\"" + num(ic(0, 2)) + "\" iyz=\"" + num(ic(1, 2)) +
      "\"/></inertial>\n  </link>\n";
  std::string merged = kSplitUrdf;
  const auto from = merged.find("  <link name=\"b1\">");
  const auto to = merged.find("  <joint name=\"sensor_mount\"");
  merged.replace(from, to - from, merged_link);
  merged = replaced(merged, "<parent link=\"b2\"/><child link=\"tip\"/>",
                    "<parent link=\"b1\"/><child link=\"tip\"/>");
  Fixture one("fold_merged", kYaml, merged);
  const RobotModel b = RobotModel::load(one.yaml());

  DynamicsWorkspace wa(a), wb(b);
  const Eigen::VectorXd q = (Eigen::VectorXd(2) << 0.4, -1.1).finished();
  const Eigen::VectorXd dq = (Eigen::VectorXd(2) << 0.7, 1.3).finished();
  compute_dynamics(a, wa, q, dq);
  compute_dynamics(b, wb, q, dq);
  CHECK((wa.M - wb.M).norm() <= 1e-12 * wa.M.norm());
  CHECK((wa.c - wb.c).norm() <= 1e-12 * (1 + wa.c.norm()));
  CHECK((wa.g - wb.g).norm() <= 1e-12 * (1 + wa.g.norm()));
}

TEST_CASE("robot.yaml errors name the file, the place and the key", "[model][load][errors]") {
  struct Case {
    const char* name;
    std::string yaml;
    std::string message;  // must appear in the error
    std::string prefix;   // the error starts with robot.yaml's path and this
  };
  const std::vector<Case> cases = {
      {"unknown_key",
       replaced(kYaml, "  - {name: j1, gear_ratio: 50", "  - {name: j1, gear_ration: 50"),
       "key 'joints[0].gear_ration': unknown key", ":6:"},
      {"unknown_top_key", std::string(kYaml) + "colour: red\n", "key 'colour': unknown key",
       ":8:1:"},
      {"wrong_format", replaced(kYaml, "ident-robot/1", "ident-robot/2"),
       "key 'format': expected 'ident-robot/1'", ":1:"},
      {"missing_tip", replaced(kYaml, "tip_link: tip\n", ""), "key 'tip_link': missing", ":1:"},
      {"wrong_type", replaced(kYaml, "gear_ratio: 50", "gear_ratio: fifty"),
       "key 'joints[0].gear_ratio': expected a number, got 'fifty'", ":6:"},
      {"negative_ratio", replaced(kYaml, "gear_ratio: 50", "gear_ratio: -50"),
       "key 'joints[0].gear_ratio': must be positive", ":6:"},
      {"both_gains", replaced(kYaml, "drive_gain: 7.5", "drive_gain: 7.5, gear_ratio: 3"),
       "give either drive_gain or gear_ratio", ":7:"},
      {"name_mismatch", replaced(kYaml, "name: j2", "name: joint2"),
       "key 'joints[1].name': expected 'j2' (joint 2 of the chain", ":7:"},
      {"count_mismatch", replaced(kYaml, "  - {name: j2, drive_gain: 7.5, armature: 0.01}\n", ""),
       "key 'joints': lists 1 joints, but the chain base -> tip has 2 movable joints: j1, j2",
       ":6:"},
      {"missing_link", replaced(kYaml, "base_link: base", "base_link: bass"),
       "key 'base_link': no link 'bass'", ":3:"},
      {"not_connected", replaced(kYaml, "base_link: base", "base_link: sensor"),
       "reaches the root 'base' without passing base_link 'sensor'", ":4:"},
      {"gravity_size", replaced(kYaml, "tip_link: tip\n", "tip_link: tip\ngravity: [0, -9.81]\n"),
       "key 'gravity': expected a list of 3 numbers", ":5:"},
      {"yaml_syntax", replaced(kYaml, "  - {name: j1,", "  - {name: [j1,"), "YAML syntax error",
       ":"},
      {"missing_urdf", replaced(kYaml, "urdf: arm.urdf", "urdf: nowhere.urdf"),
       "key 'urdf': cannot open", ""},
  };
  for (const auto& c : cases) {
    INFO(c.name);
    Fixture f(std::string("yaml_") + c.name, c.yaml);
    try {
      (void)RobotModel::load(f.yaml());
      FAIL("no error");
    } catch (const InputError& e) {
      const std::string what = e.what();
      INFO(what);
      CHECK_THAT(what, StartsWith(f.yaml() + c.prefix));
      CHECK_THAT(what, Contains(c.message));
      CHECK(what.find('\n') == std::string::npos);
    }
  }
  CHECK_THROWS_WITH(RobotModel::load("/nonexistent/robot.yaml"),
                    "/nonexistent/robot.yaml: no such file");
}

TEST_CASE("URDF errors name the URDF and the link or joint", "[model][load][errors]") {
  struct Case {
    const char* name;
    std::string urdf;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"negative_mass", replaced(kSplitUrdf, "<mass value=\"0.5\"/>", "<mass value=\"-0.5\"/>"),
       "link 'b1': mass must be positive, got -0.5"},
      {"zero_mass", replaced(kSplitUrdf, "<mass value=\"0.5\"/>", "<mass value=\"0\"/>"),
       "link 'b1': mass must be positive, got 0"},
      {"not_psd", replaced(kSplitUrdf, "ixx=\"0.0005\"", "ixx=\"-0.0005\""),
       "link 'b1': inertia is not positive semi-definite"},
      {"bad_xml", replaced(kSplitUrdf, "</robot>", ""), "not a valid URDF"},
      {"missing_child", replaced(kSplitUrdf, "<child link=\"b1\"/>", "<child link=\"b9\"/>"),
       "not a valid URDF"},
      {"planar_joint",
       replaced(kSplitUrdf, "<joint name=\"j2\" type=\"revolute\">",
                "<joint name=\"j2\" type=\"planar\">"),
       "joint 'j2' on the chain base -> tip is planar"},
  };
  for (const auto& c : cases) {
    INFO(c.name);
    Fixture f(std::string("urdf_") + c.name, kYaml, c.urdf);
    try {
      (void)RobotModel::load(f.yaml());
      FAIL("no error");
    } catch (const InputError& e) {
      const std::string what = e.what();
      INFO(what);
      CHECK_THAT(what, StartsWith(f.urdf() + ": "));
      CHECK_THAT(what, Contains(c.message));
      CHECK(what.find('\n') == std::string::npos);
    }
  }
}

TEST_CASE("an inertia that violates the triangle inequality is used and reported",
          "[model][load]") {
  // Manufacturers' URDFs (the Kinova Gen3's, for one) carry such tensors: not physical, but
  // positive definite, so the dynamics work; the user hears about it.
  Fixture f("urdf_triangle", kYaml,
            replaced(kSplitUrdf, "ixx=\"0.0005\" iyy=\"0.002\" izz=\"0.002\"",
                     "ixx=\"0.0005\" iyy=\"0.002\" izz=\"0.01\""));
  const RobotModel m = RobotModel::load(f.yaml());
  REQUIRE(m.notes().size() == 1);
  CHECK_THAT(m.notes()[0], Contains("link 'b1': inertia violates the triangle inequality"));
}

TEST_CASE("a joint that moves no inertia is refused", "[model][load][errors]") {
  // j2's child carries all the mass beyond j2; with b1 and b2 massless M[2][2] = armature = 0.
  std::string urdf = replaced(
      kSplitUrdf,
      "<inertial><origin xyz=\"0.1 0 0\" rpy=\"0 0 0\"/><mass value=\"0.5\"/>\n      <inertia "
      "ixx=\"0.0005\" iyy=\"0.002\" izz=\"0.002\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>",
      "");
  urdf = replaced(urdf,
                  "<inertial><origin xyz=\"0.05 0.01 0\" rpy=\"0.1 0.2 0.3\"/><mass "
                  "value=\"0.7\"/>\n      <inertia ixx=\"0.0007\" iyy=\"0.003\" izz=\"0.0025\" "
                  "ixy=\"0.0001\" ixz=\"0\" iyz=\"0\"/></inertial>",
                  "");
  Fixture f("no_inertia", replaced(kYaml, ", armature: 0.01", ""), urdf);
  CHECK_THROWS_WITH(RobotModel::load(f.yaml()), Contains("joint 'j2' moves no inertia"));
}

TEST_CASE("every shipped model loads", "[model][load]") {
  for (const auto& path : test::all_robot_yamls()) {
    INFO(path);
    const RobotModel m = RobotModel::load(path);
    CHECK(m.dof() >= 2);
    CHECK(m.total_mass() > 0.0);
  }
}

TEST_CASE("require_current_gains names robot.yaml and the joint without a drive gain", "[model]") {
  const std::string with = test::source_path("models/planar2/robot.yaml");
  CHECK_NOTHROW(RobotModel::load(with).require_current_gains("log.csv has motor currents"));
  const std::string without = test::source_path("tests/corpus/robot/no_gains.yaml");
  const RobotModel m = RobotModel::load(without);
  CHECK_THROWS_MATCHES(
      m.require_current_gains("log.csv has motor currents"), InputError,
      Catch::Message(without + ":7:5: key 'joints[0]': joint 'joint1' has no drive gain (give "
                               "gear_ratio and torque_constant, or drive_gain, N·m/A): log.csv "
                               "has motor currents"));
}
