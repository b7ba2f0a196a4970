// The payload regressor against the model itself with the payload written into the URDF:
// the difference of every dynamic term with and without the payload link must be the regressor
// times the payload's parameters.

#include <catch2/catch.hpp>

#include <fstream>
#include <random>

#include "../support/paths.hpp"
#include "ident/model/payload_regressor.hpp"

using namespace ident;
using Eigen::VectorXd;

namespace {

/// A copy of models/<name> whose tip link carries a payload link (fixed joint, at its origin).
std::string with_payload(const std::string& name, const std::string& urdf_file,
                         const std::string& tip, double m, const Eigen::Vector3d& c,
                         const Eigen::Matrix3d& ic, const std::string& rpy) {
  const auto dir = test::scratch_dir("payload_" + name);
  std::ifstream in(test::source_path("models/" + name + "/" + urdf_file));
  std::string urdf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  char buf[1024];
  std::snprintf(
      buf, sizeof buf,
      R"(<joint name="payload_joint" type="fixed"><parent link="%s"/><child link="payload"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="payload"><inertial><origin xyz="%.17g %.17g %.17g" rpy="%s"/><mass value="%.17g"/>
  <inertia ixx="%.17g" iyy="%.17g" izz="%.17g" ixy="%.17g" ixz="%.17g" iyz="%.17g"/></inertial></link>
</robot>)",
      tip.c_str(), c.x(), c.y(), c.z(), rpy.c_str(), m, ic(0, 0), ic(1, 1), ic(2, 2), ic(0, 1),
      ic(0, 2), ic(1, 2));
  urdf.replace(urdf.rfind("</robot>"), 8, buf);
  std::ofstream(dir / urdf_file) << urdf;
  std::ifstream yin(test::source_path("models/" + name + "/robot.yaml"));
  std::ofstream(dir / "robot.yaml") << yin.rdbuf();
  return (dir / "robot.yaml").string();
}

}  // namespace

TEST_CASE("payload regressor = dynamics with the payload minus dynamics without",
          "[model][payload]") {
  struct Case {
    const char* name;
    const char* urdf;
    const char* tip;
  };
  for (const Case cs :
       {Case{"ur10e", "ur10e.urdf", "flange"}, Case{"panda", "panda.urdf", "panda_flange"},
        Case{"planar2", "planar2.urdf", "tip"}}) {
    INFO(cs.name);
    const double m = 2.7;
    const Eigen::Vector3d c(0.03, -0.04, 0.11);
    Eigen::Matrix3d ic;
    ic << 0.011, 0.0012, -0.0007, 0.0012, 0.014, 0.0009, -0.0007, 0.0009, 0.008;
    // The URDF gives the inertia in the inertial frame rotated by rpy; the payload's tensor in tip
    // axes is then R ic R^T. Use a rotation to exercise it.
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    const RobotModel plain =
        RobotModel::load(test::source_path(std::string("models/") + cs.name + "/robot.yaml"));
    const RobotModel loaded =
        RobotModel::load(with_payload(cs.name, cs.urdf, cs.tip, m, c, ic, "0.1 -0.2 0.3"));
    const auto pi = payload_parameters(m, c, R * ic * R.transpose());
    CHECK((payload_inertia_about_com(pi) - R * ic * R.transpose()).norm() < 1e-15);

    // RobotModel::with_payload folds the same payload in without touching the URDF.
    const RobotModel folded = plain.with_payload(m, c, R * ic * R.transpose());
    DynamicsWorkspace wf(folded);
    DynamicsWorkspace wp(plain), wl(loaded);
    PayloadRegressor reg(plain.dof());
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-2.5, 2.5);
    for (int trial = 0; trial < 20; ++trial) {
      VectorXd q(plain.dof()), dq(plain.dof());
      for (int j = 0; j < plain.dof(); ++j) {
        q[j] = u(rng);
        dq[j] = u(rng);
      }
      compute_dynamics(plain, wp, q, dq);
      compute_dynamics(loaded, wl, q, dq);
      compute_payload_regressor(plain, wp, q, dq, reg);
      compute_dynamics(folded, wf, q, dq);
      CHECK((wf.M - wl.M).norm() <= 1e-12 * wl.M.norm());
      CHECK((wf.g - wl.g).norm() <= 1e-12 * (1.0 + wl.g.norm()));
      CHECK((wf.c - wl.c).norm() <= 1e-12 * (1.0 + wl.c.norm()));
      const double scale = 1.0 + wl.g.norm() + wl.p.norm() + wl.ct.norm();
      CHECK((reg.Yg * pi.head<4>() - (wl.g - wp.g)).norm() <= 1e-12 * scale);
      CHECK((reg.P * pi - (wl.p - wp.p)).norm() <= 1e-12 * scale);
      CHECK((reg.Ct * pi - (wl.ct - wp.ct)).norm() <= 1e-12 * scale);
      // M_pi dq from KDL's mass matrices, independently of our momentum recursion.
      CHECK((reg.P * pi - (wl.M - wp.M) * dq).norm() <= 1e-11 * scale);
    }
  }
}
