// `ident simulate --trajectory`: a designed trajectory read from traj.csv / traj.yaml and followed
// by the simulated controller; --duration honoured; bad trajectory files refused with the file,
// line and field (docs/simulator.md).

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <random>

#include "../cli/run.hpp"
#include "../support/paths.hpp"
#include "ident/core/error.hpp"
#include "ident/excite/excitation.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/model/dynamics.hpp"
#include "ident/sim/simulator.hpp"
#include "ident/sim/trajectory_file.hpp"

using namespace ident;
using Catch::Matchers::Contains;
using Eigen::VectorXd;

namespace {

RobotModel ur10e() { return RobotModel::load(test::source_path("models/ur10e/robot.yaml")); }

/// One 10 s period of a 3-harmonic Fourier motion about a bent UR10e pose (fixed seed), at rest
/// at both ends (excite/fourier.hpp), velocities up to about 1 rad/s.
excite::Excitation test_excitation() {
  excite::Excitation e;
  e.fourier.base_frequency = 0.1;
  e.fourier.start = (VectorXd(6) << 0.0, -1.2, 1.2, -1.5, -1.5, 0.0).finished();
  e.fourier.a.resize(6, 3);
  e.fourier.b.resize(6, 3);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 0.08);
  VectorXd x(6 * excite::fourier_free_count(3));
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = normal(rng);
  excite::fourier_from_free(x, e.fourier);
  e.periods = 1;
  e.duration = 10.0;
  return e;
}

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = (test::scratch_dir("traj_file") / name).string();
  std::ofstream(path) << text;
  return path;
}

std::string error_of(const std::string& path, const RobotModel& model) {
  try {
    (void)sim::read_trajectory_csv(path, model);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("a sampled trajectory interpolates its rows with continuous q, dq, ddq",
          "[sim][trajectory]") {
  const RobotModel model = ur10e();
  const excite::Excitation e = test_excitation();
  const excite::TrajectorySamples s = excite::sample(e, 500.0);
  const std::string csv = write_file("follow.csv", excite::format_trajectory_csv(s));
  const sim::Trajectory tr = sim::read_trajectory_csv(csv, model);
  CHECK(tr.duration() == Approx(10.0).margin(1e-9));
  CHECK(tr.dof() == 6);
  // Between the rows (500 Hz, h = 2 ms) the quintic Hermite's own error is of order
  // h^6 max|q^(6)| / 1e4 (< 1e-12 rad here). What remains is the rows' rounding to 9 significant
  // digits, delta <= 5e-10 |q| ~ 1.5e-9 rad, which the interpolant's coefficients (up to ~15 in
  // dq, ~60 in ddq) turn into about 15 delta / h ~ 1e-5 rad/s and 60 delta / h^2 ~ 2e-2 rad/s².
  VectorXd q(6), dq(6), ddq(6), qe(6), dqe(6), ddqe(6);
  double eq = 0, edq = 0, eddq = 0;
  for (double t = 0.0; t <= 10.0; t += 0.0007) {
    tr.eval(t, q, dq, ddq);
    e.evaluate(t, qe, dqe, ddqe);
    eq = std::max(eq, (q - qe).cwiseAbs().maxCoeff());
    edq = std::max(edq, (dq - dqe).cwiseAbs().maxCoeff());
    eddq = std::max(eddq, (ddq - ddqe).cwiseAbs().maxCoeff());
  }
  CHECK(eq < 1e-7);
  CHECK(edq < 3e-5);
  CHECK(eddq < 5e-2);
  // The closed form read back from traj.yaml is the same trajectory.
  const std::string yaml = write_file("follow.yaml", excite::format_trajectory_yaml(e, ""));
  const excite::Excitation back = excite::read_trajectory_yaml(yaml);
  for (double t : {0.0, 1.234, 5.0, 9.99}) {
    back.evaluate(t, q, dq, ddq);
    e.evaluate(t, qe, dqe, ddqe);
    CHECK((q - qe).cwiseAbs().maxCoeff() < 1e-10);
    CHECK((ddq - ddqe).cwiseAbs().maxCoeff() < 1e-9);
  }
}

TEST_CASE("the simulated controller follows traj.csv within its disturbance bound",
          "[sim][trajectory]") {
  const RobotModel model = ur10e();
  const excite::Excitation e = test_excitation();
  const excite::TrajectorySamples s = excite::sample(e, 500.0);
  const std::string csv = write_file("follow2.csv", excite::format_trajectory_csv(s));
  sim::SimOptions o;
  o.trajectory = sim::read_trajectory_csv(csv, model);
  o.truth_columns = true;
  o.sensors.log_current = false;
  const sim::SimResult r = sim::simulate(model, o);
  const Log& log = r.log;
  REQUIRE(log.n_samples() == 10001);  // 1 kHz over the file's 10 s, both ends
  CHECK(log.t.back() == Approx(10.0).margin(1e-9));

  // The controller (simulator.hpp) is tau_m = (1 + eps)(M a + c + g) at the desired state with
  // a = ddq_d + w^2 e + 2 zeta w e', e = q_d - q. Without friction feed-forward the joints see
  // the disturbance tau_f - eps (M ddq_d + c + g), so quasi-statically
  //   e ~= M^-1 (tau_f - eps tau_id) / ((1 + eps) w^2),
  // bounded per joint by b_j = sum_i |M^-1|_ji (|tau_f,i| + eps |tau_id,i|) / w^2 (maxima over
  // the run). The step response of the loop (zeta = 0.9) overshoots by < 0.2 %; 1.5 b_j leaves room
  // for M(q) and the disturbance changing along the way, plus one encoder count.
  const double w = 2.0 * M_PI * o.controller.bandwidth_hz, eps = o.controller.model_error;
  DynamicsWorkspace ws(model);
  VectorXd bound = VectorXd::Zero(6), err = VectorXd::Zero(6), q(6), dq(6), ddq(6);
  for (std::size_t k = 0; k < log.n_samples(); ++k) {
    e.evaluate(log.t[k], q, dq, ddq);
    compute_inverse_dynamics(model, ws, q, dq, ddq);
    const VectorXd tau_id = ws.tau;
    compute_mass_matrix(model, ws, q);
    const Eigen::MatrixXd m_inv = ws.M.inverse();
    const Eigen::Index kk = static_cast<Eigen::Index>(k);
    const VectorXd d = r.tau_f.col(kk).cwiseAbs() + eps * tau_id.cwiseAbs();
    bound = bound.cwiseMax(m_inv.cwiseAbs() * d / (w * w));
    err = err.cwiseMax((log.q.col(kk) - q).cwiseAbs());
    // The logged desired position is the file's motion.
    REQUIRE((log.q_des.col(kk) - q).cwiseAbs().maxCoeff() < 1e-5);
  }
  const double count = 2.0 * M_PI / o.sensors.encoder_counts_per_rev;
  const Eigen::MatrixXd range = s.q.rowwise().maxCoeff() - s.q.rowwise().minCoeff();
  for (int j = 0; j < 6; ++j) {
    INFO("joint " << j + 1 << ": max |q - q_traj| " << err[j] << " rad, bound " << bound[j]
                  << " rad, range " << range(j, 0) << " rad");
    CHECK(err[j] <= 1.5 * bound[j] + count);
    CHECK(err[j] > 0.05 * bound[j]);     // the bound is not loose by orders of magnitude
    CHECK(range(j, 0) > 10.0 * err[j]);  // and the motion is much larger than the error
  }
}

TEST_CASE("a bad traj.csv names the file, the line and the field", "[sim][trajectory]") {
  const RobotModel model = ur10e();
  const std::string head =
      "t,q1,q2,q3,q4,q5,q6,dq1,dq2,dq3,dq4,dq5,dq6,ddq1,ddq2,ddq3,ddq4,ddq5,ddq6\n";
  const std::string row0 = "0,0,-1,1,-1,-1,0,0,0,0,0,0,0,0,0,0,0,0,0\n";
  const std::string row1 = "0.002,0,-1,1,-1,-1,0,0,0,0,0,0,0,0,0,0,0,0,0\n";
  SECTION("joint count") {
    const std::string p =
        write_file("seven.csv",
                   "t,q1,q2,q3,q4,q5,q6,q7,dq1,dq2,dq3,dq4,dq5,dq6,dq7,ddq1,ddq2,ddq3,ddq4,ddq5,"
                   "ddq6,ddq7\n");
    CHECK_THAT(error_of(p, model),
               Contains(p + ":1: header has 7 joints (q1..q7), the robot has 6"));
  }
  SECTION("missing column") {
    const std::string p = write_file("nodq.csv", "t,q1,q2,q3,q4,q5,q6\n" + row0);
    CHECK_THAT(error_of(p, model), Contains(p + ":1: header has no column 'dq1'"));
  }
  SECTION("non-finite cell") {
    std::string bad = row1;
    bad.replace(bad.find(",0,0,0,0,0,0,0,0,0,0,0,0\n"), 2, ",nan");
    const std::string p = write_file("nan.csv", head + row0 + bad);
    CHECK_THAT(error_of(p, model),
               Contains(p + ":3: field 'dq1': expected a finite number, got 'nan'"));
  }
  SECTION("rate: time not increasing, rows too far apart") {
    const std::string p = write_file("back.csv", head + row1 + row0);
    CHECK_THAT(error_of(p, model), Contains(p + ":3: field 't': 0 s does not increase"));
    std::string far = row1;
    far.replace(0, 5, "0.5");
    const std::string p2 = write_file("far.csv", head + row0 + far);
    CHECK_THAT(error_of(p2, model), Contains(p2 + ":3: field 't': 0.5 s after the previous row"));
  }
  SECTION("field count, position range") {
    const std::string p = write_file("short.csv", head + row0 + "0.002,0,0\n");
    CHECK_THAT(error_of(p, model), Contains(p + ":3: expected 19 fields, got 3"));
    std::string out = row1;
    out.replace(out.find(",-1,1,"), 6, ",-7,1,");
    const std::string p2 = write_file("range.csv", head + row0 + out);
    CHECK_THAT(error_of(p2, model),
               Contains(p2 + ":3: field 'q2': -7 rad is outside the range [-6.28319, 6.28319] of "
                             "joint 'shoulder_lift_joint'"));
  }
}

TEST_CASE("the generated trajectories honour the duration to within one segment",
          "[sim][trajectory][duration]") {
  const RobotModel model = ur10e();
  for (const sim::Excitation kind : {sim::Excitation::kFriction, sim::Excitation::kPayload,
                                     sim::Excitation::kCollision, sim::Excitation::kFourier}) {
    INFO(to_string(kind));
    std::mt19937_64 rng(3), rng_whole(3);
    const sim::Trajectory tr = sim::make_trajectory(model, kind, 5.0, rng, false);
    CHECK(tr.duration() <= 5.0 + 1e-9);
    CHECK(tr.duration() >= 1.5);  // the 1 s rest at the start and the 0.5 s at the end
    // Whole patterns are the earlier lengths, and the random draws do not depend on the choice.
    const sim::Trajectory whole = sim::make_trajectory(model, kind, 5.0, rng_whole, true);
    CHECK(whole.duration() >= 5.0);
    CHECK(rng() == rng_whole());
  }
  std::mt19937_64 rng(3);
  CHECK(sim::make_trajectory(model, sim::Excitation::kFourier, 5.0, rng, false).duration() ==
        Approx(5.0));
}

TEST_CASE("ident simulate --duration 5 writes at most 6 s and says so, and --trajectory",
          "[sim][trajectory][duration][cli]") {
  const auto dir = test::scratch_dir("traj_cli");
  const std::string robot = test::source_path("models/ur10e/robot.yaml");
  const std::string out = (dir / "d5.csv").string();
  const auto r = test::run_ident("simulate --robot " + robot +
                                 " --duration 5 --log-every 10 "
                                 "--out " +
                                 out);
  REQUIRE(r.code == 0);
  LogOptions lo;
  lo.n_joints = 6;
  lo.current_gain = ur10e().current_gains();
  const Log log = read_log(out, lo);
  CHECK(log.t.back() - log.t.front() <= 6.0);
  CHECK_THAT(r.err, Contains("note: the log is"));

  // The closed form of ident excite, followed; bad input leaves no output.
  const excite::Excitation e = test_excitation();
  const std::string yaml = write_file("cli.yaml", excite::format_trajectory_yaml(e, ""));
  const std::string out2 = (dir / "y.csv").string();
  const auto r2 = test::run_ident("simulate --robot " + robot + " --trajectory " + yaml +
                                  " --log-every 10 --out " + out2);
  REQUIRE(r2.code == 0);
  CHECK_THAT(r2.out, Contains("1001 samples, 10.0 s"));
  const std::string seven = write_file("cli7.csv", "t,q1,q2,q3,q4,q5,q6,q7,dq1\n");
  const std::string out3 = (dir / "bad.csv").string();
  const auto r3 =
      test::run_ident("simulate --robot " + robot + " --trajectory " + seven + " --out " + out3);
  CHECK(r3.code == 1);
  CHECK_THAT(r3.err, Contains(seven + ":1: header has 7 joints"));
  CHECK(!std::filesystem::exists(out3));
  // traj.yaml of another arm: the place of its `start`.
  std::string text = excite::format_trajectory_yaml(e, "");
  const std::size_t at = text.find("start: [");
  text.insert(at + 8, "0, ");
  const std::string yaml7 = write_file("cli7.yaml", text);
  const auto r4 =
      test::run_ident("simulate --robot " + robot + " --trajectory " + yaml7 + " --out " + out3);
  CHECK(r4.code == 1);
  CHECK_THAT(r4.err, Contains(yaml7 + ":"));
  CHECK_THAT(r4.err, Contains("key 'start': the trajectory has 7 joints, the robot has 6"));
  CHECK(!std::filesystem::exists(out3));
}
