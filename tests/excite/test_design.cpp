// Excitation design end to end: every limit at every row (checked here independently of
// check_limits, with the model's own inverse dynamics), rest at both ends, breakaways for
// friction, designed >= random, determinism, impossible limits, and --check on logs.

#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

#include "ident/core/error.hpp"
#include "ident/excite/design.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/model/dynamics.hpp"

using namespace ident;
using namespace ident::excite;

namespace {
std::string model_path(const std::string& name) {
  return std::string(IDENT_SOURCE_DIR) + "/models/" + name + "/robot.yaml";
}

DesignOptions quick(double duration) {
  DesignOptions d;
  d.duration = duration;
  d.starts = 2;
  d.max_evaluations = 15;
  d.grid = 60;
  d.rate = 250.0;
  return d;
}

// Every row against the URDF limits minus the margin, the velocity and acceleration limits and
// the torque limit, with tau = M q'' + C q' + g from dynamics.hpp.
void require_within_limits(const RobotModel& m, const LimitOptions& lo,
                           const TrajectorySamples& s) {
  const int n = m.dof();
  DynamicsWorkspace ws(m);
  for (Eigen::Index k = 0; k < s.size(); ++k) {
    compute_mass_matrix(m, ws, s.q.col(k));
    compute_gravity(m, ws, s.q.col(k));
    compute_coriolis(m, ws, s.q.col(k), s.dq.col(k));
    const Eigen::VectorXd tau = ws.M * s.ddq.col(k) + ws.c + ws.g;
    for (int j = 0; j < n; ++j) {
      const BodyInfo& b = m.bodies()[static_cast<std::size_t>(j)];
      INFO("row " << k << " joint " << j + 1);
      REQUIRE(s.q(j, k) <= *b.upper - lo.margin + 1e-9);
      REQUIRE(s.q(j, k) >= *b.lower + lo.margin - 1e-9);
      REQUIRE(std::abs(s.dq(j, k)) <= *b.velocity_limit + 1e-9);
      REQUIRE(std::abs(s.ddq(j, k)) <= lo.acceleration[0] + 1e-9);
      REQUIRE(std::abs(tau[j]) <= *m.drives()[static_cast<std::size_t>(j)].torque_limit + 1e-9);
    }
  }
}

void require_rest_at_start(const Limits& L, const TrajectorySamples& s) {
  for (Eigen::Index k : {Eigen::Index{0}, s.size() - 1}) {
    CHECK((s.q.col(k) - L.start).cwiseAbs().maxCoeff() < 1e-9);
    CHECK(s.dq.col(k).cwiseAbs().maxCoeff() < 1e-9);
    CHECK(s.ddq.col(k).cwiseAbs().maxCoeff() < 1e-9);
  }
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = std::string(IDENT_BINARY_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST_CASE("Designed trajectories respect every limit at every row and rest at the start pose",
          "[excite][design]") {
  for (const std::string name : {"ur10e", "panda"}) {
    INFO(name);
    const RobotModel m = RobotModel::load(model_path(name));
    const LimitOptions lo;
    const Limits L = make_limits(m, lo);
    InformationOptions io;
    io.velocity_limit = L.velocity;
    InformationModel info(m, ParameterSet{false, true, false}, io);
    const DesignOptions d = quick(20.0);
    const DesignResult r = design_excitation(m, L, info, d);
    const TrajectorySamples s = sample(r.trajectory, d.rate);
    require_within_limits(m, lo, s);
    require_rest_at_start(L, s);
    CHECK(r.use.ok());
    // The optimizer starts from the random starts: it can only improve on the best of them.
    CHECK(r.report.log_det >= r.random_report.log_det);
    CHECK(r.report.unidentified.empty());
  }
}

TEST_CASE("Friction designs rest before moves: >= 10 breakaways per joint in both directions",
          "[excite][design]") {
  const RobotModel m = RobotModel::load(model_path("panda"));
  const LimitOptions lo;
  const Limits L = make_limits(m, lo);
  InformationOptions io;
  io.velocity_limit = L.velocity;
  InformationModel info(m, ParameterSet{true, false, false}, io);
  const DesignOptions d = quick(60.0);
  const DesignResult r = design_excitation(m, L, info, d);
  const TrajectorySamples s = sample(r.trajectory, d.rate);
  require_within_limits(m, lo, s);
  require_rest_at_start(L, s);
  REQUIRE(r.report.breakaways.size() == 7);
  for (int b : r.report.breakaways) CHECK(b >= 10);
  CHECK(r.report.unidentified.empty());
  // Breakaways in both directions, per joint.
  const FrictionStates st = friction_states(s.t, s.dq, io);
  for (int j = 0; j < 7; ++j) {
    int up = 0, down = 0;
    for (Eigen::Index k = 0; k < s.size(); ++k) {
      if (st.region[static_cast<std::size_t>(k * 7 + j)] != Region::kBreakaway) continue;
      if (st.hold(j, k) > 0) ++up;
      if (st.hold(j, k) < 0) ++down;
    }
    CHECK(up > 0);
    CHECK(down > 0);
  }
}

TEST_CASE("A Fourier motion alone has no breakaway event", "[excite][design]") {
  const RobotModel m = RobotModel::load(model_path("ur10e"));
  const Limits L = make_limits(m, LimitOptions{});
  InformationOptions io;
  io.velocity_limit = L.velocity;
  InformationModel info(m, ParameterSet{true, false, false}, io);
  Excitation e;
  e.fourier.base_frequency = 0.1;
  e.fourier.start = L.start;
  e.fourier.a = Eigen::MatrixXd::Zero(6, 3);
  e.fourier.b = e.fourier.a;
  e.fourier.a.col(0).setConstant(1.0);   // dq = cos wt - cos 3wt: below 0.01 rad/s for 0.08 s
  e.fourier.a.col(2).setConstant(-1.0);  // on each side of a period boundary (< 0.2 s)
  e.periods = 2;
  e.duration = 20.0;
  const InformationReport r = info.score(sample(e, 200.0));
  // No rest of 0.2 s anywhere: no breakaway event, which the static friction estimate needs
  // (the regions still call the few samples around a reversal breakaway, as the fit does).
  REQUIRE(r.breakaways.size() == 6);
  for (int b : r.breakaways) CHECK(b == 0);
}

TEST_CASE("Designs are deterministic for a seed and differ between seeds", "[excite][design]") {
  const RobotModel m = RobotModel::load(model_path("ur10e"));
  const Limits L = make_limits(m, LimitOptions{});
  InformationOptions io;
  io.velocity_limit = L.velocity;
  InformationModel info(m, ParameterSet{false, true, false}, io);
  DesignOptions d = quick(20.0);
  d.starts = 1;
  d.max_evaluations = 8;
  const DesignResult a = design_excitation(m, L, info, d);
  const DesignResult b = design_excitation(m, L, info, d);
  CHECK(a.trajectory.fourier.a == b.trajectory.fourier.a);
  CHECK(a.trajectory.fourier.b == b.trajectory.fourier.b);
  d.seed = 2;
  const DesignResult c = design_excitation(m, L, info, d);
  CHECK(a.trajectory.fourier.a != c.trajectory.fourier.a);
}

TEST_CASE("Impossible limits: one-line errors naming the joint and the limit", "[excite][design]") {
  const RobotModel ur = RobotModel::load(model_path("ur10e"));
  LimitOptions lo;
  lo.margin = 3.2;  // the elbow's range is [-pi, pi]
  try {
    (void)make_limits(ur, lo);
    FAIL("no error");
  } catch (const InputError& e) {
    const std::string what = e.what();
    CHECK(what.find("elbow_joint") != std::string::npos);
    CHECK(what.find("margin") != std::string::npos);
    CHECK(what.find('\n') == std::string::npos);
  }
  // A torque limit below gravity at the start pose (the UR10e's shoulder lift holds the
  // horizontal arm at the middle of its range).
  std::ifstream in(model_path("ur10e"));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const auto at = text.find("shoulder_lift_joint");
  REQUIRE(at != std::string::npos);
  const auto lim = text.find("torque_limit: 330", at);
  text.replace(lim, 17, "torque_limit: 20");
  text.replace(text.find("urdf: ur10e.urdf"), 16,
               "urdf: " + std::string(IDENT_SOURCE_DIR) + "/models/ur10e/ur10e.urdf");
  const std::string path = write_temp("excite_weak_shoulder.robot.yaml", text);
  const RobotModel weak = RobotModel::load(path);
  try {
    (void)make_limits(weak, LimitOptions{});
    FAIL("no error");
  } catch (const InputError& e) {
    const std::string what = e.what();
    CHECK(what.find("shoulder_lift_joint") != std::string::npos);
    CHECK(what.find("torque_limit 20") != std::string::npos);
    CHECK(what.find("gravity") != std::string::npos);
  }
  std::remove(path.c_str());
}

TEST_CASE(
    "check mode scores a shipped log: the friction dataset identifies every friction parameter",
    "[excite][design]") {
  const RobotModel m = RobotModel::load(model_path("ur10e"));
  LogOptions lopt;
  lopt.n_joints = m.dof();
  lopt.current_gain = m.current_gains();
  const Log log = read_log(std::string(IDENT_SOURCE_DIR) + "/datasets/ur10e_friction.csv", lopt);
  InformationOptions io;
  io.velocity_limit = Eigen::VectorXd::Constant(6, 2.0);
  InformationModel info(m, ParameterSet{true, false, false}, io);
  const InformationReport r = info.score(log);
  CHECK(r.unidentified.empty());
  CHECK(std::isfinite(r.log_det));
  for (int b : r.breakaways) CHECK(b >= 1);
  for (Eigen::Index i = 0; i < r.stddev.size(); ++i) CHECK(r.stddev[i] > 0.0);
}

TEST_CASE("The optimizer's gradients match finite differences", "[excite][design]") {
  const RobotModel m = RobotModel::load(model_path("panda"));
  const Limits L = make_limits(m, LimitOptions{});
  InformationOptions io;
  io.velocity_limit = L.velocity;
  // Payload and rigid-body columns: smooth in the coefficients. (Friction columns jump where a
  // sample crosses the deadband or changes direction: there a difference quotient sees the jump
  // and the analytic gradient, rightly, does not.)
  InformationModel info(m, ParameterSet{false, true, true}, io);
  FourierTrajectory shape;
  shape.base_frequency = 0.1;
  shape.start = L.start;
  shape.a = Eigen::MatrixXd::Zero(7, 4);
  shape.b = shape.a;
  const int nx = 7 * fourier_free_count(4);
  std::mt19937 rng(9);
  std::normal_distribution<double> g(0.0, 0.1);
  const Eigen::VectorXd x = Eigen::VectorXd::NullaryExpr(nx, [&] { return g(rng); });
  const ProblemEvaluation e = evaluate_design_problem(m, L, info, shape, 30, 0.97, x);
  REQUIRE(std::isfinite(e.value));
  const double h = 1e-6;
  for (int i = 0; i < nx; i += 5) {
    Eigen::VectorXd xp = x;
    xp[i] += h;
    const ProblemEvaluation ep = evaluate_design_problem(m, L, info, shape, 30, 0.97, xp);
    INFO("coefficient " << i);
    // Forward differences of the objective: O(h) truncation; the analytic one uses forward
    // differences of the regressor inside (1e-6 steps): agreement to ~1e-3 relative, or 1e-4
    // of the largest gradient entry for the small ones.
    const double fd = (ep.value - e.value) / h;
    CHECK(e.gradient[i] ==
          Approx(fd).epsilon(2e-3).margin(1e-4 * e.gradient.cwiseAbs().maxCoeff()));
    const Eigen::VectorXd cfd = (ep.constraints - e.constraints) / h;
    CHECK((cfd - e.jacobian.col(i)).cwiseAbs().maxCoeff() <
          1e-3 * (1.0 + e.jacobian.col(i).cwiseAbs().maxCoeff()));
  }
}
