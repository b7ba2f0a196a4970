// ident simulate: a log with known truth (MuJoCo, ground-truth friction, payload, contacts).

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include "commands.hpp"
#include "progress.hpp"
#include "flag_enum.hpp"
#include "ident/core/atomic_file.hpp"
#include "ident/core/error.hpp"
#include "ident/dynamics/dynamics_output.hpp"
#include "ident/excite/excitation.hpp"
#include "ident/observe/friction_yaml.hpp"
#include "ident/runtime/detector_config.hpp"
#include "ident/runtime/reaction.hpp"
#include "ident/sim/perturb.hpp"
#include "ident/sim/reaction_loop.hpp"
#include "ident/sim/simulator.hpp"
#include "ident/sim/trajectory_file.hpp"

namespace ident::app {

namespace {

/// `<stem>.urdf` beside a robot.yaml path (stem without .robot.yaml / .yaml / .yml).
std::string urdf_beside(const std::string& robot_yaml) {
  const std::filesystem::path p(robot_yaml);
  std::string stem = p.filename().string();
  for (const std::string suffix : {".robot.yaml", ".yaml", ".yml"}) {
    if (stem.size() > suffix.size() &&
        stem.compare(stem.size() - suffix.size(), suffix.size(), suffix) == 0) {
      stem.resize(stem.size() - suffix.size());
      break;
    }
  }
  return (p.parent_path() / (stem + ".urdf")).string();
}

/// One value for every joint, or one per joint (`flag` names the option in the error).
Eigen::VectorXd per_joint(const std::vector<double>& v, int n, const char* flag) {
  if (v.size() == 1) return Eigen::VectorXd::Constant(n, v.front());
  if (static_cast<int>(v.size()) != n)
    throw UsageError(
        fmt::format("{}: expected 1 value or {} (one per joint), got {}", flag, n, v.size()));
  return Eigen::Map<const Eigen::VectorXd>(v.data(), n);
}

/// The warm-up temperatures and the friction terms of the options (docs/simulator.md).
void friction_that_changes(const SimulateOptions& o, int n, sim::SimOptions& s) {
  if (!o.temperature_start.empty() || !o.temperature_rise.empty() || !o.warmup_time.empty()) {
    sim::WarmUp w;
    w.start = o.temperature_start.empty()
                  ? Eigen::VectorXd::Constant(n, o.reference_temperature)
                  : per_joint(o.temperature_start, n, "--temperature-start");
    w.rise = o.temperature_rise.empty() ? Eigen::VectorXd::Zero(n)
                                        : per_joint(o.temperature_rise, n, "--temperature-rise");
    w.time_constant = o.warmup_time.empty() ? Eigen::VectorXd::Constant(n, 600.0)
                                            : per_joint(o.warmup_time, n, "--warmup-time");
    if (!(w.time_constant.array() > 0.0).all()) throw UsageError("--warmup-time: must be > 0");
    s.warmup = w;
  }
  if (!o.temperature_coefficient.empty()) {
    s.friction_terms.temperature_coefficient =
        per_joint(o.temperature_coefficient, n, "--temperature-coefficient");
  }
  s.friction_terms.reference_temperature = o.reference_temperature;
  if (!o.load_friction.empty()) {
    const Eigen::VectorXd mu = per_joint(o.load_friction, n, "--load-friction");
    if ((mu.array() < 0.0).any()) throw UsageError("--load-friction: must be >= 0");
    s.friction_terms.load = mu;
  }
  if (o.stribeck_exponent > 0.0) s.friction_terms.stribeck_exponent = o.stribeck_exponent;
}

/// SimOptions from the command's options (`model`: the robot simulated, `nominal`: the
/// controller's).
sim::SimOptions sim_options(const SimulateOptions& o, const RobotModel& nominal,
                            const RobotModel& model) {
  sim::SimOptions s;
  s.excitation = flag_enum<sim::Excitation>("--excitation", o.excitation);
  s.duration = o.duration;
  s.whole_patterns = o.whole_patterns;
  s.rate = o.rate;
  s.log_every = o.log_every;
  s.substeps = o.substeps;
  s.seed = o.seed;
  s.friction_form = flag_enum<sim::FrictionForm>("--friction-model", o.friction_model);
  s.stribeck = o.stribeck;
  s.friction_enabled = !o.no_friction;
  if (o.payload_mass > 0.0) {
    sim::Payload p;
    p.mass = o.payload_mass;
    if (!o.payload_com.empty())
      p.com = Eigen::Vector3d(o.payload_com[0], o.payload_com[1], o.payload_com[2]);
    if (!o.payload_inertia.empty()) {
      if (o.payload_inertia.size() != 3 && o.payload_inertia.size() != 6)
        throw UsageError("--payload-inertia: expected 3 or 6 values");
      const auto& v = o.payload_inertia;
      p.inertia << v[0], 0, 0, 0, v[1], 0, 0, 0, v[2];
      if (v.size() == 6) {
        p.inertia(0, 1) = p.inertia(1, 0) = v[3];
        p.inertia(0, 2) = p.inertia(2, 0) = v[4];
        p.inertia(1, 2) = p.inertia(2, 1) = v[5];
      }
    }
    s.payload = p;
  } else if (!o.payload_com.empty() || !o.payload_inertia.empty()) {
    throw UsageError("--payload-com/--payload-inertia need --payload-mass > 0");
  }
  s.random_pulses = o.pulses >= 0 ? o.pulses
                                  : (s.excitation == sim::Excitation::kCollision
                                         ? static_cast<int>(std::max(1.0, o.duration / 10.0))
                                         : 0);
  s.random_pulse_force = o.pulse_force;
  s.pulse_body = o.pulse_body;
  if (o.pulse_body > model.dof())
    throw UsageError(fmt::format("--pulse-body: the robot has bodies 1..{}", model.dof()));
  if (!o.obstacle_at.empty()) {
    sim::Obstacle ob;
    ob.at_time = o.obstacle_at.front();
    ob.radius = o.obstacle_radius;
    s.obstacle = ob;
  }
  s.sensors.current_noise = o.current_noise;
  s.sensors.encoder_counts_per_rev = o.encoder_counts;
  s.sensors.velocity_filter_hz = o.velocity_filter;
  s.sensors.timing_jitter = o.jitter;
  s.sensors.drop_probability = o.drop;
  s.sensors.log_current = !o.log_torque;
  s.sensors.torque_sensor = o.torque_sensor;
  s.sensors.torque_sensor_noise = o.torque_sensor_noise;
  s.controller.model_error = o.model_error;
  s.controller.bandwidth_hz = o.bandwidth;
  s.truth_columns = o.truth_columns;
  if (!o.friction_truth.empty()) {
    std::vector<std::string> names;
    for (const auto& d : nominal.drives()) names.push_back(d.name);
    s.friction = sim::read_friction_truth(o.friction_truth, names);
  }
  friction_that_changes(o, model.dof(), s);
  return s;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// --trajectory: traj.csv (rows, interpolated) or traj.yaml (the closed form of `ident excite`,
/// sampled at the control rate), checked against the nominal robot (docs/simulator.md).
sim::Trajectory read_trajectory_file(const std::string& path, const RobotModel& nominal,
                                     double rate) {
  if (!ends_with(path, ".yaml") && !ends_with(path, ".yml"))
    return sim::read_trajectory_csv(path, nominal);
  const excite::Excitation e = excite::read_trajectory_yaml(path, nominal.dof());
  const excite::TrajectorySamples ts = excite::sample(e, rate);
  return sim::trajectory_from_samples(path, nominal, ts.t, ts.q, ts.dq, ts.ddq);
}

/// truth.yaml's path: --truth, or the log's path with .csv replaced by .truth.yaml.
std::string truth_path(const SimulateOptions& o) {
  std::string truth = o.truth;
  if (truth.empty()) {
    truth = o.out;
    if (truth.size() > 4 && truth.compare(truth.size() - 4, 4, ".csv") == 0)
      truth.resize(truth.size() - 4);
    truth += ".truth.yaml";
  }
  if (truth == o.out) throw UsageError("--truth: must differ from --out");
  return truth;
}

/// --perturb-inertials: the perturbed model written to --write-true-robot and its URDF.
void write_perturbed_model(const SimulateOptions& o, const RobotModel& nominal,
                           const std::string& true_urdf) {
  // The perturbed model in the files `ident dynamics` writes (same layout of pi), then loaded
  // back: the simulation runs on exactly what the files say.
  DynamicsFitResult pert;
  pert.corrected.pi = sim::perturb_inertials(nominal, o.perturb_inertials.front());
  DynamicsOutputInputs di;
  di.model = &nominal;
  di.fit = &pert;
  di.urdf_file_name = std::filesystem::path(true_urdf).filename().string();
  std::string yaml = format_corrected_robot_yaml(di);
  const std::size_t body = yaml.find("\nurdf:");
  yaml = fmt::format(
      "format: ident-robot/1\n# written by ident simulate --perturb-inertials {} from {} "
      "(docs/simulator.md):\n"
      "# a TRUE model unlike that URDF: inertials and armatures perturbed.\n# command: {}{}",
      o.perturb_inertials.front(), o.robot, o.command, yaml.substr(body));
  OutputSet files({o.robot, nominal.urdf_path()});
  files.add(o.write_true_robot, yaml);
  files.add(true_urdf, format_corrected_urdf(di));
  files.commit();
}

/// --reaction: the runtime detector and the reaction law in the control loop, hooked into `s`.
void add_reaction_loop(const SimulateOptions& o, const RobotModel& nominal, const RobotModel& model,
                       sim::SimOptions& s, std::optional<sim::ReactionLoop>& loop) {
  const int n = model.dof();
  runtime::FrictionSet friction;
  runtime::DetectorConfig dc;
  std::optional<FrictionFile> ff;
  if (!o.friction_file.empty()) {
    ff = read_friction_yaml(o.friction_file);
    friction = runtime::friction_set(*ff);
    dc = runtime::detector_config(*ff);  // the observer the friction was fitted with
  } else {
    friction.joints.assign(static_cast<std::size_t>(n), JointFrictionParameters{});
    friction.velocity_deadband = Eigen::VectorXd::Constant(n, 1e-3);
  }
  if (!o.detector_file.empty()) {
    dc = runtime::read_detector_yaml(o.detector_file, n).config;
    if (ff) runtime::check_same_observer(dc, o.detector_file, *ff, o.friction_file);
  } else {
    Eigen::VectorXd th(n);
    for (int j = 0; j < n; ++j) {
      const auto& lim = model.drives()[static_cast<std::size_t>(j)].torque_limit;
      if (!lim)
        throw UsageError(
            fmt::format("joint {} has no torque_limit in {}: give --detector", j + 1, o.robot));
      th[j] = 0.1 * *lim;  // Cho et al. 2012: 10 % of the rated torque
    }
    dc.thresholds = {th, th, Eigen::VectorXd::Zero(n)};
  }
  const runtime::ReactionMode mode = *runtime::parse_reaction_mode(o.reaction);
  try {
    loop.emplace(nominal, friction, dc,
                 runtime::default_reaction_params(
                     mode, sim::inertia_diagonal(nominal, Eigen::VectorXd::Zero(n))),
                 s);
  } catch (const std::invalid_argument& e) {
    throw InputError(
        fmt::format("{}: {}", o.friction_file.empty() ? o.robot : o.friction_file, e.what()));
  }
  s.control_hook = &*loop;
}

/// The one-line summary of the run on stdout (and the in-loop detector's outcome).
void print_summary(const SimulateOptions& o, const sim::SimOptions& s, const sim::SimResult& r,
                   const std::string& truth, const sim::ReactionLoop* loop) {
  const double span = r.log.n_samples() > 1 ? r.log.t.back() - r.log.t.front() : 0.0;
  std::fprintf(stdout, "%s",
               fmt::format("wrote {} ({} samples, {:.1f} s, {} contacts) and {}\nsimulated in "
                           "{:.2f} s ({:.0f}x real time); {} breakaways, {} stops\n",
                           o.out, r.log.n_samples(), span, r.contacts.size(), truth, r.wall_seconds,
                           r.wall_seconds > 0 ? span / r.wall_seconds : 0.0, r.breakaway_events,
                           r.stick_events)
                   .c_str());
  if (loop != nullptr) {
    const auto& tr = loop->trace();
    if (tr.t_detect) {
      std::fprintf(
          stdout, "%s",
          fmt::format(
              "detector: collision at t = {:.3f} s (joint {}), reaction {} from t = {:.3f} s\n",
              *tr.t_detect, tr.isolated, o.reaction, *tr.t_detect + 1.0 / s.rate)
              .c_str());
    } else {
      std::fprintf(stdout, "detector: no collision detected (reaction %s never engaged)\n",
                   o.reaction.c_str());
    }
  }
}

}  // namespace

int run_simulate(const SimulateOptions& o) {
  const RobotModel nominal = RobotModel::load(o.robot);
  // A true model unlike the URDF (docs/simulator.md): the physics runs on it, the controller and
  // any in-loop detector keep the nominal robot.
  if (!o.true_robot.empty() && !o.perturb_inertials.empty())
    throw UsageError("--true-robot and --perturb-inertials exclude each other");
  if (o.write_true_robot.empty() != o.perturb_inertials.empty())
    throw UsageError("--perturb-inertials and --write-true-robot go together");
  std::optional<RobotModel> true_model;
  if (!o.true_robot.empty()) true_model.emplace(RobotModel::load(o.true_robot));
  const std::string true_urdf = o.write_true_robot.empty() ? "" : urdf_beside(o.write_true_robot);
  const RobotModel& model = true_model ? *true_model : nominal;
  sim::SimOptions s = sim_options(o, nominal, model);
  if (!o.trajectory.empty()) s.trajectory = read_trajectory_file(o.trajectory, nominal, o.rate);

  const std::string truth = truth_path(o);
  // Both outputs checked before the simulation runs (not an input, distinct, folder writable).
  std::vector<std::string> outs{o.out, truth};
  if (!o.write_true_robot.empty()) outs.insert(outs.end(), {o.write_true_robot, true_urdf});
  check_outputs(outs, {o.robot, nominal.urdf_path(), model.robot_yaml_path(), model.urdf_path()});
  if (!o.perturb_inertials.empty()) {
    write_perturbed_model(o, nominal, true_urdf);
    true_model.emplace(RobotModel::load(o.write_true_robot));
  }
  const RobotModel& sim_model = true_model ? *true_model : nominal;
  if (true_model) s.controller_model = &nominal;

  // The runtime detector and a reaction in the control loop (docs/detector.md, "Reactions").
  std::optional<sim::ReactionLoop> loop;
  if (o.reaction.empty() && (!o.friction_file.empty() || !o.detector_file.empty()))
    throw UsageError("--friction/--detector need --reaction");
  if (!o.reaction.empty()) {
    add_reaction_loop(o, nominal, model, s, loop);
  }

  Progress progress;
  s.progress = [&progress](double t, double t_end) {
    progress.stage(fmt::format("simulating: {:.0f} of {:.0f} s", t, t_end));
  };
  const sim::SimResult r = sim::simulate(sim_model, s);
  progress.stage("writing");
  {
    // The log and its truth land together: a SIGINT/SIGTERM during the two writes is acted on
    // after both, and a failed truth write takes the log with it.
    DeferSignals hold;
    sim::write_sim_log(o.out, r, s, o.command);
    try {
      sim::write_truth(truth, sim_model, r, s, o.command);
    } catch (...) {
      std::remove(o.out.c_str());
      throw;
    }
  }
  progress.clear();
  print_summary(o, s, r, truth, loop ? &*loop : nullptr);
  if (o.trajectory.empty() && !o.whole_patterns && r.log.n_samples() > 1) {
    const double span = r.log.t.back() - r.log.t.front();
    if (std::abs(span - o.duration) > 1.5 * o.log_every / o.rate)
      std::fprintf(stderr, "%s",
                   fmt::format("note: the log is {:.2f} s for --duration {:g}: the trajectory "
                               "ends with the last whole segment that fits\n",
                               span, o.duration)
                       .c_str());
  }
  return 0;
}

}  // namespace ident::app
