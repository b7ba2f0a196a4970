// The simulator against physics: energy, stiction, the applied friction, the drive torque, the
// payload and the contact labels. Ideal sensors (no quantization, true velocity, no noise) where
// a test needs the true state; one physics step per sample where it needs MuJoCo's exact update.

#include <catch2/catch.hpp>

#include <fstream>

#include "../support/paths.hpp"
#include "ident/model/dynamics.hpp"
#include "ident/sim/simulator.hpp"

using namespace ident;
using namespace ident::sim;
using Eigen::VectorXd;

namespace {

SimOptions ideal(Excitation e, double duration) {
  SimOptions o;
  o.excitation = e;
  o.duration = duration;
  o.sensors.encoder_counts_per_rev = 0;
  o.sensors.velocity_filter_hz = 0;
  o.sensors.current_noise = 0;
  o.sensors.current_resolution = 0;
  o.truth_columns = true;
  return o;
}

/// Max over samples of |gain*i - (M qdd + C dq + g) - (tau_f + tau_c)| with qdd from the exact
/// Euler update qdd_k = (dq_{k+1} - dq_k) / dt_k, skipping samples where a joint sticks or breaks
/// (its velocity is set to zero there, outside the integrator).
double inverse_dynamics_gap(const RobotModel& model, const SimResult& r, std::size_t* used,
                            double* max_qdd = nullptr) {
  DynamicsWorkspace ws(model);
  const Log& log = r.log;
  double worst = 0.0;
  *used = 0;
  for (std::size_t k = 0; k + 1 < log.n_samples(); ++k) {
    const auto c = static_cast<Eigen::Index>(k);
    bool transition = false;
    for (int j = 0; j < model.dof(); ++j)
      transition = transition || log.dq(j, c) == 0.0 || log.dq(j, c + 1) == 0.0;
    if (transition) continue;
    const double dt = log.t[k + 1] - log.t[k];
    const VectorXd qdd = (log.dq.col(c + 1) - log.dq.col(c)) / dt;
    if (max_qdd) *max_qdd = std::max(*max_qdd, qdd.cwiseAbs().maxCoeff());
    compute_mass_matrix(model, ws, log.q.col(c));
    compute_coriolis(model, ws, log.q.col(c), log.dq.col(c));
    compute_gravity(model, ws, log.q.col(c));
    const VectorXd u = log.tau.col(c) - (ws.M * qdd + ws.c + ws.g);
    const double e = (u - r.tau_f.col(c) - r.tau_c.col(c)).cwiseAbs().maxCoeff();
    worst = std::max(worst, e);
    ++*used;
  }
  return worst;
}

}  // namespace

TEST_CASE("free motion without friction or control conserves energy (error O(h))",
          "[sim][energy]") {
  for (const char* m : {"planar2", "ur10e"}) {
    INFO(m);
    const RobotModel model =
        RobotModel::load(test::source_path(std::string("models/") + m + "/robot.yaml"));
    DynamicsWorkspace ws(model);
    double drift[2] = {0, 0};
    for (int pass = 0; pass < 2; ++pass) {
      SimOptions o = ideal(Excitation::kFourier, 0.5);
      o.friction_enabled = false;
      o.control_enabled = false;
      o.substeps = pass == 0 ? 4 : 8;
      o.initial_velocity = VectorXd::Constant(model.dof(), 1.0);
      const SimResult r = simulate(model, o);
      double e0 = 0;
      // Over the first 0.1 s, before the (chaotic) trajectories for different h drift apart.
      for (std::size_t k = 0; k < r.log.n_samples() && r.log.t[k] <= 0.1; ++k) {
        compute_momentum_terms(model, ws, r.log.q.col(static_cast<Eigen::Index>(k)),
                               r.log.dq.col(static_cast<Eigen::Index>(k)));
        const double e = ws.kinetic + ws.potential;
        if (k == 0) e0 = e;
        drift[pass] = std::max(drift[pass], std::abs(e - e0));
      }
    }
    const double scale = model.total_mass() * 9.81 * model.reach();
    INFO("max energy error " << drift[0] << " J at h = 0.25 ms, " << drift[1]
                             << " J at 0.125 ms; scale " << scale << " J");
    // MuJoCo's semi-implicit Euler has a first-order energy error: halving h halves it. A
    // dynamics inconsistency (our energy vs MuJoCo's motion) would not shrink with h.
    CHECK(drift[1] == Approx(0.5 * drift[0]).epsilon(0.1));
    CHECK(drift[1] < 1e-4 * scale);
  }
}

TEST_CASE("a stuck joint holds below its breakaway torque and breaks above it", "[sim][stiction]") {
  const RobotModel model = RobotModel::load(test::source_path("models/planar2/robot.yaml"));
  DynamicsWorkspace ws(model);
  const VectorXd q0 = (VectorXd(2) << 0.3, -0.5).finished();
  compute_gravity(model, ws, q0);
  const VectorXd g0 = ws.g;
  std::vector<JointFriction> truth(2);
  for (int j = 0; j < 2; ++j) {
    truth[static_cast<std::size_t>(j)].name = model.drives()[static_cast<std::size_t>(j)].name;
    truth[static_cast<std::size_t>(j)].positive = {0.7, 1.0, {0.0, 0.0, 0.5}, 0.0};
    truth[static_cast<std::size_t>(j)].negative = truth[static_cast<std::size_t>(j)].positive;
  }
  for (const double excess : {0.95, 1.05, -0.95, -1.05}) {
    INFO("drive torque on joint 2 = g2 + " << excess << " * tau_s");
    SimOptions o = ideal(Excitation::kFourier, 2.0);
    o.control_enabled = false;
    o.initial_pose = q0;
    o.friction = truth;
    o.drive_torque = g0 + VectorXd::Unit(2, 1) * excess * 1.0;
    const SimResult r = simulate(model, o);
    const double moved1 = (r.log.q.row(0).array() - q0[0]).abs().maxCoeff();
    const double moved2 = r.log.q(1, static_cast<Eigen::Index>(r.log.n_samples() - 1)) - q0[1];
    if (std::abs(excess) < 1.0) {
      // Both joints stay exactly where they are: the stick state is solved jointly.
      CHECK(moved1 == 0.0);
      CHECK(moved2 == 0.0);
      // The friction holding joint 2 equals what the drive and gravity leave over (u convention).
      CHECK(r.tau_f(1, 10) == Approx(excess).epsilon(1e-9));
    } else {
      CHECK(std::abs(moved2) > 0.01);
      CHECK((moved2 > 0) == (excess > 0));  // breaks away in the direction it is pushed
    }
  }
}

TEST_CASE("in slip the applied friction is the truth law", "[sim][friction]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  SimOptions o = ideal(Excitation::kFriction, 30.0);
  o.substeps = 1;  // the logged friction is then the one applied at the logged (true) velocity
  for (const bool stribeck : {false, true}) {
    o.stribeck = stribeck;
    o.friction_form = stribeck ? FrictionForm::kAsymmetric : FrictionForm::kOdd;
    const SimResult r = simulate(model, o);
    std::size_t slip_samples = 0;
    double worst = 0.0;
    for (std::size_t k = 0; k < r.log.n_samples(); ++k) {
      for (int j = 0; j < model.dof(); ++j) {
        const double v = r.log.dq(j, static_cast<Eigen::Index>(k));
        if (v == 0.0) continue;  // stuck
        ++slip_samples;
        worst = std::max(worst, std::abs(r.tau_f(j, static_cast<Eigen::Index>(k)) -
                                         r.friction[static_cast<std::size_t>(j)].slip(v)));
      }
    }
    INFO("stribeck " << stribeck << ", slip samples " << slip_samples);
    CHECK(slip_samples > r.log.n_samples());
    CHECK(worst <= 1e-12);
    CHECK(r.breakaway_events > 20);
  }
}

TEST_CASE(
    "the drive torque (current x gain) minus the rigid-body dynamics is the true friction + "
    "contact torque",
    "[sim][dynamics]") {
  for (const char* m : {"ur10e", "panda"}) {
    INFO(m);
    const RobotModel model =
        RobotModel::load(test::source_path(std::string("models/") + m + "/robot.yaml"));
    SimOptions o = ideal(Excitation::kCollision, 20.0);
    o.substeps = 1;
    o.random_pulses = 3;
    o.sensors.log_current = model.current_gains().allFinite();
    const SimResult r = simulate(model, o);
    std::size_t used = 0;
    double max_qdd = 0.0;
    const double gap = inverse_dynamics_gap(model, r, &used, &max_qdd);
    INFO("worst gap " << gap << " N·m over " << used << " samples, max |qdd| " << max_qdd);
    CHECK(used > r.log.n_samples() / 3);
    // The Euler update is exact, so what is left is (a) rounding of qdd = (dq_{k+1} - dq_k)/dt,
    // ~1e-16 |dq| / 1e-3 s * |M| < 1e-9 N·m, and (b) MuJoCo's storage of full inertia tensors,
    // measured in test_mujoco_crosscheck at <= 3e-8 kg·m² on the Panda (exact on diagonal tensors):
    // |dM| |qdd|.
    CHECK(gap < 1e-8 + 5e-8 * max_qdd);
  }
}

TEST_CASE("a simulated payload equals the same inertia added to the tip link in the URDF",
          "[sim][payload]") {
  const auto dir = test::scratch_dir("sim_payload");
  // URDF + robot.yaml of the UR10e-class arm with the payload as an extra link fixed to the flange.
  std::ifstream in(test::source_path("models/ur10e/ur10e.urdf"));
  std::string urdf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string extra = R"(
  <joint name="payload_joint" type="fixed"><parent link="flange"/><child link="payload"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="payload"><inertial><origin xyz="0.02 -0.03 0.08" rpy="0 0 0"/><mass value="3.5"/>
    <inertia ixx="0.012" iyy="0.015" izz="0.009" ixy="0.001" ixz="-0.0005" iyz="0.0008"/></inertial></link>
</robot>)";
  urdf.replace(urdf.rfind("</robot>"), 8, extra);
  std::ofstream(dir / "ur10e.urdf") << urdf;
  std::ifstream yin(test::source_path("models/ur10e/robot.yaml"));
  std::ofstream(dir / "robot.yaml") << yin.rdbuf();
  std::ofstream(dir / "robot.yaml", std::ios::app).flush();
  const RobotModel plain = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  const RobotModel loaded = RobotModel::load((dir / "robot.yaml").string());

  SimOptions o = ideal(Excitation::kCollision, 8.0);
  o.substeps = 1;
  Payload p;
  p.mass = 3.5;
  p.com = Eigen::Vector3d(0.02, -0.03, 0.08);
  p.inertia << 0.012, 0.001, -0.0005, 0.001, 0.015, 0.0008, -0.0005, 0.0008, 0.009;
  o.payload = p;
  const SimResult r = simulate(plain, o);
  std::size_t used = 0;
  CHECK(inverse_dynamics_gap(loaded, r, &used) <
        1e-7);  // the URDF with the payload explains the motion
  CHECK(used > r.log.n_samples() / 2);
  CHECK(inverse_dynamics_gap(plain, r, &used) > 1.0);  // the one without it does not
}

TEST_CASE("contact labels and truth line up with the forces applied", "[sim][contact]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  SimOptions o = ideal(Excitation::kCollision, 30.0);
  o.random_pulses = 4;
  const SimResult r = simulate(model, o);
  REQUIRE(r.contacts.size() == 4);
  const double period = 1.0 / o.rate;
  for (std::size_t k = 0; k < r.log.n_samples(); ++k) {
    const bool labelled = r.log.contact[k] > 0.5;
    const bool torque = r.tau_c.col(static_cast<Eigen::Index>(k)).cwiseAbs().maxCoeff() > 0.0;
    CHECK(labelled == torque);
    bool inside = false;
    for (const auto& c : r.contacts)
      inside = inside || (r.log.t[k] + period > c.onset && r.log.t[k] < c.end);
    CHECK(labelled == inside);
  }
  // The contact torque can only reach joints up to the touched body.
  for (const auto& c : r.contacts) {
    for (std::size_t k = 0; k < r.log.n_samples(); ++k) {
      if (r.log.t[k] < c.onset || r.log.t[k] > c.end) continue;
      for (int j = c.body; j < model.dof(); ++j)
        CHECK(r.tau_c(j, static_cast<Eigen::Index>(k)) == 0.0);
    }
  }
}

TEST_CASE("the same seed gives the same log, another seed another", "[sim][determinism]") {
  const RobotModel model = RobotModel::load(test::source_path("models/planar2/robot.yaml"));
  SimOptions o;
  o.duration = 5.0;
  o.sensors.timing_jitter = 1e-5;
  o.sensors.drop_probability = 0.01;
  const SimResult a = simulate(model, o), b = simulate(model, o);
  o.seed = 2;
  const SimResult c = simulate(model, o);
  CHECK(a.log.t == b.log.t);
  CHECK(a.log.tau == b.log.tau);
  CHECK(a.log.q == b.log.q);
  CHECK(a.log.t != c.log.t);
  CHECK(a.dropped_samples > 0);
  CHECK(!a.log.gaps.empty());
}

TEST_CASE("an obstacle hit through MuJoCo's contact model is labelled and its torque is in u",
          "[sim][contact][obstacle]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  SimOptions o = ideal(Excitation::kCollision, 10.0);
  o.substeps = 1;
  Obstacle ob;
  ob.at_time = 5.0;
  ob.radius = 0.05;
  o.obstacle = ob;
  const SimResult r = simulate(model, o);
  std::size_t hits = 0;
  for (const auto& c : r.contacts) hits += c.kind == "obstacle" ? 1 : 0;
  REQUIRE(hits >= 1);
  for (const auto& c : r.contacts) {
    CHECK(c.peak_force > 1.0);
    CHECK(c.body >= 1);
  }
  std::size_t labelled = 0;
  for (std::size_t k = 0; k < r.log.n_samples(); ++k) {
    const bool torque = r.tau_c.col(static_cast<Eigen::Index>(k)).cwiseAbs().maxCoeff() > 0.0;
    CHECK((r.log.contact[k] > 0.5) == torque);
    labelled += torque ? 1 : 0;
  }
  CHECK(labelled > 10);
  std::size_t used = 0;
  double max_qdd = 0.0;
  const double gap = inverse_dynamics_gap(model, r, &used, &max_qdd);
  CHECK(gap < 1e-8 + 5e-8 * max_qdd);
}
