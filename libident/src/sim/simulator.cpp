// MuJoCo-based simulation with ground-truth friction, stiction and contacts: simulate() is a list
// of SimRun's named steps (model, base frame, truth, obstacle, limits, pulses; then per control
// period sense -> control -> physics -> record; then the log). MuJoCo stays inside this file.

#include "ident/sim/simulator.hpp"

#include <mujoco/mujoco.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>
#include <fmt/format.h>
#include <memory>

#include "ident/core/error.hpp"
#include "ident/model/dynamics.hpp"

namespace ident::sim {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

struct MjDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
  void operator()(mjData* d) const { mj_deleteData(d); }
};

/// Deterministic normal deviates (Box-Muller on 53-bit uniforms), identical on every platform.
class Noise {
 public:
  explicit Noise(std::uint64_t seed) : rng_(seed) {}
  double uniform() { return static_cast<double>(rng_() >> 11) * (1.0 / 9007199254740992.0); }
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    const double rad = std::sqrt(-2.0 * std::log(u1));
    spare_ = rad * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return rad * std::cos(2.0 * M_PI * u2);
  }
  std::mt19937_64& engine() { return rng_; }

 private:
  std::mt19937_64 rng_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

double quantize(double x, double step) { return step > 0.0 ? step * std::round(x / step) : x; }

/// Combines a body's inertia (mass m, com c, principal inertia + orientation) with a payload.
void add_payload(mjModel* m, int body, const Eigen::Isometry3d& body_to_tip, const Payload& p) {
  const double m0 = m->body_mass[body];
  const Eigen::Vector3d c0(m->body_ipos + 3 * body);
  const Eigen::Quaterniond q0(m->body_iquat[4 * body], m->body_iquat[4 * body + 1],
                              m->body_iquat[4 * body + 2], m->body_iquat[4 * body + 3]);
  const Eigen::Matrix3d i0 = q0.toRotationMatrix() *
                             Eigen::Vector3d(m->body_inertia + 3 * body).asDiagonal() *
                             q0.toRotationMatrix().transpose();
  const Eigen::Vector3d c1 = body_to_tip * p.com;
  const Eigen::Matrix3d i1 = body_to_tip.linear() * p.inertia * body_to_tip.linear().transpose();
  const double mt = m0 + p.mass;
  const Eigen::Vector3d c = (m0 * c0 + p.mass * c1) / mt;
  auto shift = [](double mass, const Eigen::Vector3d& d) {
    return mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  };
  const Eigen::Matrix3d ic = i0 + shift(m0, c0 - c) + i1 + shift(p.mass, c1 - c);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(ic);
  Eigen::Matrix3d axes = es.eigenvectors();
  if (axes.determinant() < 0) axes.col(2) *= -1.0;
  const Eigen::Quaterniond q(axes);
  m->body_mass[body] = mt;
  for (int k = 0; k < 3; ++k) {
    m->body_ipos[3 * body + k] = c[k];
    m->body_inertia[3 * body + k] = es.eigenvalues()[k];
  }
  m->body_iquat[4 * body] = q.w();
  m->body_iquat[4 * body + 1] = q.x();
  m->body_iquat[4 * body + 2] = q.y();
  m->body_iquat[4 * body + 3] = q.z();
}

/// One simulation run: MuJoCo's model and data, the truth, the controller's, sensors' and
/// friction's state, and the recorded rows. simulate() calls its steps in order; the members keep
/// the names the steps' equations use.
struct SimRun {
  SimRun(const RobotModel& robot, const SimOptions& options)
      : model(robot),
        opt(options),
        n(robot.dof()),
        ws(robot),
        noise(options.seed),
        tj_noise(options.seed ^ 0x9e3779b97f4a7c15ULL) {
    q_d.resize(n);
    dq_d.resize(n);
    ddq_d.resize(n);
    q_true.resize(n);
    dq_true.resize(n);
    q_meas.resize(n);
    dq_meas.resize(n);
    wn = 2.0 * M_PI * opt.controller.bandwidth_hz;
    period = 1.0 / opt.rate;
    enc_step = opt.sensors.encoder_counts_per_rev > 0
                   ? 2.0 * M_PI / opt.sensors.encoder_counts_per_rev
                   : 0.0;
    if (opt.controller_model != nullptr) {
      const RobotModel& cm = *opt.controller_model;
      if (cm.dof() != n)
        throw InputError(
            fmt::format("{}: the controller's model has {} joints, the simulated {} has {}",
                        cm.robot_yaml_path(), cm.dof(), robot.robot_yaml_path(), n));
      for (int j = 0; j < n; ++j) {
        const std::string& a = cm.drives()[static_cast<std::size_t>(j)].name;
        const std::string& b = robot.drives()[static_cast<std::size_t>(j)].name;
        if (a != b)
          throw InputError(fmt::format("{}: joint {} is '{}', in the simulated {} it is '{}'",
                                       cm.robot_yaml_path(), j + 1, a, robot.robot_yaml_path(), b));
      }
      ws_ctrl = std::make_unique<DynamicsWorkspace>(cm);
    }
  }

  /// MuJoCo's body of robot joint j (1-based: the body it moves).
  int body_of(int j) const {
    return m->jnt_bodyid[mj_name2id(m.get(), mjOBJ_JOINT,
                                    model.drives()[static_cast<std::size_t>(j - 1)].name.c_str())];
  }

  /// MuJoCo model from the same URDF: the chain's joints, their armature, no damping, no
  /// friction loss, no contacts or limits, Euler integration.
  void load_mujoco() {
    char err[1024] = "";
    m.reset(mj_loadXML(model.urdf_path().c_str(), nullptr, err, sizeof err));
    if (!m)
      throw_input_error(model.urdf_path(), 0, 0,
                        std::string("MuJoCo cannot load this URDF: ") + err);
    if (m->nv != n) {
      throw_input_error(model.urdf_path(), 0, 0,
                        fmt::format("MuJoCo sees {} degrees of freedom, the chain {} -> {} has {}: "
                                    "the simulator needs every movable joint on the chain",
                                    m->nv, model.base_link(), model.tip_link(), n));
    }
    dof.resize(static_cast<std::size_t>(n));
    qadr.resize(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) {
      const std::string& name = model.drives()[static_cast<std::size_t>(j)].name;
      const int id = mj_name2id(m.get(), mjOBJ_JOINT, name.c_str());
      if (id < 0)
        throw_input_error(model.urdf_path(), 0, 0, fmt::format("MuJoCo has no joint '{}'", name));
      dof[static_cast<std::size_t>(j)] = m->jnt_dofadr[id];
      qadr[static_cast<std::size_t>(j)] = m->jnt_qposadr[id];
      m->dof_armature[m->jnt_dofadr[id]] = model.drives()[static_cast<std::size_t>(j)].armature;
      m->dof_damping[m->jnt_dofadr[id]] = 0.0;
      m->dof_frictionloss[m->jnt_dofadr[id]] = 0.0;
    }
    m->opt.disableflags |= mjDSBL_CONTACT | mjDSBL_LIMIT;
    m->opt.integrator = mjINT_EULER;
    d.reset(mj_makeData(m.get()));
  }

  /// Base frame in MuJoCo's world: from body 1's pose at q = 0 (the URDF's root may sit above
  /// base_link); MuJoCo's gravity is the robot's, in that frame.
  void place_base() {
    mj_resetData(m.get(), d.get());
    mj_forward(m.get(), d.get());
    Eigen::Isometry3d world_body1 = Eigen::Isometry3d::Identity();
    {
      const int b1 = body_of(1);
      Eigen::Matrix3d r;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) r(a, b) = d->xmat[9 * b1 + 3 * a + b];
      world_body1.linear() = r;
      world_body1.translation() = Eigen::Vector3d(d->xpos + 3 * b1);
    }
    world_base = world_body1 * body_pose(model, ws, VectorXd::Zero(n), 1).inverse();
    const Eigen::Vector3d gravity_world = world_base.linear() * model.gravity();
    for (int k = 0; k < 3; ++k) m->opt.gravity[k] = gravity_world[k];
  }

  /// The friction truth (given, or drawn per joint from the default ranges) and the payload.
  void make_truth() {
    if (!opt.friction.empty()) {
      if (static_cast<int>(opt.friction.size()) != n)
        throw InputError(fmt::format("simulate: friction truth for {} joints, robot has {}",
                                     opt.friction.size(), n));
      res.friction = opt.friction;
    } else {
      for (int j = 0; j < n; ++j) {
        const JointDrive& dr = model.drives()[static_cast<std::size_t>(j)];
        const double limit = dr.torque_limit.value_or(
            model.bodies()[static_cast<std::size_t>(j)].effort_limit.value_or(50.0));
        res.friction.push_back(default_friction(dr.name, limit, opt.friction_form, opt.stribeck,
                                                [&] { return noise.uniform(); }));
      }
    }
    apply_term_overrides();
    res.payload = opt.payload;
  }

  /// SimOptions::friction_terms on the truth (no random draw: the seed's truth stays the same).
  void apply_term_overrides() {
    const FrictionTermOverrides& o = opt.friction_terms;
    auto check = [&](const std::optional<VectorXd>& v, const char* what) {
      if (v && v->size() != n)
        throw InputError(
            fmt::format("simulate: {} for {} joints, the robot has {}", what, v->size(), n));
    };
    check(o.temperature_coefficient, "temperature coefficients");
    check(o.load, "load friction coefficients");
    if (o.load && (o.load->array() < 0.0).any())
      throw InputError("simulate: the load friction coefficient must be >= 0");
    if (o.stribeck_exponent && !(*o.stribeck_exponent > 0.0))
      throw InputError("simulate: the Stribeck exponent must be > 0");
    for (int j = 0; j < n; ++j) {
      JointFriction& f = res.friction[static_cast<std::size_t>(j)];
      for (FrictionBranch* b : {&f.positive, &f.negative}) {
        if (o.temperature_coefficient) {
          const double k = (*o.temperature_coefficient)[j];
          b->temperature.coulomb = k * b->coulomb;
          b->temperature.static_friction = k * b->static_friction;
          for (std::size_t i = 0; i < 3; ++i) b->temperature.viscous[i] = k * b->viscous[i];
        }
        if (o.load) b->load = (*o.load)[j];
        if (o.stribeck_exponent) b->stribeck_exponent = *o.stribeck_exponent;
      }
      if (o.temperature_coefficient) f.reference_temperature = o.reference_temperature;
    }
  }

  /// Joint temperatures at t (SimOptions::warmup; NaN without: friction at T_ref).
  void thermal(double t) {
    if (!opt.warmup) return;
    for (int j = 0; j < n; ++j) temp[j] = opt.warmup->at(j, t);
  }

  /// Obstacle: a sphere added to MuJoCo's world (via its own XML of the loaded URDF), touching
  /// only the robot's geoms (robot-robot contacts stay off).
  void add_obstacle(Trajectory& traj) {
    char err[1024] = "";
    if (opt.obstacle) {
      Eigen::Vector3d center = opt.obstacle->center;
      if (opt.obstacle->at_time) {
        VectorXd qa(n), dqa(n), ddqa(n);
        traj.eval(*opt.obstacle->at_time, qa, dqa, ddqa);
        center = (body_pose(model, ws, qa, n) * model.tip_offset()).translation();
      }
      res.obstacle_center = center;
      const Eigen::Vector3d cw = world_base * center;
      char tmpl[] = "/tmp/ident-sim-XXXXXX";
      const int fd = mkstemp(tmpl);
      if (fd < 0)
        throw InputError("simulate: cannot create a temporary file for the obstacle model");
      ::close(fd);
      const std::string xml_path = std::string(tmpl) + ".xml";
      std::filesystem::rename(tmpl, xml_path);
      if (!mj_saveLastXML(xml_path.c_str(), m.get(), err, sizeof err)) {
        std::filesystem::remove(xml_path);
        throw InputError(std::string("simulate: MuJoCo cannot save its model: ") + err);
      }
      std::stringstream xml;
      xml << std::ifstream(xml_path).rdbuf();
      std::string text = xml.str();
      const auto pos = text.rfind("</worldbody>");
      if (pos == std::string::npos) {
        std::filesystem::remove(xml_path);
        throw InputError("simulate: unexpected MuJoCo XML (no worldbody)");
      }
      text.insert(pos, fmt::format("    <geom name=\"ident_obstacle\" type=\"sphere\" size=\"{}\" "
                                   "pos=\"{} {} {}\" contype=\"2\" conaffinity=\"1\"/>\n",
                                   opt.obstacle->radius, cw.x(), cw.y(), cw.z()));
      std::ofstream(xml_path) << text;
      std::unique_ptr<mjModel, MjDeleter> m2(
          mj_loadXML(xml_path.c_str(), nullptr, err, sizeof err));
      std::filesystem::remove(xml_path);
      if (!m2)
        throw InputError(std::string("simulate: MuJoCo cannot load the model with the obstacle: ") +
                         err);
      for (int j = 0; j < m2->nv; ++j) {
        m2->dof_armature[j] = m->dof_armature[j];
        m2->dof_damping[j] = 0.0;
        m2->dof_frictionloss[j] = 0.0;
      }
      m2->opt = m->opt;
      obstacle_geom = mj_name2id(m2.get(), mjOBJ_GEOM, "ident_obstacle");
      for (int g = 0; g < m2->ngeom; ++g) {
        if (g == obstacle_geom) continue;
        m2->geom_contype[g] = 1;      // robot geoms collide with the obstacle (conaffinity 1) ...
        m2->geom_conaffinity[g] = 2;  // ... and not with each other (1 & 2 == 0)
      }
      m2->opt.disableflags &= ~mjDSBL_CONTACT;
      m = std::move(m2);
      d.reset(mj_makeData(m.get()));
    }
  }

  /// Drive gains (needed to log currents), torque limits and rated currents per joint.
  void drive_limits() {
    gains = model.current_gains();
    if (opt.sensors.log_current && !gains.allFinite()) {
      throw InputError(fmt::format(
          "{}: simulate logs motor currents, which needs a drive gain (gear_ratio and "
          "torque_constant, or drive_gain) on every joint; or log torques (--log-torque)",
          model.robot_yaml_path()));
    }
    torque_limit.resize(n);
    rated_current.resize(n);
    for (int j = 0; j < n; ++j) {
      const JointDrive& dr = model.drives()[static_cast<std::size_t>(j)];
      torque_limit[j] = dr.torque_limit.value_or(
          model.bodies()[static_cast<std::size_t>(j)].effort_limit.value_or(1e9));
      rated_current[j] = std::isfinite(gains[j]) ? torque_limit[j] / std::abs(gains[j]) : 0.0;
    }
  }

  /// Random pulses for collision runs: on bodies 2..n, during motion or rest, >= 1.5 s apart;
  /// with the given ones, checked and recorded as contact truth.
  void make_pulses(Trajectory& traj) {
    pulses = opt.pulses;
    if (opt.random_pulses > 0) {
      const double span = traj.duration() - 3.0;
      for (int k = 0; k < opt.random_pulses; ++k) {
        ForcePulse p;
        p.body = n >= 3 ? 2 + static_cast<int>(noise.uniform() * (n - 1)) : n;
        p.body = opt.pulse_body > 0 ? opt.pulse_body : std::min(p.body, n);
        const BodyInfo& b = model.bodies()[static_cast<std::size_t>(p.body - 1)];
        p.point = b.com;
        Eigen::Vector3d dir(noise.normal(), noise.normal(), noise.normal());
        p.direction = dir.normalized();
        p.peak_force = opt.random_pulse_force * (0.7 + 0.6 * noise.uniform());
        p.duration = 0.05 + 0.25 * noise.uniform();
        p.onset = 2.0 + span * (k + 0.2 + 0.6 * noise.uniform()) / opt.random_pulses;
        pulses.push_back(p);
      }
    }
    for (const auto& p : pulses) {
      if (p.body < 1 || p.body > n)
        throw InputError(
            fmt::format("simulate: force pulse on body {}, robot has bodies 1..{}", p.body, n));
      res.contacts.push_back({p.onset, p.onset + p.duration, p.body,
                              model.bodies()[static_cast<std::size_t>(p.body - 1)].link,
                              p.peak_force, "pulse"});
    }
  }

  /// MuJoCo's state at q0 (and the initial velocity); joints at rest start stuck.
  void reset_state(const VectorXd& q0) {
    mj_resetData(m.get(), d.get());
    for (int j = 0; j < n; ++j) {
      d->qpos[qadr[static_cast<std::size_t>(j)]] = q0[j];
      d->qvel[dof[static_cast<std::size_t>(j)]] =
          opt.initial_velocity ? (*opt.initial_velocity)[j] : 0.0;
    }
    stuck.assign(static_cast<std::size_t>(n), false);
    for (int j = 0; j < n; ++j)
      stuck[static_cast<std::size_t>(j)] =
          opt.friction_enabled && d->qvel[dof[static_cast<std::size_t>(j)]] == 0.0;
  }

  /// Row buffers for the expected number of logged samples; the torque sensor's noise scale;
  /// the physics buffers.
  void reserve_rows(const Trajectory& traj, const VectorXd& q0) {
    const std::size_t estimate =
        static_cast<std::size_t>(traj.duration() * opt.rate * 1.1 / std::max(1, opt.log_every)) +
        16;
    t_log.reserve(estimate);
    for (auto* v : {&rows_q, &rows_dq, &rows_tau, &rows_i, &rows_dqd, &rows_qd, &rows_tf, &rows_tc})
      v->reserve(estimate);
    rows_contact.reserve(estimate);
    // Joint torque sensor (SensorOptions::torque_sensor): tau_J = tau_m - tau_f - B qacc per
    // physics step, averaged over the control period; noise from its own stream (the other columns
    // stay bit-identical with the sensor on or off).
    torque_sensor = opt.sensors.torque_sensor;
    tj_acc = VectorXd::Zero(n);
    tj_sigma.resize(n);
    for (int j = 0; j < n; ++j) {
      const JointDrive& dr = model.drives()[static_cast<std::size_t>(j)];
      tj_sigma[j] = opt.sensors.torque_sensor_noise *
                    dr.torque_limit.value_or(
                        model.bodies()[static_cast<std::size_t>(j)].effort_limit.value_or(50.0));
    }
    if (torque_sensor) {
      rows_tj.reserve(estimate);
      rows_tj_meas.reserve(estimate);
    }
    Mf.resize(m->nv, m->nv);
    mbuf.resize(static_cast<std::size_t>(m->nv * m->nv));
    jacp.resize(static_cast<std::size_t>(3 * m->nv));
    tau_m.resize(n);
    tau_m.setZero();
    f_applied.resize(n);
    temp = VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
    tau_l = VectorXd::Zero(n);
    if (opt.warmup) {
      const WarmUp& w = *opt.warmup;
      if (w.start.size() != n || w.rise.size() != n || w.time_constant.size() != n)
        throw InputError(
            fmt::format("simulate: the warm-up needs start, rise and time constant "
                        "for each of the {} joints",
                        n));
      if (!(w.time_constant.array() > 0.0).all() || !w.start.allFinite() || !w.rise.allFinite())
        throw InputError("simulate: warm-up time constants must be > 0, temperatures finite");
      rows_temp.reserve(estimate);
    }
    tau_ext.resize(n);
    known.resize(n);
    tf_acc.resize(n);
    tc_acc.resize(n);
    q_meas_prev.resize(n);
    dq_filt = VectorXd::Zero(n);
    for (int j = 0; j < n; ++j)
      q_meas_prev[j] = quantize(q0[j], opt.sensors.encoder_counts_per_rev > 0
                                           ? 2.0 * M_PI / opt.sensors.encoder_counts_per_rev
                                           : 0.0);
    llt.emplace(n);  // in place: a moved LLT(n) would read its uninitialised status
  }

  /// Sensors at t: encoder-quantized q; dq from the filtered difference of q (or ideal).
  void sense() {
    for (int j = 0; j < n; ++j) {
      q_true[j] = d->qpos[qadr[static_cast<std::size_t>(j)]];
      dq_true[j] = d->qvel[dof[static_cast<std::size_t>(j)]];
      q_meas[j] = quantize(q_true[j], enc_step);
    }
    if (opt.sensors.velocity_filter_hz > 0.0) {
      const double tc = 1.0 / (2.0 * M_PI * opt.sensors.velocity_filter_hz);
      const double alpha = 1.0 - std::exp(-period / tc);
      const VectorXd raw = first ? VectorXd::Zero(n) : VectorXd((q_meas - q_meas_prev) / period);
      dq_filt += alpha * (raw - dq_filt);
      dq_meas = dq_filt;
    } else {
      dq_meas = dq_true;  // ideal velocity sensor (checks)
    }
    q_meas_prev = q_meas;
    first = false;
  }

  /// Controller at t: tau_m from the trajectory (or the constant drive torque), limited.
  void control(Trajectory& traj, double t) {
    traj.eval(t, q_d, dq_d, ddq_d);
    if (opt.control_enabled) {
      const RobotModel& cm = opt.controller_model != nullptr ? *opt.controller_model : model;
      DynamicsWorkspace& cw = ws_ctrl ? *ws_ctrl : ws;
      compute_mass_matrix(cm, cw, q_d);
      compute_coriolis(cm, cw, q_d, dq_d);
      compute_gravity(cm, cw, q_d);
      // Inertia-scaled PD around the model feed-forward: every joint gets the same closed-loop
      // bandwidth in every pose; the model (and so the gains) is off by model_error.
      const VectorXd accel =
          ddq_d + wn * wn * (q_d - q_meas) + 2.0 * opt.controller.damping * wn * (dq_d - dq_meas);
      tau_m = (1.0 + opt.controller.model_error) * (cw.M * accel + cw.c + cw.g);
      if (opt.controller.friction_feedforward) {
        for (int j = 0; j < n; ++j)
          tau_m[j] += res.friction[static_cast<std::size_t>(j)].slip(dq_d[j], temp[j], tau_l[j]);
      }
      // A controller in the loop (detector + reaction, reaction_loop.cpp) may replace the command.
      if (opt.control_hook) opt.control_hook->control(t, q_meas, dq_meas, q_d, dq_d, ddq_d, tau_m);
      tau_m = tau_m.cwiseMax(-torque_limit).cwiseMin(torque_limit);
    } else {
      tau_m = opt.drive_torque.value_or(VectorXd::Zero(n));
    }
  }

  /// mj_step1 with the external force pulses active at ts applied (tau_ext: their J^T F).
  void step1_with_pulses(double ts) {
    mju_zero(d->xfrc_applied, 6 * m->nbody);
    tau_ext.setZero();
    mj_step1(m.get(), d.get());
    for (const auto& p : pulses) {
      if (ts < p.onset || ts >= p.onset + p.duration) continue;
      const double f = p.peak_force * std::sin(M_PI * (ts - p.onset) / p.duration);
      if (f <= 0.0) continue;
      in_contact = true;
      const int b = body_of(p.body);
      Eigen::Matrix3d r;
      for (int a = 0; a < 3; ++a)
        for (int c = 0; c < 3; ++c) r(a, c) = d->xmat[9 * b + 3 * a + c];
      const Eigen::Vector3d point_w = r * p.point + Eigen::Vector3d(d->xpos + 3 * b);
      const Eigen::Vector3d force_w = world_base.linear() * (f * p.direction.normalized());
      const Eigen::Vector3d com_w(d->xipos + 3 * b);
      const Eigen::Vector3d torque_w = (point_w - com_w).cross(force_w);
      for (int k = 0; k < 3; ++k) {
        d->xfrc_applied[6 * b + k] += force_w[k];
        d->xfrc_applied[6 * b + 3 + k] += torque_w[k];
      }
      mj_jac(m.get(), d.get(), jacp.data(), nullptr, point_w.data(), b);
      for (int j = 0; j < n; ++j) {
        double g = 0.0;
        for (int k = 0; k < 3; ++k)
          g += jacp[static_cast<std::size_t>(k * m->nv + dof[static_cast<std::size_t>(j)])] *
               force_w[k];
        tau_ext[j] += g;  // generalized force J^T F
      }
    }
  }

  /// f_applied: the slip law on moving joints; on stuck ones the stick torques that keep them at
  /// rest, solved jointly, releasing the joint most over its breakaway torque one at a time.
  void friction_torques() {
    // Friction: slip law on moving joints, stick torque solved jointly on stuck ones.
    for (int j = 0; j < n; ++j) {
      const double v = d->qvel[dof[static_cast<std::size_t>(j)]];
      f_applied[j] = (opt.friction_enabled && !stuck[static_cast<std::size_t>(j)])
                         ? -res.friction[static_cast<std::size_t>(j)].slip(v, temp[j], tau_l[j])
                         : 0.0;
    }
    if (opt.friction_enabled && std::any_of(stuck.begin(), stuck.end(), [](bool b) { return b; })) {
      mj_fullM(m.get(), mbuf.data(), d->qM);
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b)
          Mf(a, b) = mbuf[static_cast<std::size_t>(dof[static_cast<std::size_t>(a)] * m->nv +
                                                   dof[static_cast<std::size_t>(b)])];
      llt->compute(Mf);
      for (int iter = 0; iter <= n; ++iter) {
        std::vector<int> S;
        for (int j = 0; j < n; ++j)
          if (stuck[static_cast<std::size_t>(j)]) S.push_back(j);
        if (S.empty()) break;
        // Contact forces of the previous step stand in for this step's (computed after this).
        for (int j = 0; j < n; ++j) {
          const int v = dof[static_cast<std::size_t>(j)];
          known[j] = tau_m[j] + f_applied[j] + tau_ext[j] - d->qfrc_bias[v] +
                     (obstacle_geom >= 0 ? d->qfrc_constraint[v] : 0.0);
        }
        const VectorXd y = llt->solve(known);  // accelerations without stick torques
        const MatrixXd a_inv = llt->solve(MatrixXd::Identity(n, n));
        MatrixXd a_ss(S.size(), S.size());
        VectorXd y_s(S.size());
        for (std::size_t u = 0; u < S.size(); ++u) {
          y_s[static_cast<Eigen::Index>(u)] = y[S[u]];
          for (std::size_t w = 0; w < S.size(); ++w)
            a_ss(static_cast<Eigen::Index>(u), static_cast<Eigen::Index>(w)) = a_inv(S[u], S[w]);
        }
        const VectorXd x = a_ss.ldlt().solve(-y_s);  // stick torques that keep qacc_S = 0
        int worst = -1;
        double worst_ratio = 1.0;
        for (std::size_t u = 0; u < S.size(); ++u) {
          const double xu = x[static_cast<Eigen::Index>(u)];
          const int dir = xu > 0.0 ? -1 : 1;  // the joint would move against its holding torque
          const JointFriction& fu = res.friction[static_cast<std::size_t>(S[u])];
          const double ratio = std::abs(xu) / fu.breakaway(dir, temp[S[u]]);
          if (ratio > worst_ratio) {
            worst_ratio = ratio;
            worst = static_cast<int>(u);
          }
        }
        if (worst < 0) {
          for (std::size_t u = 0; u < S.size(); ++u)
            f_applied[S[u]] = x[static_cast<Eigen::Index>(u)];
          break;
        }
        const int j = S[static_cast<std::size_t>(worst)];
        const int dir = x[worst] > 0.0 ? -1 : 1;
        stuck[static_cast<std::size_t>(j)] = false;
        ++res.breakaway_events;
        const FrictionBranch br =
            res.friction[static_cast<std::size_t>(j)].at_temperature(dir, temp[j]);
        double level = br.stribeck_velocity > 0.0 ? br.static_friction : br.coulomb;
        if (br.stribeck_velocity <= 0.0 && br.load != 0.0) level += br.load * std::abs(tau_l[j]);
        f_applied[j] = -dir * level;
      }
    }
  }

  /// mj_step2 with tau_m + f_applied; a joint whose velocity crosses zero comes to rest and sticks.
  void step2_and_stick() {
    for (int j = 0; j < n; ++j)
      d->qfrc_applied[dof[static_cast<std::size_t>(j)]] = tau_m[j] + f_applied[j];
    VectorXd v_before(n);
    for (int j = 0; j < n; ++j) v_before[j] = d->qvel[dof[static_cast<std::size_t>(j)]];
    mj_step2(m.get(), d.get());
    for (int j = 0; j < n; ++j) {
      double& v = d->qvel[dof[static_cast<std::size_t>(j)]];
      if (stuck[static_cast<std::size_t>(j)]) {
        v = 0.0;
      } else if (opt.friction_enabled && v_before[j] != 0.0 &&
                 (v == 0.0 || (v > 0.0) != (v_before[j] > 0.0))) {
        // The velocity crossed zero in this step: the joint comes to rest and sticks (the next
        // step's stick solve decides whether it can stay). Setting v = 0 here, before anything
        // reads the state, keeps the logged velocity the one the integrator continues from.
        stuck[static_cast<std::size_t>(j)] = true;
        v = 0.0;
        ++res.stick_events;
      }
    }
  }

  /// The obstacle's contact in the step at ts (length h): its joint torques into tau_ext, the
  /// contact truth (one event per hit).
  void obstacle_contact(double ts, double h) {
    // Obstacle contact: MuJoCo's constraint force (limits are off, so it is the contact's) acted
    // in this step; it enters u like any external force.
    if (obstacle_geom >= 0) {
      double normal = 0.0;
      int touched = 0;
      for (int c = 0; c < d->ncon; ++c) {
        const mjContact& con = d->contact[c];
        if (con.geom1 != obstacle_geom && con.geom2 != obstacle_geom) continue;
        mjtNum f6[6];
        mj_contactForce(m.get(), d.get(), c, f6);
        normal += f6[0];
        const int other = con.geom1 == obstacle_geom ? con.geom2 : con.geom1;
        touched = std::max(touched, m->geom_bodyid[other]);
      }
      // With joint limits off, qfrc_constraint is the contacts' alone; it is counted whenever it
      // is non-zero (MuJoCo's soft contacts can push before the normal force is positive).
      bool pushing = normal > 0.0;
      for (int j = 0; j < n; ++j) {
        const double fc = d->qfrc_constraint[dof[static_cast<std::size_t>(j)]];
        tau_ext[j] += fc;
        pushing = pushing || fc != 0.0;
      }
      if (pushing) {
        in_contact = true;
        int body = 0;
        for (int j = 1; j <= n; ++j) {
          if (body_of(j) == touched) body = j;
        }
        // One event per hit: bounces less than 50 ms apart belong to the same one.
        const bool continues = !obstacle_events.empty() && ts - obstacle_events.back().end < 0.05;
        if (!obstacle_open && !continues) {
          obstacle_events.push_back(
              {ts, ts + h, body,
               body > 0 ? model.bodies()[static_cast<std::size_t>(body - 1)].link : "", normal,
               "obstacle"});
        }
        obstacle_open = true;
        ContactTruth& ct = obstacle_events.back();
        ct.end = ts + h;
        ct.peak_force = std::max(ct.peak_force, normal);
        if (body > ct.body) {
          ct.body = body;
          ct.link = model.bodies()[static_cast<std::size_t>(body - 1)].link;
        }
      } else {
        obstacle_open = false;
      }
    }
  }

  /// Physics over [t, t + dt) in opt.substeps steps; the truth's friction and contact torques
  /// (and the torque sensor's) averaged over them.
  void physics(double t, double dt) {
    const double h = dt / opt.substeps;
    m->opt.timestep = h;
    tf_acc.setZero();
    tc_acc.setZero();
    tj_acc.setZero();
    in_contact = false;
    for (int s = 0; s < opt.substeps; ++s) {
      const double ts = t + s * h;
      // External pulses.
      step1_with_pulses(ts);
      friction_torques();
      step2_and_stick();
      obstacle_contact(ts, h);
      // u = tau_m - (M qdd + C dq + g) = -f_applied - J^T F: truth in u's convention.
      tf_acc -= f_applied;
      tc_acc -= tau_ext;
      // The transmitted torque the next step's load friction sees: the joint torque without
      // friction, tau_m - tau_f (f_applied = -tau_f).
      tau_l = tau_m + f_applied;
      if (torque_sensor) {
        for (int j = 0; j < n; ++j) {
          const int v = dof[static_cast<std::size_t>(j)];
          tj_acc[j] += tau_m[j] + f_applied[j] - m->dof_armature[v] * d->qacc[v];
        }
      }
    }
  }

  /// Every log_every-th cycle a row (unless dropped): measured q, dq, drive torque (or current)
  /// with noise, the trajectory, and the truth.
  void record(double t) {
    const bool logged = cycle++ % static_cast<std::size_t>(opt.log_every) == 0;
    const bool dropped = logged && opt.sensors.drop_probability > 0.0 &&
                         noise.uniform() < opt.sensors.drop_probability;
    if (logged && !dropped) {
      t_log.push_back(t);
      rows_q.push_back(q_meas);
      rows_dq.push_back(dq_meas);
      VectorXd i_meas(n), tau_meas(n);
      for (int j = 0; j < n; ++j) {
        const double sigma =
            opt.sensors.current_noise * (rated_current[j] > 0 ? rated_current[j] : torque_limit[j]);
        if (opt.sensors.log_current) {
          i_meas[j] = quantize(tau_m[j] / gains[j] + sigma * noise.normal(),
                               opt.sensors.current_resolution);
          tau_meas[j] = gains[j] * i_meas[j];
        } else {
          tau_meas[j] = tau_m[j] + sigma * noise.normal();
          i_meas[j] = 0.0;
        }
      }
      rows_tau.push_back(tau_meas);
      rows_i.push_back(i_meas);
      rows_dqd.push_back(dq_d);
      rows_qd.push_back(q_d);
      rows_tf.push_back(tf_acc / opt.substeps);
      rows_tc.push_back(tc_acc / opt.substeps);
      rows_contact.push_back(in_contact ? 1.0 : 0.0);
      if (opt.warmup) rows_temp.push_back(temp);
      if (torque_sensor) {
        rows_tj.push_back(tj_acc / opt.substeps);
        VectorXd tj_meas = rows_tj.back();
        for (int j = 0; j < n; ++j) tj_meas[j] += tj_sigma[j] * tj_noise.normal();
        rows_tj_meas.push_back(tj_meas);
      }
    } else if (dropped) {
      ++res.dropped_samples;
    }
  }

  /// The contact truth in time order, and the log from the rows.
  void assemble() {
    res.contacts.insert(res.contacts.end(), obstacle_events.begin(), obstacle_events.end());
    std::stable_sort(
        res.contacts.begin(), res.contacts.end(),
        [](const ContactTruth& a, const ContactTruth& b) { return a.onset < b.onset; });
    const auto N = static_cast<Eigen::Index>(t_log.size());
    Log& log = res.log;
    log.n_joints = n;
    log.t = t_log;
    auto pack = [&](const std::vector<VectorXd>& rows) {
      MatrixXd out(n, N);
      for (Eigen::Index k = 0; k < N; ++k) out.col(k) = rows[static_cast<std::size_t>(k)];
      return out;
    };
    log.q = pack(rows_q);
    log.dq = pack(rows_dq);
    log.tau = pack(rows_tau);
    log.dq_des = pack(rows_dqd);
    log.q_des = pack(rows_qd);
    log.has_dq_des = log.has_q_des = true;
    log.contact = rows_contact;
    log.tau_from_current = opt.sensors.log_current;
    res.current = pack(rows_i);
    res.tau_f = pack(rows_tf);
    res.tau_c = pack(rows_tc);
    if (opt.warmup) {
      log.has_temperature = true;
      log.temperature = pack(rows_temp);
    }
    if (torque_sensor) {
      log.has_tau_j = true;
      log.tau_j = pack(rows_tj_meas);
      res.tau_j_true = pack(rows_tj);
    }
    update_time_steps(log);
  }

  const RobotModel& model;
  const SimOptions& opt;
  const int n;
  std::unique_ptr<mjModel, MjDeleter> m;
  std::unique_ptr<mjData, MjDeleter> d;
  std::vector<int> dof, qadr;  // MuJoCo's dof and qpos addresses of the chain's joints
  DynamicsWorkspace ws;
  std::unique_ptr<DynamicsWorkspace> ws_ctrl;  // the controller's model's, when it has its own
  Eigen::Isometry3d world_base = Eigen::Isometry3d::Identity();
  Noise noise;
  SimResult res;
  int obstacle_geom = -1;
  VectorXd gains, torque_limit, rated_current;
  VectorXd q_d, dq_d, ddq_d;  // the trajectory at t
  double wn = 0.0;            // controller bandwidth, rad/s
  std::vector<ForcePulse> pulses;
  std::vector<bool> stuck;
  double period = 0.0;
  double enc_step = 0.0;  // encoder step, rad (0: ideal)
  std::vector<double> t_log;
  std::vector<VectorXd> rows_q, rows_dq, rows_tau, rows_i, rows_dqd, rows_qd, rows_tf, rows_tc;
  std::vector<double> rows_contact;
  std::vector<VectorXd> rows_temp;
  bool torque_sensor = false;
  std::vector<VectorXd> rows_tj, rows_tj_meas;
  VectorXd tj_acc, tj_sigma;
  Noise tj_noise;
  MatrixXd Mf;
  std::vector<mjtNum> mbuf;
  std::vector<mjtNum> jacp;
  VectorXd tau_m, f_applied, tau_ext, known, tf_acc, tc_acc;
  VectorXd temp;   // joint temperatures at this control period, °C (NaN: no warm-up model)
  VectorXd tau_l;  // transmitted torque tau_m - tau_f of the last physics step, N·m
  VectorXd q_meas_prev, dq_filt;
  std::optional<Eigen::LLT<MatrixXd>> llt;    // sized in reserve_rows
  VectorXd q_true, dq_true, q_meas, dq_meas;  // sensors at t
  bool first = true;
  bool in_contact = false;  // in this control period
  bool obstacle_open = false;
  std::vector<ContactTruth> obstacle_events;
  std::size_t cycle = 0;
};

}  // namespace

SimResult simulate(const RobotModel& model, const SimOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  if (!(opt.rate > 0.0) || opt.substeps < 1 || !(opt.duration > 0.0))
    throw InputError("simulate: rate, substeps and duration must be positive");
  SimRun run(model, opt);
  run.load_mujoco();
  run.place_base();
  run.make_truth();
  Trajectory traj = opt.trajectory ? *opt.trajectory
                                   : make_trajectory(model, opt.excitation, opt.duration,
                                                     run.noise.engine(), opt.whole_patterns);
  if (traj.dof() != model.dof())
    throw InputError(fmt::format("simulate: the trajectory has {} joints, the robot {}", traj.dof(),
                                 model.dof()));
  run.res.holds = traj.holds();
  run.add_obstacle(traj);
  if (opt.payload) {
    add_payload(run.m.get(), run.body_of(model.dof()), model.tip_offset(), *opt.payload);
    mj_setConst(run.m.get(), run.d.get());
  }
  run.drive_limits();
  traj.eval(0.0, run.q_d, run.dq_d, run.ddq_d);
  const VectorXd q0 = opt.initial_pose.value_or(run.q_d);
  run.make_pulses(traj);
  run.reset_state(q0);
  run.reserve_rows(traj, q0);

  double t = 0.0;
  const double t_end = traj.duration();
  if (opt.log_every < 1) throw InputError("simulate: log_every must be >= 1");
  double next_report = 1.0;  // s of simulated time
  while (t <= t_end + 1e-12) {
    if (opt.progress && t >= next_report) {
      opt.progress(t, t_end);
      next_report += 1.0;
    }
    double dt = run.period;
    if (opt.sensors.timing_jitter > 0.0)
      dt = std::clamp(run.period + opt.sensors.timing_jitter * run.noise.normal(), 0.5 * run.period,
                      1.5 * run.period);
    run.thermal(t);
    run.sense();
    run.control(traj, t);
    run.physics(t, dt);
    run.record(t);
    t += dt;
  }
  run.assemble();
  run.res.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return std::move(run.res);
}

}  // namespace ident::sim
