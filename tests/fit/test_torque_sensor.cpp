// Joint-torque-sensor mode (docs/theory.md §11): the motor-side friction observer against its
// closed form, friction from the motor side vs the sensorless route on simulated logs with known
// truth (seeds other than the shipped datasets'), the link-side residual's independence from
// friction, the `source` key of friction.yaml, `ident friction --source` errors, and the real
// Kinova Gen3 log (skipped when ../shared/data is absent). Numbers printed as "[numbers] ..." for
// the docs.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

#include "../support/paths.hpp"
#include "ident/core/error.hpp"
#include "ident/fit/friction_fit.hpp"
#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/observe/motor_observer.hpp"
#include "ident/runtime/detector_config.hpp"
#include "ident/sim/simulator.hpp"

using namespace ident;
using Eigen::VectorXd;

namespace {

/// RMS over dq in +-[lo, hi] (200 points per side) of the fitted slip law minus the true one, N·m.
double slip_law_error(const JointFrictionParameters& got, const sim::JointFriction& truth,
                      double lo, double hi) {
  double s = 0.0;
  int count = 0;
  for (int side : {1, -1}) {
    for (int i = 0; i < 200; ++i) {
      const double v = side * (lo + (hi - lo) * i / 199.0);
      const double e = friction_torque(FrictionModelType::kOdd, got, false, Region::kSlip, v, 0.0) -
                       truth.slip(v);
      s += e * e;
      ++count;
    }
  }
  return std::sqrt(s / count);
}

sim::SimOptions sensor_sim(std::uint64_t seed, double duration) {
  sim::SimOptions o;
  o.seed = seed;
  o.duration = duration;
  o.sensors.torque_sensor = true;
  return o;
}

double rms(const Eigen::MatrixXd& x, int row, Eigen::Index from) {
  const Eigen::Index N = x.cols() - from;
  return std::sqrt(x.row(row).tail(N).squaredNorm() / static_cast<double>(N));
}

}  // namespace

TEST_CASE("motor-side observer: r_F = F[tau_f] for B q'' + tau_f = tau_m - tau_J, exact and Euler",
          "[observe][torque-sensor]") {
  // One joint, B = 0.4, dq = sin(3t), tau_m - tau_J = B q'' + tau_f with tau_f = 2 (from t = 0):
  // r_F(t) = 2 (1 - e^{-K t}) exactly in continuous time.
  const double B = 0.4, K = 25.0, h = 1e-3;
  Log log;
  log.n_joints = 1;
  const int N = 3001;
  log.q.resize(1, N);
  log.dq.resize(1, N);
  log.tau.resize(1, N);
  log.tau_j.resize(1, N);
  log.has_tau_j = true;
  for (int k = 0; k < N; ++k) {
    const double t = k * h;
    log.t.push_back(t);
    log.q(0, k) = -std::cos(3 * t) / 3;
    log.dq(0, k) = std::sin(3 * t);
    log.tau(0, k) = 5.0 * std::sin(t);  // anything: only tau_m - tau_J matters
    log.tau_j(0, k) = log.tau(0, k) - (B * 3 * std::cos(3 * t) + 2.0);
  }
  update_time_steps(log);
  for (Discretization d : {Discretization::kExact, Discretization::kEuler}) {
    ObserverOptions oo;
    oo.gain = VectorXd::Constant(1, K);
    oo.discretization = d;
    const ObserverRun run = run_motor_observer(VectorXd::Constant(1, B), log, oo);
    double worst = 0.0;
    for (int k = 0; k < N; ++k)
      worst = std::max(
          worst,
          std::abs(run.r(0, k) - 2.0 * (1.0 - std::exp(-K * log.t[static_cast<std::size_t>(k)]))));
    // Exact step: only the quadrature of a sine between samples (O(h^2)); Euler: O(K h) = 2.5 %.
    CHECK(worst < (d == Discretization::kExact ? 1e-4 : 0.1));
    CHECK(std::abs(run.u_direct(0, N - 1) - 2.0) < 5e-3);  // lag-free: backward difference of B dq
  }
  Log no_sensor = log;
  no_sensor.has_tau_j = false;
  no_sensor.path = "plain.csv";
  CHECK_THROWS_WITH(run_motor_observer(VectorXd::Constant(1, B), no_sensor, ObserverOptions{}),
                    Catch::Contains("plain.csv") && Catch::Contains("tau_j"));
}

TEST_CASE(
    "UR10e with torque sensors: motor-side friction recovers the truth at least as well as the "
    "sensorless route",
    "[fit][torque-sensor][sim]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  const sim::SimResult run = sim::simulate(model, sensor_sim(9101, 60.0));
  FrictionFitOptions o;
  o.model = FrictionModelType::kOdd;  // the simulator's law (and `ident friction`'s default)
  const FrictionFitResult sl = fit_friction(model, {run.log}, o);
  o.source = FrictionSource::kTorqueSensor;
  const FrictionFitResult ts = fit_friction(model, {run.log}, o);
  CHECK(sl.file.source == FrictionSource::kSensorless);
  CHECK(ts.file.source == FrictionSource::kTorqueSensor);
  for (int j = 0; j < model.dof(); ++j) {
    const auto ju = static_cast<std::size_t>(j);
    const double vmax = run.log.dq.row(j).cwiseAbs().maxCoeff();
    const double e_sl = slip_law_error(sl.file.joints[ju].params, run.friction[ju], 0.02, vmax);
    const double e_ts = slip_law_error(ts.file.joints[ju].params, run.friction[ju], 0.02, vmax);
    const double tc = run.friction[ju].positive.coulomb,
                 tsd = run.friction[ju].positive.static_friction;
    std::printf(
        "[numbers] ur10e seed 9101 joint %d: slip-law rms error sensorless %.4f, torque-sensor "
        "%.4f N·m (tau_c %.3f); "
        "static %.3f / %.3f (truth %.3f); fit rms %.4f / %.4f N·m\n",
        j + 1, e_sl, e_ts, tc, sl.file.joints[ju].params.positive.static_friction,
        ts.file.joints[ju].params.positive.static_friction, tsd, sl.file.joints[ju].fit.rms,
        ts.file.joints[ju].fit.rms);
    CHECK(ts.file.joints[ju].fit.identifiable);
    // At least as well: the motor side has the sensor's noise (0.1 % of the torque limit) on top
    // of the current's but no rigid-body term at all; allow 10 % + 1 % of tau_c of scatter.
    CHECK(e_ts <= 1.1 * e_sl + 0.01 * tc);
    CHECK(e_ts < 0.05 * tc);
    // Static friction: the last fully stuck sample before the slip, ramp-limited (see docs).
    CHECK(std::abs(ts.file.joints[ju].params.positive.static_friction - tsd) < 0.15 * tsd);
    // The motor-side fit explains its observation better (no rigid-body model error, lag of dq x
    // M).
    CHECK(ts.file.joints[ju].fit.rms <= 1.1 * sl.file.joints[ju].fit.rms + 0.005);
  }
}

TEST_CASE(
    "link-side residual (joint-torque mode) stays near zero whatever the friction, the motor-side "
    "one does not",
    "[runtime][torque-sensor][sim]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  const int n = model.dof();
  sim::SimOptions o = sensor_sim(9102, 30.0);
  o.sensors.torque_sensor_noise = 0.0;
  o.sensors.current_noise = 0.0;  // the channels' own noise would blur the comparison
  const sim::SimResult one = sim::simulate(model, o);
  o.friction = one.friction;
  for (auto& f : o.friction) {
    for (sim::FrictionBranch* b : {&f.positive, &f.negative}) {
      b->coulomb *= 3.0;
      b->static_friction *= 3.0;
      for (double& v : b->viscous) v *= 3.0;
    }
  }
  const sim::SimResult three = sim::simulate(model, o);
  runtime::DetectorConfig cfg;
  cfg.thresholds = {VectorXd::Constant(n, 1e6), VectorXd::Constant(n, 1e6), VectorXd::Zero(n)};
  runtime::FrictionSet
      none;  // motor mode without friction compensation: tau_ext = r = tau_f + error
  none.model = FrictionModelType::kOdd;
  none.joints.assign(static_cast<std::size_t>(n), JointFrictionParameters{});
  none.velocity_deadband = VectorXd::Constant(n, 1e-3);
  auto residual = [&](const sim::SimResult& r, runtime::DetectorMode mode) {
    runtime::DetectorConfig c = cfg;
    c.mode = mode;
    runtime::Detector det(model, none, c);
    return runtime::replay(det, r.log, 0.2).tau_ext;
  };
  const Eigen::Index skip = 200;  // the observer's start (5 / K)
  const Eigen::MatrixXd j1 = residual(one, runtime::DetectorMode::kJointTorque),
                        j3 = residual(three, runtime::DetectorMode::kJointTorque);
  const Eigen::MatrixXd m1 = residual(one, runtime::DetectorMode::kMotorTorque),
                        m3 = residual(three, runtime::DetectorMode::kMotorTorque);
  // The same with the armature left in the model: B q'' would appear in the link-side residual.
  runtime::DetectorConfig c = cfg;
  c.mode = runtime::DetectorMode::kMotorTorque;
  Log wrong = one.log;
  wrong.tau = one.log.tau_j;
  runtime::Detector with_b(model, none, c);
  const Eigen::MatrixXd jb = runtime::replay(with_b, wrong, 0.2).tau_ext;
  for (int j = 0; j < n; ++j) {
    const double a1 = rms(j1, j, skip), a3 = rms(j3, j, skip), b1 = rms(m1, j, skip),
                 b3 = rms(m3, j, skip), wb = rms(jb, j, skip);
    const double tc = one.friction[static_cast<std::size_t>(j)].positive.coulomb;
    std::printf(
        "[numbers] ur10e seed 9102 joint %d: residual rms link side (tau_J) %.4f (1x friction) "
        "%.4f (3x), "
        "motor side (tau_m, no friction model) %.3f / %.3f, link side with armature in M %.4f "
        "N·m\n",
        j + 1, a1, a3, b1, b3, wb);
    // Near zero: a small fraction of the friction it does not see; barely changed by tripling it.
    CHECK(a1 < 0.1 * tc);
    CHECK(std::abs(a3 - a1) < 0.05 * tc);
    // The motor side carries the friction: about 3x.
    CHECK(b3 > 2.5 * b1);
    CHECK(b1 > 5.0 * a1);
  }
}

TEST_CASE("friction.yaml records the source, files without it read as sensorless",
          "[fit][torque-sensor][yaml]") {
  FrictionFile f;
  f.robot = "robot.yaml";
  f.model = FrictionModelType::kOdd;
  f.velocity_deadband = VectorXd::Constant(1, 0.002);
  f.observer_gain = VectorXd::Constant(1, 25.0);
  JointFriction j;
  j.name = "joint1";
  j.params.positive = {1.0, 1.5, {0.0, 0.1, 0.5}};
  j.params.negative = j.params.positive;
  j.standard_error = j.params;
  f.joints.push_back(j);
  const std::string old_text = format_friction_yaml(f);
  CHECK(old_text.find("source") == std::string::npos);
  const FrictionFile old_read = parse_friction_yaml(old_text, "old.yaml");
  CHECK_FALSE(old_read.source);
  CHECK_FALSE(old_read.from_torque_sensor());
  f.source = FrictionSource::kTorqueSensor;
  const std::string text = format_friction_yaml(f);
  CHECK(text.find("source: torque_sensor\n") != std::string::npos);
  const FrictionFile back = parse_friction_yaml(text, "new.yaml");
  CHECK(back.from_torque_sensor());
  CHECK(format_friction_yaml(back) == text);
  CHECK(back.joints[0].params.positive.coulomb == 1.0);
  std::string bad = text;
  bad.replace(bad.find("torque_sensor"), 13, "strain_gauge");
  CHECK_THROWS_WITH(parse_friction_yaml(bad, "bad.yaml"), Catch::Contains("bad.yaml:") &&
                                                              Catch::Contains("source") &&
                                                              Catch::Contains("strain_gauge"));
}

TEST_CASE(
    "ident friction --source torque-sensor: needs tau_j columns, names the log, writes nothing",
    "[cli][torque-sensor]") {
  const auto dir = test::scratch_dir("torque_sensor_cli");
  const std::string exe = IDENT_EXE;
  const std::string robot = test::source_path("models/planar2/robot.yaml");
  const std::string log = test::source_path("datasets/planar2_friction.csv");
  const std::string out = (dir / "f.yaml").string(), err = (dir / "err.txt").string();
  const std::string cmd = exe + " friction --robot " + robot + " --log " + log + " --out " + out +
                          " --source torque-sensor 2> " + err;
  const int rc = std::system(cmd.c_str());
  REQUIRE(WIFEXITED(rc));
  CHECK(WEXITSTATUS(rc) == 1);
  std::stringstream ss;
  ss << std::ifstream(err).rdbuf();
  const std::string msg = ss.str();
  CHECK(msg.find("planar2_friction.csv") != std::string::npos);
  CHECK(msg.find("tau_j") != std::string::npos);
  CHECK(std::count(msg.begin(), msg.end(), '\n') == 1);
  CHECK_FALSE(std::filesystem::exists(out));
}

TEST_CASE(
    "Kinova Gen3 (real): drive friction from tau_m - tau_J vs the sensorless fit on the same logs",
    "[fit][torque-sensor][real]") {
  if (!test::shared_data_available()) {
    SUCCEED("../shared/data absent: skipped");
    return;
  }
  const std::string data = test::shared_path("kinova_gen3");
  // No Kinova model ships in models/ (its URDF lives only beside the recordings): a robot.yaml is
  // written here, the same as docs/identification.md gives. Armature unknown: 0 (see the docs).
  const auto dir = test::scratch_dir("kinova_gen3");
  {
    std::ofstream y(dir / "robot.yaml");
    y << "format: ident-robot/1\nurdf: " << data
      << "/gen3.urdf\nbase_link: base_link\ntip_link: end_effector_link\ngravity: [0, 0, "
         "-9.81]\njoints:\n";
    for (int j = 1; j <= 7; ++j)
      y << "  - {name: joint_" << j << ", armature: 0.0, torque_limit: " << (j <= 4 ? 39 : 9)
        << "}\n";
    std::ifstream in(data + "/gen3.columns.yaml");
    std::ofstream c(dir / "columns.yaml");
    c << in.rdbuf();
    for (int j = 1; j <= 7; ++j)
      c << "  tau_j" << j << ": TorqueSm" << j << "   # joint torque sensor\n";
  }
  const RobotModel model = RobotModel::load((dir / "robot.yaml").string());
  const ColumnMap map = load_column_map((dir / "columns.yaml").string());
  LogOptions lo;
  lo.n_joints = 7;
  lo.columns = &map;
  std::vector<Log> logs;
  for (const char* f : {"opti_traj_testing1.csv", "opti_traj_testing2.csv"})
    logs.push_back(read_log(data + "/data/kinova/validation_data/" + f, lo));
  REQUIRE(logs[0].has_tau_j);
  FrictionFitOptions o;
  o.model = FrictionModelType::kOdd;  // as `ident friction` (docs/identification.md's table)
  const FrictionFitResult sl = fit_friction(model, logs, o);
  o.source = FrictionSource::kTorqueSensor;
  const FrictionFitResult ts = fit_friction(model, logs, o);
  int better = 0;
  for (int j = 0; j < 7; ++j) {
    const auto& a = sl.file.joints[static_cast<std::size_t>(j)];
    const auto& b = ts.file.joints[static_cast<std::size_t>(j)];
    std::printf(
        "[numbers] kinova gen3 joint %d: coulomb %.3f / %.3f, b3 %.3f / %.3f, rms %.3f / %.3f, r2 "
        "%.3f / %.3f (sensorless / torque sensor)\n",
        j + 1, a.params.positive.coulomb, b.params.positive.coulomb, a.params.positive.viscous[2],
        b.params.positive.viscous[2], a.fit.rms, b.fit.rms, a.fit.r2, b.fit.r2);
    if (b.fit.rms < a.fit.rms) ++better;
  }
  // Joint 5 moves one way only in these logs (not identifiable with a symmetric model, both
  // routes); on the others the motor side, free of the URDF's gravity/inertia error, explains more.
  CHECK(better >= 5);
  CHECK(std::isnan(ts.file.joints[4].params.positive.coulomb));
  CHECK(ts.file.joints[1].fit.r2 > 0.9);  // joint 2: sensorless r2 ~0.1 (gravity model error)
}
