// ident: command-line entry point. Parses options (CLI11 lives in this file only), runs the
// subcommand, maps failures to exit codes: 0 success, 1 bad input or failure, 2 usage error.

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cctype>
#include <cstdio>
#include <optional>
#include <string>

#include "calibrate_options.hpp"
#include "commands.hpp"
#include "usage.hpp"
#include "detect_options.hpp"
#include "friction_options.hpp"
#include "payload_options.hpp"
#include "dynamics_options.hpp"
#include "validate_options.hpp"
#include "ident/core/atomic_file.hpp"
#include "ident/core/error.hpp"
#include "ident/core/memory.hpp"
#include "ident/core/parallel.hpp"
#include "ident/observe/fit_method.hpp"
#include "ident/observe/friction_source.hpp"
#include "ident/observe/regressor_kind.hpp"
#include "ident/fit/rest_samples.hpp"
#include "ident/observe/velocity_source.hpp"
#include "ident/observe/discretization.hpp"
#include "ident/observe/friction_model_type.hpp"
#include "ident/observe/torque_timing.hpp"

using namespace ident::app;

namespace {
constexpr const char* kDropInvalidRowsHelp =
    "drop rows that cannot be real samples instead of failing, and list them: |q| > 100 rad, "
    "|dq| > 100 rad/s, |tau| > 1e5 N·m, |i| > 1e4 A, time not after the previous row, or a joint "
    "moved more than 2 x its URDF velocity limit x dt + 0.05 rad from its neighbours "
    "(docs/formats.md)";

/// Accepts the names of E ('-' read as '_', docs/formats.md "Enum spellings"); --help lists the
/// names, and a name typed wrong is answered with the likely one ("did you mean huber?").
template <typename E>
CLI::Validator enum_choice() {
  std::string names;
  std::vector<std::string> list;
  for (const auto& entry : ident::EnumNames<E>::kNames) {
    names += (names.empty() ? "" : ",") + std::string(entry.second);
    list.emplace_back(entry.second);
  }
  return CLI::Validator(
      [names, list](std::string& value) -> std::string {
        const std::optional<E> e = ident::parse<E>(value);
        if (!e) {
          const std::optional<std::string> guess = closest_name(value, list);
          return fmt::format("{} not in {{{}}}{}", value, names,
                             guess ? ": did you mean " + *guess + "?" : "");
        }
        value = ident::to_string(*e);
        return "";
      },
      "{" + names + "}");
}

/// `ident detect --source`: sensorless or torque_sensor ('-' read as '_', as friction's --source),
/// stored as DetectOptions::mode spells it (motor, joint-torque).
CLI::Validator detect_source_choice() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        const std::optional<ident::FrictionSource> s = ident::parse<ident::FrictionSource>(value);
        if (!s) return fmt::format("{} not in {{sensorless,torque_sensor}}", value);
        value = *s == ident::FrictionSource::kSensorless ? "motor" : "joint-torque";
        return "";
      },
      "{sensorless,torque_sensor}");
}

/// Where the subcommand is named in `args` (argv without argv[0]): the first word that is not
/// an option; args.size() when there is none.
std::size_t subcommand_index(const std::vector<std::string>& args) {
  for (std::size_t k = 0; k < args.size(); ++k)
    if (args[k].empty() || args[k][0] != '-') return k;
  return args.size();
}

CLI::App* find_subcommand(CLI::App& app, const std::string& name) {
  for (CLI::App* c : app.get_subcommands([](CLI::App*) { return true; }))
    if (c->get_name() == name) return c;
  return nullptr;
}

/// The mistake behind a failed parse, when it is a name typed wrong: a subcommand that does not
/// exist or an option the subcommand does not have, with the closest name ("did you mean
/// --robot?"). CLI11 reports the first failed check instead (`--robot is required` for
/// `--robto`), so the words are checked here first.
std::optional<std::string> typo_message(CLI::App& app, const std::vector<std::string>& args) {
  const std::size_t at = subcommand_index(args);
  if (at == args.size()) return std::nullopt;
  CLI::App* sub = nullptr;
  std::vector<std::string> commands;
  for (CLI::App* c : app.get_subcommands([](CLI::App*) { return true; })) {
    commands.push_back(c->get_name());
    if (c->get_name() == args[at]) sub = c;
  }
  if (!sub) {
    if (const auto guess = closest_name(args[at], commands))
      return fmt::format("unknown subcommand '{}': did you mean {}?", args[at], *guess);
    std::string all;
    for (const std::string& c : commands) all += (all.empty() ? "" : ", ") + c;
    return fmt::format("unknown subcommand '{}' (the subcommands: {})", args[at], all);
  }
  std::vector<std::string> options;
  for (const CLI::Option* o : sub->get_options())
    for (const std::string& name : o->get_lnames()) options.push_back("--" + name);
  for (std::size_t k = at + 1; k < args.size(); ++k) {
    const std::string& word = args[k];
    if (word == "--") break;
    const bool long_option = word.size() > 2 && word.rfind("--", 0) == 0;
    // "-robot": a long option typed with one dash (not a negative number, not -h).
    const bool one_dash = word.size() > 2 && word[0] == '-' && word[1] != '-' &&
                          std::isalpha(static_cast<unsigned char>(word[1]));
    if (!long_option && !one_dash) continue;
    const std::string name = long_option ? word.substr(0, word.find('=')) : "-" + word;
    if (sub->get_option_no_throw(name) || app.get_option_no_throw(name)) {
      if (one_dash) return fmt::format("unknown option {}: did you mean {}?", word, name);
      continue;
    }
    if (one_dash) continue;
    if (const auto guess = closest_name(name, options))
      return fmt::format("unknown option {}: did you mean {}?", name, *guess);
    std::string elsewhere;  // the subcommands that have it
    for (CLI::App* c : app.get_subcommands([](CLI::App*) { return true; }))
      if (c->get_option_no_throw(name))
        elsewhere += (elsewhere.empty() ? "" : ", ") + c->get_name();
    if (!elsewhere.empty())
      return fmt::format("unknown option {} for '{}' (an option of {})", name, sub->get_name(),
                         elsewhere);
    return fmt::format("unknown option {}", name);
  }
  return std::nullopt;
}

/// --threads N on a subcommand: the threads of the parallel steps (ident/core/parallel.hpp).
void add_threads_option(CLI::App* cmd) {
  cmd->add_option_function<int>(
         "--threads", [](int n) { ident::set_thread_count(n); },
         "threads for the parallel steps (default 0: every core); results do not depend on it")
      ->check(CLI::NonNegativeNumber);
}

/// `ident inspect`: its options, bound to `inspect`.
CLI::App* add_inspect_command(CLI::App& app, InspectOptions& inspect) {
  auto* cmd_inspect = app.add_subcommand(
      "inspect", "Print the robot's chain, joints and masses, and M, g, C dq, C^T dq at a state");
  cmd_inspect->add_option("--robot", inspect.robot, "robot.yaml (docs/formats.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd_inspect->add_option("--q", inspect.q, "joint positions q1,..,qn in rad (default: zeros)")
      ->delimiter(',');
  cmd_inspect
      ->add_option("--dq", inspect.dq, "joint velocities dq1,..,dqn in rad/s (default: zeros)")
      ->delimiter(',');
  cmd_inspect->add_option("--format", inspect.format, "output format")
      ->check(CLI::IsMember({"text", "yaml"}))
      ->capture_default_str();
  return cmd_inspect;
}

/// `ident simulate`'s sensor and controller options (noise, encoder, filter, timing, controller).
void add_simulate_sensor_options(CLI::App* cmd_sim, SimulateOptions& sim) {
  cmd_sim
      ->add_option("--current-noise", sim.current_noise,
                   "current noise sigma as a fraction of the rated current")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd_sim
      ->add_option("--encoder-counts", sim.encoder_counts,
                   "encoder counts per joint revolution (0: no quantization)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd_sim
      ->add_option("--velocity-filter", sim.velocity_filter,
                   "low-pass cut-off of the velocity estimate, Hz (0: true velocity)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd_sim->add_option("--jitter", sim.jitter, "sigma of the control period's variation, s")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd_sim->add_option("--drop", sim.drop, "probability that a sample is missing from the log")
      ->check(CLI::Range(0.0, 0.5))
      ->capture_default_str();
  cmd_sim->add_flag("--log-torque", sim.log_torque,
                    "log joint torques tau<j> instead of motor currents i<j>");
  cmd_sim->add_flag("--torque-sensor", sim.torque_sensor,
                    "also log joint torque sensors tau_j<j>: the torque after the gear, tau_m - "
                    "tau_f - armature q''");
  cmd_sim
      ->add_option("--torque-sensor-noise", sim.torque_sensor_noise,
                   "joint torque sensor noise sigma as a fraction of the joint's torque_limit")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd_sim
      ->add_option("--model-error", sim.model_error,
                   "relative error of the controller's feed-forward model")
      ->capture_default_str();
  cmd_sim->add_option("--bandwidth", sim.bandwidth, "position controller bandwidth, Hz")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_sim->add_flag(
      "--truth-columns", sim.truth_columns,
      "also log the true friction tau_f<j> and contact torque tau_c<j> (u = tau_f + tau_c)");
}

/// ident simulate's friction that changes (docs/simulator.md): Stribeck dip, warm-up
/// temperature and the coefficients it scales, load-dependent Coulomb friction.
void add_simulate_terms_options(CLI::App* cmd_sim, SimulateOptions& sim) {
  cmd_sim->add_flag("--stribeck", sim.stribeck,
                    "add a Stribeck dip from static to Coulomb friction");
  cmd_sim
      ->add_option("--stribeck-exponent", sim.stribeck_exponent,
                   "exponent delta of the Stribeck dip exp(-(|dq|/v_s)^delta) (default: 2, or the "
                   "--friction-truth's)")
      ->check(CLI::PositiveNumber);
  cmd_sim
      ->add_option("--temperature-start", sim.temperature_start,
                   "joint temperature at t = 0, °C, one value or one per joint: switches the "
                   "warm-up model and the temp<j> columns on (default: --reference-temperature)")
      ->delimiter(',');
  cmd_sim
      ->add_option("--temperature-rise", sim.temperature_rise,
                   "warm-up: T = start + rise (1 - exp(-t / warmup-time)), °C, one or per joint "
                   "(default 0)")
      ->delimiter(',');
  cmd_sim
      ->add_option("--warmup-time", sim.warmup_time,
                   "warm-up time constant, s, one or per joint (default 600)")
      ->delimiter(',');
  cmd_sim
      ->add_option("--temperature-coefficient", sim.temperature_coefficient,
                   "k, 1/°C, one or per joint: friction scaled by 1 + k (T - T_ref), i.e. every "
                   "parameter p gets p_T = k p (e.g. -0.01: -20 % over 20 °C)")
      ->delimiter(',');
  cmd_sim
      ->add_option("--reference-temperature", sim.reference_temperature,
                   "T_ref of --temperature-coefficient, °C")
      ->capture_default_str();
  cmd_sim
      ->add_option("--load-friction", sim.load_friction,
                   "mu, one or per joint: Coulomb friction grows by mu |tau_l| (tau_l the "
                   "transmitted torque, tau_m - tau_f)")
      ->delimiter(',');
}

/// ident friction's optional friction terms (docs/identification.md §10).
void add_friction_terms_options(CLI::App* cmd_fr, FrictionOptions& fr) {
  cmd_fr->add_option(
      "--terms", fr.terms,
      "optional friction terms on top of the model, comma-separated: stribeck "
      "(low-speed curve from static to Coulomb, v_s fitted), temperature (every "
      "parameter linear in the joint temperature, needs temp<j> columns), load "
      "(Coulomb + mu |transmitted torque|); with --validate, a table of each term's held-out "
      "error; docs/identification.md");
  cmd_fr->add_option("--reference-temperature", fr.reference_temperature,
                     "°C: reference temperature T_ref of the temperature term (default: per joint "
                     "the mean temperature of its fit samples, to 0.1 °C)");
}

/// `ident simulate`: its options, bound to `sim`.
CLI::App* add_simulate_command(CLI::App& app, SimulateOptions& sim) {
  auto* cmd_sim = app.add_subcommand("simulate",
                                     "Simulate a robot (MuJoCo) with known friction, payload and "
                                     "contacts; write a log and its truth.yaml");
  cmd_sim->add_option("--robot", sim.robot, "robot.yaml (docs/formats.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd_sim->add_option("--out", sim.out, "log to write (CSV, docs/formats.md)")->required();
  cmd_sim->add_option("--truth", sim.truth,
                      "ground truth to write (default: the log's name with .truth.yaml)");
  cmd_sim
      ->add_option("--excitation", sim.excitation,
                   "trajectory: friction (velocity ladder + Fourier + point-to-point with rests), "
                   "payload (~10 static poses), collision (point-to-point with contacts), fourier")
      ->check(CLI::IsMember({"friction", "payload", "collision", "fourier"}))
      ->capture_default_str();
  cmd_sim
      ->add_option("--duration", sim.duration,
                   "length, s, to within one trajectory segment (a note says when it is shorter)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_sim->add_flag("--whole-patterns", sim.whole_patterns,
                    "complete every pattern of the excitation, --duration being a minimum (how "
                    "the shipped datasets were made)");
  cmd_sim
      ->add_option("--trajectory", sim.trajectory,
                   "follow this trajectory instead of --excitation: a traj.csv (t,q<j>,dq<j>,"
                   "ddq<j>) or the traj.yaml of ident excite (docs/simulator.md)")
      ->check(CLI::ExistingFile);
  cmd_sim->add_option("--rate", sim.rate, "control rate, Hz")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_sim
      ->add_option("--log-every", sim.log_every,
                   "log every n-th control sample (log rate = rate / n)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd_sim->add_option("--substeps", sim.substeps, "physics steps per control period")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd_sim
      ->add_option("--seed", sim.seed, "random seed (trajectory, friction truth, noise, contacts)")
      ->capture_default_str();
  cmd_sim->add_option("--friction-model", sim.friction_model, "form of the true friction law")
      ->check(CLI::IsMember({"paper", "odd", "asymmetric"}))
      ->capture_default_str();
  add_simulate_terms_options(cmd_sim, sim);
  cmd_sim->add_flag("--no-friction", sim.no_friction, "simulate without friction");
  cmd_sim->add_option("--payload-mass", sim.payload_mass, "payload on the tip link, kg (0: none)")
      ->check(CLI::NonNegativeNumber);
  cmd_sim
      ->add_option("--payload-com", sim.payload_com,
                   "payload centre of mass x,y,z in the tip frame, m")
      ->delimiter(',')
      ->expected(3);
  cmd_sim
      ->add_option("--payload-inertia", sim.payload_inertia,
                   "payload inertia about its com: ixx,iyy,izz[,ixy,ixz,iyz], kg·m²")
      ->delimiter(',');
  cmd_sim->add_option(
      "--pulses", sim.pulses,
      "random contact force pulses (default: 6 per minute with --excitation collision, else 0)");
  cmd_sim
      ->add_option("--pulse-force", sim.pulse_force,
                   "peak force of the random pulses, N (varied +-30 %)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_sim
      ->add_option("--pulse-body", sim.pulse_body,
                   "put the random pulses on this body (joint index 1..n whose link is pushed; "
                   "default: random among 2..n)")
      ->check(CLI::NonNegativeNumber);
  cmd_sim
      ->add_option("--obstacle-at", sim.obstacle_at,
                   "place a sphere where the tip is commanded to be at this time, s: the robot "
                   "runs into it (MuJoCo contact)")
      ->expected(1);
  cmd_sim->add_option("--obstacle-radius", sim.obstacle_radius, "radius of that sphere, m")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  add_simulate_sensor_options(cmd_sim, sim);
  cmd_sim
      ->add_option(
          "--reaction", sim.reaction,
          "run the runtime collision detector in the control loop and switch to this reaction when "
          "it fires: none|stop|withdraw|reflex|float|damper|spring-damper|admittance "
          "(docs/detector.md)")
      ->check(CLI::IsMember({"none", "stop", "withdraw", "reflex", "float", "damper",
                             "spring-damper", "admittance"}));
  cmd_sim
      ->add_option(
          "--friction", sim.friction_file,
          "friction.yaml for the in-loop detector (with --reaction; default: no friction model)")
      ->check(CLI::ExistingFile);
  cmd_sim
      ->add_option("--detector", sim.detector_file,
                   "detector.yaml for the in-loop detector (with --reaction; default: thresholds "
                   "10 % of torque_limit)")
      ->check(CLI::ExistingFile);
  cmd_sim
      ->add_option("--true-robot", sim.true_robot,
                   "simulate the physics with this robot.yaml (its URDF's inertials, its "
                   "armatures; same joints) while the controller and truth.yaml's robot stay "
                   "--robot: a wrong-URDF case (docs/simulator.md)")
      ->check(CLI::ExistingFile);
  cmd_sim
      ->add_option("--perturb-inertials", sim.perturb_inertials,
                   "seed: perturb --robot's inertials (mass x0.8-1.25, CoM +-3 cm, principal "
                   "inertias x0.7-1.4, armature x0.6-1.5, realizable), write it to "
                   "--write-true-robot and simulate it as --true-robot")
      ->expected(1);
  cmd_sim->add_option("--write-true-robot", sim.write_true_robot,
                      "robot.yaml to write the perturbed model to (its URDF beside it, "
                      "<stem>.urdf); with --perturb-inertials");
  cmd_sim
      ->add_option("--friction-truth", sim.friction_truth,
                   "simulate this friction instead of the seeded random one: a truth.yaml (its "
                   "friction, Stribeck included) or a friction.yaml (joints by name)")
      ->check(CLI::ExistingFile);
  return cmd_sim;
}

/// --skip-rows, --allow-nan, --drop-invalid-rows: how every log of the command is read.
template <class Options>
void add_read_options(CLI::App* cmd, Options& o) {
  cmd->add_option("--skip-rows", o.skip_rows,
                  "ignore this many data rows at the start of every log (junk rows)")
      ->capture_default_str();
  cmd->add_flag("--allow-nan", o.allow_nan,
                "drop rows with NaN/inf cells instead of failing (reported)");
  cmd->add_flag("--drop-invalid-rows", o.drop_invalid_rows, kDropInvalidRowsHelp);
}

/// `ident friction`: its options, bound to `fr`.
CLI::App* add_friction_command(CLI::App& app, FrictionOptions& fr) {
  auto* cmd_fr = app.add_subcommand("friction",
                                    "Identify joint friction from logs: momentum observer, "
                                    "stick/slip regressor, LS or robust fit; write friction.yaml");
  cmd_fr->add_option("--robot", fr.robot, "robot.yaml (docs/formats.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd_fr
      ->add_option("--log", fr.logs,
                   "trajectory log (CSV, docs/formats.md); repeat for several logs fitted together")
      ->required()
      ->check(CLI::ExistingFile);
  cmd_fr
      ->add_option("--out", fr.out, "friction.yaml to write (atomically; never one of the inputs)")
      ->required();
  cmd_fr
      ->add_option("--columns", fr.columns,
                   "column map for logs with other names or no header (docs/formats.md)")
      ->check(CLI::ExistingFile);
  cmd_fr
      ->add_option("--friction-model", fr.model,
                   "friction model: paper (Lee & Song Eq. 18, b2 dq^2), odd (b2 dq|dq|), "
                   "asymmetric (separate sets for dq > 0 and dq < 0)")
      ->check(enum_choice<ident::FrictionModelType>())
      ->capture_default_str();
  add_friction_terms_options(cmd_fr, fr);
  cmd_fr
      ->add_option("--loss", fr.method,
                   "fit: ls (least squares), huber or cauchy (robust, from the LS solution, scale "
                   "from the MAD)")
      ->check(enum_choice<ident::FitMethod>())
      ->capture_default_str();
  cmd_fr
      ->add_option("--gain", fr.gain,
                   "observer gain K in 1/s: one value for every joint, or K1,..,Kn")
      ->delimiter(',')
      ->capture_default_str();
  cmd_fr
      ->add_option("--deadband", fr.deadband,
                   "velocity deadband eps in rad/s: one value or eps1,..,epsn (default: estimated "
                   "from standstill segments)")
      ->delimiter(',');
  cmd_fr
      ->add_option("--regressor", fr.regressor,
                   "filtered: filter the regressor with the observer's own filter (no lag bias); "
                   "plain: fit W theta = r")
      ->check(enum_choice<ident::RegressorKind>())
      ->capture_default_str();
  cmd_fr
      ->add_option("--discretization", fr.discretization,
                   "observer step: exact (first-order hold, any K*dt) or euler (Lee & Song Eq. 16, "
                   "needs K*dt < 1)")
      ->check(enum_choice<ident::Discretization>())
      ->capture_default_str();
  cmd_fr
      ->add_option(
          "--rest", fr.rest,
          "samples at rest: measured (their holding torque is taken from the data, only the slip "
          "law is fitted) or model (fit the paper's stick/breakaway columns as printed)")
      ->check(enum_choice<ident::RestSamples>())
      ->capture_default_str();
  cmd_fr
      ->add_option("--source", fr.source,
                   "where the friction torque is observed: sensorless (momentum observer on the "
                   "drive torque; needs the rigid-body model) or torque_sensor (motor side, tau_m "
                   "- tau_J from the logs' tau_j<j> columns; needs only the armature)")
      ->check(enum_choice<ident::FrictionSource>())
      ->capture_default_str();
  cmd_fr
      ->add_option(
          "--observer-velocity", fr.observer_velocity,
          "velocity in the observer's momentum p = M dq: logged (the log's dq; a filtered "
          "velocity's lag biases the viscous terms), from_positions (zero-phase central difference "
          "of q), or lag_corrected (the logged dq advanced by its own lag, measured against q). "
          "Breakaway events always use the logged dq (docs/identification.md \"Time alignment\")")
      ->check(enum_choice<ident::ObserverVelocity>())
      ->capture_default_str();
  cmd_fr
      ->add_option("--regressor-velocity", fr.regressor_velocity,
                   "velocity of the stick/slip regions and the friction regressor: logged (the "
                   "log's dq) or from_positions ((q[k+w] - q[k-w]) / (t[k+w] - t[k-w]) over "
                   "--velocity-window: zero phase, the encoder's quantization averaged out)")
      ->check(enum_choice<ident::RegressorVelocity>())
      ->capture_default_str();
  cmd_fr
      ->add_option("--velocity-window", fr.velocity_window,
                   "s: span of the from_positions difference of --regressor-velocity (w = max(1, "
                   "floor(window / 2 dt)) samples each side)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_fr
      ->add_option("--torque-timing", fr.torque_timing,
                   "what a logged torque/current sample is: sampled (a measurement of a continuous "
                   "signal, e.g. a measured current) or held (a command applied until the next "
                   "sample, e.g. ident simulate's logs); the wrong one shifts the torque by half a "
                   "sample and biases the viscous terms")
      ->check(enum_choice<ident::TorqueTiming>())
      ->capture_default_str();
  cmd_fr->add_flag(
      "--offset", fr.offset,
      "add a constant torque column (absorbs a constant model error; reported as offset)");
  cmd_fr
      ->add_option(
          "--despike", fr.despike,
          "on: before the observer, replace single-sample spikes of the drive torque (further than "
          "8 robust sigma from the median of their +-3-sample neighbourhood; current-sensor "
          "glitches) by that median, counted in a note; off: use the torque as logged")
      ->check(enum_choice<ident::OnOff>())
      ->capture_default_str();
  cmd_fr->add_flag(
      "--auto-exclude", fr.auto_exclude,
      "leave out, per joint, the segments where the fit's residual jumps above 6 robust sigma of "
      "its speed band (contacts, a collision), widened by 3/K, and refit; the segments are listed "
      "as notes; nothing is left out if that would be more than 20 % of the rows");
  cmd_fr->add_option("--exclude", fr.exclude,
                     "leave a time segment out of the fit: t0:t1 (every log) or k:t0:t1 (log k, "
                     "1-based), s in the log's clock");
  cmd_fr
      ->add_option("--lookahead", fr.lookahead,
                   "s: without dq_des, rest followed by motion within this is breakaway")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_fr
      ->add_option("--min-breakaway-rest", fr.min_rest,
                   "s at rest before a start counts as a breakaway event (static friction)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_fr
      ->add_option(
          "--validate", fr.validate,
          "also predict the observer residual on this log and print rms, nrmse, r2 per joint")
      ->check(CLI::ExistingFile);
  cmd_fr->add_flag("--score", fr.score,
                   "also print each fit log's excitation score for friction (the criterion of "
                   "'ident excite --check LOG --for friction', docs/excite.md)");
  add_read_options(cmd_fr, fr);
  cmd_fr->add_option("--report", fr.report,
                     "HTML report to write (fit logs and --validate logs; self-contained)");
  cmd_fr->add_option("--metrics", fr.metrics,
                     "metrics.yaml to write: per log and joint rms, nrmse, r2, max_error");
  cmd_fr
      ->add_option("--envelope-quantile", fr.envelope_quantile,
                   "quantile of the detector's |tau_ext| on the fit logs written as each joint's "
                   "envelope (at rest, and per speed bin; docs/identification.md)")
      ->check(CLI::Range(0.5, 1.0))
      ->capture_default_str();
  add_threads_option(cmd_fr);
  return cmd_fr;
}

/// `ident detect`: its options, bound to `det`.
CLI::App* add_detect_command(CLI::App& app, DetectOptions& det) {
  auto* cmd_det = app.add_subcommand("detect",
                                     "Replay a log through the runtime collision detector; write "
                                     "events.csv (t_detect,joint,residual,threshold)");
  cmd_det
      ->add_option("--robot", det.robot,
                   "robot.yaml (docs/formats.md); required unless --calibration")
      ->check(CLI::ExistingFile);
  cmd_det
      ->add_option("--friction", det.friction,
                   "friction.yaml from 'ident friction' (required unless --source torque_sensor)")
      ->check(CLI::ExistingFile);
  cmd_det
      ->add_option("--payload", det.payload,
                   "payload.yaml from 'ident payload': the payload's dynamics are compensated")
      ->check(CLI::ExistingFile);
  cmd_det->add_option("--log", det.log, "trajectory log (CSV, docs/formats.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd_det->add_option("--out", det.out, "events.csv to write (atomically)")->required();
  cmd_det->add_option("--columns", det.columns, "column map for logs with other names or no header")
      ->check(CLI::ExistingFile);
  cmd_det->add_option("--threshold", det.threshold,
                      "N·m on every joint (8) or per joint (8,8,4,2,2,2), or 'auto' (from "
                      "--calibration-log); default: from friction.yaml's residual envelopes "
                      "(docs/detector.md), 10 % of each joint's torque_limit for a friction.yaml "
                      "without them or --mode joint-torque");
  cmd_det
      ->add_option("--calibration-log", det.calibration_logs,
                   "collision-free log for --threshold auto (repeatable); with any thresholds, "
                   "the false alarms on these logs are reported")
      ->check(CLI::ExistingFile);
  cmd_det
      ->add_option("--moving-bound", det.moving_bound,
                   "auto and envelope thresholds in motion: linear (th0 + slope |dq|, the "
                   "smallest line over the residual) or constant (slope 0: th0 from the largest "
                   "residual at any speed)")
      ->check(CLI::IsMember({"linear", "constant"}))
      ->capture_default_str();
  cmd_det
      ->add_option("--margin", det.margin,
                   "auto and envelope thresholds: this times the residual (largest |tau_ext| "
                   "seen, or the envelope's quantile), per joint and mode")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_det
      ->add_option("--floor", det.floor,
                   "auto and envelope thresholds: at least this fraction of the joint's "
                   "torque_limit (0.5 N·m without one)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd_det
      ->add_option("--rest-settle", det.rest_settle,
                   "s a joint must stay inside its velocity deadband before the rest threshold "
                   "applies (before: the moving one at its |dq|, e.g. through a velocity "
                   "reversal); default 3/K, the observer's settling time")
      ->check(CLI::NonNegativeNumber);
  cmd_det
      ->add_option("--detector", det.config,
                   "detector.yaml with thresholds and gains (from --write-detector)")
      ->check(CLI::ExistingFile);
  cmd_det->add_option("--write-detector", det.write_config,
                      "write the thresholds and gains used to this detector.yaml");
  cmd_det
      ->add_option("--gain", det.gain,
                   "observer gain K in 1/s, one value or K1,..,Kn (default: friction.yaml's)")
      ->delimiter(',');
  cmd_det
      ->add_option("--quiet-time", det.quiet_time, "s below threshold before a new event can start")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd_det
      ->add_option("--source", det.mode,
                   "where the external torque is observed: sensorless (drive torque with the "
                   "friction model) or torque_sensor (the logs' tau_j<j> columns, no friction "
                   "model)")
      ->transform(detect_source_choice())
      ->default_str("sensorless");
  cmd_det
      ->add_option("--skip-rows", det.skip_rows,
                   "ignore this many data rows at the start of the log")
      ->capture_default_str();
  cmd_det->add_flag("--allow-nan", det.allow_nan,
                    "drop rows with NaN/inf cells instead of failing (reported)");
  cmd_det->add_flag("--drop-invalid-rows", det.drop_invalid_rows, kDropInvalidRowsHelp);
  cmd_det->add_option("--report", det.report,
                      "HTML report to write: thresholds, sensitivity, tau_ext over time with "
                      "thresholds and events");
  cmd_det->add_option("--metrics", det.metrics,
                      "metrics.yaml to write: events, thresholds, sensitivity (smallest torque "
                      "and tip force caught), false alarms on the calibration logs");
  add_threads_option(cmd_det);
  return cmd_det;
}

/// `ident dynamics`: its options, bound to `dyn`.
CLI::App* add_dynamics_command(CLI::App& app, DynamicsOptions& dyn) {
  auto* cmd_dyn = app.add_subcommand(
      "dynamics",
      "Identify the rigid-body model (base parameters, physically consistent inertials, armature) "
      "jointly with friction; write a corrected robot.yaml + URDF");
  cmd_dyn
      ->add_option("--robot", dyn.robot,
                   "robot.yaml (docs/formats.md) whose URDF is to be corrected")
      ->required()
      ->check(CLI::ExistingFile);
  cmd_dyn
      ->add_option("--log", dyn.logs,
                   "trajectory log (CSV, docs/formats.md); repeat for several logs fitted together")
      ->required()
      ->check(CLI::ExistingFile);
  cmd_dyn
      ->add_option("--out", dyn.out,
                   "corrected robot.yaml to write; the URDF (<stem>.urdf) and base parameters "
                   "(<stem>.base_parameters.yaml) go beside it")
      ->required();
  cmd_dyn
      ->add_option("--columns", dyn.columns,
                   "column map for logs with other names or no header (docs/formats.md)")
      ->check(CLI::ExistingFile);
  cmd_dyn
      ->add_option("--skip-rows", dyn.skip_rows,
                   "ignore this many data rows at the start of every log (junk rows)")
      ->capture_default_str();
  cmd_dyn->add_flag("--allow-nan", dyn.allow_nan,
                    "drop rows with NaN/inf cells instead of failing (reported)");
  cmd_dyn->add_flag("--drop-invalid-rows", dyn.drop_invalid_rows, kDropInvalidRowsHelp);
  cmd_dyn
      ->add_option("--torque-timing", dyn.torque_timing,
                   "sampled (tau/current measures a continuous signal) or held (a command held "
                   "until the next sample: centred by half a step)")
      ->check(CLI::IsMember({"sampled", "held"}))
      ->capture_default_str();
  cmd_dyn
      ->add_option(
          "--despike", dyn.despike,
          "on: replace single-sample spikes of the drive torque (Hampel, 8 robust sigma); off")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd_dyn->add_option("--exclude", dyn.exclude,
                      "leave a time segment out of the fit: t0:t1 (every log) or k:t0:t1 (log k, "
                      "1-based), s in the log's clock");
  cmd_dyn
      ->add_option(
          "--friction-model", dyn.model,
          "friction model fitted jointly: paper, odd or asymmetric (as for `ident friction`)")
      ->check(CLI::IsMember({"paper", "odd", "asymmetric"}))
      ->capture_default_str();
  cmd_dyn
      ->add_option("--velocity-window", dyn.velocity_window,
                   "s: span of each zero-phase difference q -> dq -> q'', or auto (the shortest of "
                   "0.01, 0.02, 0.04, 0.08, 0.16 s that predicts within 3 % of the best in a "
                   "2-fold cross-validation over time on the fit logs)")
      ->capture_default_str();
  cmd_dyn
      ->add_option("--block", dyn.block,
                   "s: block-mean length (low-pass + decimation of tau and the regressor alike)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_dyn
      ->add_option("--slip-speed", dyn.slip_speed,
                   "rad/s: |dq| above which a joint's samples are rows (one value or one per "
                   "joint; default: 2 x the estimated deadband, at least 0.02)")
      ->delimiter(',');
  cmd_dyn
      ->add_option("--prior-weight", dyn.prior_weight,
                   "weight of the entropic divergence to the URDF's bodies against the "
                   "noise-weighted data cost (docs/dynamics.md)")
      ->capture_default_str();
  cmd_dyn
      ->add_option(
          "--validate", dyn.validate,
          "held-out log: print per-joint rms and r2 of the torque prediction, nominal vs corrected")
      ->check(CLI::ExistingFile);
  cmd_dyn->add_option(
      "--metrics", dyn.metrics,
      "metrics.yaml to write: per joint rms and r2, nominal and corrected, fit and held out");
  cmd_dyn->add_option("--report", dyn.report,
                      "HTML report to write: per-joint prediction nominal vs corrected (fit and "
                      "held out), per-link inertials, base parameters (tables; self-contained)");
  cmd_dyn
      ->add_option(
          "--payload-log", dyn.payload_logs,
          "log recorded with a payload of known mass (--payload-mass): calibrates the drive gains")
      ->check(CLI::ExistingFile);
  cmd_dyn->add_option("--payload-mass", dyn.payload_mass,
                      "kg, the known payload mass of the --payload-log logs");
  add_threads_option(cmd_dyn);
  return cmd_dyn;
}

/// `ident payload`: its options, bound to `pl`.
CLI::App* add_payload_command(CLI::App& app, PayloadOptions& pl) {
  auto* cmd_pl = app.add_subcommand("payload",
                                    "Identify the payload (mass, centre of mass, optionally "
                                    "inertia) on the tip link; write payload.yaml");
  cmd_pl->add_option("--robot", pl.robot, "robot.yaml (docs/formats.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd_pl
      ->add_option("--friction", pl.friction,
                   "friction.yaml from 'ident friction' on payload-free logs of the same robot")
      ->check(CLI::ExistingFile);
  cmd_pl
      ->add_option("--log", pl.logs,
                   "trajectory log with the payload on the tip (CSV, docs/formats.md); repeat for "
                   "several logs fitted together")
      ->check(CLI::ExistingFile);
  cmd_pl->add_option("--out", pl.out,
                     "payload.yaml to write (atomically; never one of the inputs)");
  cmd_pl
      ->add_option("--columns", pl.columns,
                   "column map for logs with other names or no header (docs/formats.md)")
      ->check(CLI::ExistingFile);
  cmd_pl
      ->add_option(
          "--method", pl.method,
          "static: gravity regressor on slow slip samples; dynamic: acceleration-free filtered "
          "regressor on every slip sample; both: dynamic written, static as cross_check")
      ->check(enum_choice<PayloadMethodChoice>())
      ->capture_default_str();
  cmd_pl->add_flag(
      "--inertia", pl.inertia,
      "dynamic method: also fit the 6 inertia terms (needs fast motion that turns the wrist)");
  cmd_pl
      ->add_option("--loss", pl.solver,
                   "ls (least squares), huber or cauchy (robust, from the LS solution)")
      ->check(enum_choice<ident::FitMethod>())
      ->capture_default_str();
  cmd_pl
      ->add_option("--gain", pl.gain,
                   "observer gain K in 1/s: one value or K1,..,Kn (default: the friction file's "
                   "observer_gain)")
      ->delimiter(',');
  cmd_pl
      ->add_option("--min-speed", pl.min_speed,
                   "rad/s: rows only where a joint slips at least this fast (real friction near "
                   "standstill follows no law)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd_pl
      ->add_option("--slow-velocity", pl.slow_velocity,
                   "static method: rad/s, every joint at most this fast")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_pl
      ->add_option("--slow-acceleration", pl.slow_acceleration,
                   "static method: rad/s², every joint at most this much acceleration")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_pl
      ->add_option("--max-condition", pl.max_condition,
                   "condition number (in units of 1 kg, 0.1 kg·m) beyond which a direction of [m, "
                   "m c] is reported not identifiable; a good excitation gives 2-4")
      ->check(CLI::Range(1.0, 1e12))
      ->capture_default_str();
  cmd_pl
      ->add_option(
          "--max-condition-inertia", pl.max_condition_inertia,
          "the same for directions mostly in the inertia terms (--inertia; units of 0.01 kg·m²)")
      ->check(CLI::Range(1.0, 1e12))
      ->capture_default_str();
  cmd_pl
      ->add_option(
          "--max-com-radius", pl.max_com_radius,
          "m: a centre of mass farther from the tip frame's origin is reported implausible")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_pl->add_flag("--no-weights", pl.no_weights,
                   "weight every joint equally (default: 1 / the friction fit's rms of the joint)");
  cmd_pl->add_option("--exclude", pl.exclude,
                     "leave a time segment out of the fit: t0:t1 (every log) or k:t0:t1 (log k, "
                     "1-based), s in the log's clock");
  cmd_pl
      ->add_option("--min-pose-rest", pl.min_rest,
                   "s: every joint at rest this long makes a rest pose (checked, not fitted)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_pl
      ->add_option("--skip-rows", pl.skip_rows,
                   "ignore this many data rows at the start of every log (junk rows)")
      ->capture_default_str();
  cmd_pl->add_flag("--allow-nan", pl.allow_nan,
                   "drop rows with NaN/inf cells instead of failing (reported)");
  cmd_pl->add_flag("--drop-invalid-rows", pl.drop_invalid_rows, kDropInvalidRowsHelp);
  cmd_pl
      ->add_option("--poses", pl.poses,
                   "print this many joint configurations that identify [m, m c] well (greedy "
                   "D-optimal) and exit; needs only --robot")
      ->check(CLI::NonNegativeNumber);
  cmd_pl->add_option("--poses-out", pl.poses_out,
                     "with --poses: also write them as CSV (pose,q1,..,qn)");
  cmd_pl
      ->add_option("--candidates", pl.candidates,
                   "with --poses: random candidate configurations to choose from")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_pl->add_option("--seed", pl.seed, "with --poses: seed of the candidates")
      ->capture_default_str();
  cmd_pl
      ->add_option("--pose-range", pl.pose_range,
                   "with --poses: fraction of each joint's range (about its middle, at most +-pi) "
                   "to draw from")
      ->check(CLI::Range(0.01, 1.0))
      ->capture_default_str();
  cmd_pl->add_option("--report", pl.report,
                     "HTML report to write: estimate, identifiability, consistency, fit quality "
                     "without/with the payload (self-contained, atomically)");
  cmd_pl->add_option("--metrics", pl.metrics,
                     "metrics.yaml to write: the payload and, per log and joint, rms, nrmse, r2, "
                     "max_error with and without it");
  add_threads_option(cmd_pl);
  return cmd_pl;
}

/// `ident validate`: its options, bound to `val`.
CLI::App* add_validate_command(CLI::App& app, ValidateOptions& val) {
  auto* cmd_val =
      app.add_subcommand("validate",
                         "Predict the observer residual of logs with a fitted friction model; "
                         "print metrics per joint, write report.html and metrics.yaml");
  cmd_val
      ->add_option("--robot", val.robot,
                   "robot.yaml (docs/formats.md); required unless --calibration")
      ->check(CLI::ExistingFile);
  cmd_val
      ->add_option("--friction", val.friction,
                   "friction.yaml from 'ident friction'; required unless --calibration")
      ->check(CLI::ExistingFile);
  cmd_val
      ->add_option("--payload", val.payload,
                   "payload.yaml from 'ident payload' (added to the tip link)")
      ->check(CLI::ExistingFile);
  cmd_val
      ->add_option("--log", val.logs,
                   "log to predict (CSV, docs/formats.md); repeatable; logs listed in the friction "
                   "file count as fitting logs, others as held out")
      ->required()
      ->check(CLI::ExistingFile);
  cmd_val->add_option("--report", val.report, "HTML report to write (self-contained, atomically)");
  cmd_val->add_option(
      "--metrics", val.metrics,
      "metrics.yaml to write: per log and joint rms, nrmse, r2, max_error (atomically)");
  cmd_val
      ->add_option("--columns", val.columns,
                   "column map for logs with other names or no header (docs/formats.md)")
      ->check(CLI::ExistingFile);
  cmd_val
      ->add_option("--skip-rows", val.skip_rows,
                   "ignore this many data rows at the start of every log (junk rows)")
      ->capture_default_str();
  cmd_val->add_flag("--allow-nan", val.allow_nan,
                    "drop rows with NaN/inf cells instead of failing (reported)");
  cmd_val->add_flag("--drop-invalid-rows", val.drop_invalid_rows, kDropInvalidRowsHelp);
  add_threads_option(cmd_val);
  return cmd_val;
}

/// `ident excite`: its options, bound to `ex`.
CLI::App* add_excite_command(CLI::App& app, ExciteOptions& ex) {
  auto* cmd_ex = app.add_subcommand(
      "excite",
      "Design an excitation trajectory (traj.csv + traj.yaml) for friction, payload and rigid-body "
      "identification, or score a log with --check (docs/excite.md)");
  cmd_ex->add_option("--robot", ex.robot, "robot.yaml (docs/formats.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd_ex->add_option(
      "--out", ex.out,
      "traj.csv to write (t,q<j>,dq<j>,ddq<j>); traj.yaml (the closed form) beside it");
  cmd_ex
      ->add_option("--check", ex.check,
                   "score this log instead of designing: criterion, expected standard deviations, "
                   "unidentified parameters")
      ->check(CLI::ExistingFile);
  cmd_ex
      ->add_option("--columns", ex.columns,
                   "column map for --check logs with other names or no header (docs/formats.md)")
      ->check(CLI::ExistingFile);
  cmd_ex
      ->add_option("--skip-rows", ex.skip_rows,
                   "--check: ignore this many data rows at the start of the log")
      ->capture_default_str();
  cmd_ex->add_flag("--allow-nan", ex.allow_nan,
                   "--check: drop rows with NaN/inf cells instead of failing (reported)");
  cmd_ex->add_flag("--drop-invalid-rows", ex.drop_invalid_rows, kDropInvalidRowsHelp);
  cmd_ex
      ->add_option("--for", ex.for_set, "parameters to identify: any of friction,payload,dynamics")
      ->capture_default_str();
  cmd_ex->add_option("--duration", ex.duration, "s, total length")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_ex->add_option("--harmonics", ex.harmonics, "Fourier harmonics per joint")
      ->check(CLI::Range(2, 20))
      ->capture_default_str();
  cmd_ex->add_option("--base-frequency", ex.base_frequency, "Hz (adjusted to whole periods)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_ex
      ->add_option("--rate", ex.rate,
                   "Hz of the rows of traj.csv (every row is checked against every limit)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_ex
      ->add_option("--start", ex.start,
                   "start and end pose q1,..,qn, rad (default: the middle of each joint's range)")
      ->delimiter(',');
  cmd_ex->add_option("--seed", ex.seed, "seed of the random starts")->capture_default_str();
  cmd_ex
      ->add_option("--velocity-limit", ex.velocity_limit,
                   "rad/s, one value or one per joint (default: the URDF's velocity)")
      ->delimiter(',');
  cmd_ex
      ->add_option("--acceleration-limit", ex.acceleration_limit,
                   "rad/s², one value or one per joint")
      ->delimiter(',')
      ->capture_default_str();
  cmd_ex->add_option("--margin", ex.margin, "rad kept from both ends of every position range")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd_ex->add_option("--starts", ex.starts, "random starts of the optimizer")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd_ex->add_option("--max-evaluations", ex.max_evaluations, "optimizer evaluations per start")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd_ex
      ->add_option(
          "--noise", ex.noise,
          "assumed torque noise, fraction of torque_limit (scales the standard deviations)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_ex->add_option("--deadband", ex.deadband, "rad/s: slower is at rest (friction regions)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd_ex->add_option("--write-random", ex.write_random,
                     "also write the best random start (same length, limits and rest-to-motion "
                     "moves) as this traj.csv, its traj.yaml beside it: a baseline to compare");
  cmd_ex->add_option("--report", ex.report,
                     "HTML report: the trajectory per joint with its limits, the expected "
                     "standard deviations, the criterion of every start");
  cmd_ex->add_option("--urscript", ex.urscript,
                     "also write a URScript program that plays the design on a UR arm with "
                     "servoj every 2 ms (6 joints; docs/excite.md)");
  return cmd_ex;
}

/// `ident calibrate`: its options, bound to `cal`.
CLI::App* add_calibrate_command(CLI::App& app, CalibrateOptions& cal) {
  auto* cmd = app.add_subcommand(
      "calibrate",
      "Every stage the inputs allow (dynamics, friction, payload, detector thresholds) into one "
      "folder, with a summary report and calibration.yaml for later commands");
  cmd->add_option("--robot", cal.robot, "robot.yaml (docs/formats.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--log", cal.logs,
                  "collision-free, payload-free identification log (CSV); repeatable")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", cal.out,
                  "folder to write (must not exist, or be a calibration folder with --force)")
      ->required();
  cmd->add_option("--columns", cal.columns,
                  "column map for logs with other names or no header (docs/formats.md)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--payload-log", cal.payload_logs,
                  "log recorded with the payload mounted (payload stage); repeatable")
      ->check(CLI::ExistingFile);
  cmd->add_option("--payload-mass", cal.payload_mass,
                  "kg, the known mass of the --payload-log payload: calibrates the drive gains")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--validate", cal.validate,
                  "held-out collision-free log: prediction tables and the detector's "
                  "false-alarm check; repeatable")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--no-dynamics", cal.no_dynamics,
                "keep the robot.yaml's inertials (no rigid-body identification stage)");
  cmd->add_flag("--force", cal.force, "replace an existing calibration folder");
  cmd->add_option("--skip-rows", cal.skip_rows,
                  "ignore this many data rows at the start of every log (junk rows)")
      ->capture_default_str();
  cmd->add_flag("--allow-nan", cal.allow_nan,
                "drop rows with NaN/inf cells instead of failing (reported)");
  cmd->add_flag("--drop-invalid-rows", cal.drop_invalid_rows, kDropInvalidRowsHelp);
  cmd->add_option("--torque-timing", cal.torque_timing,
                  "sampled (tau/current measures a continuous signal) or held (a command held "
                  "until the next sample)")
      ->check(CLI::IsMember({"sampled", "held"}))
      ->capture_default_str();
  add_threads_option(cmd);
  return cmd;
}

/// Parses the command line into `app`'s options: deprecated spellings replaced first (a note on
/// stderr each), then CLI11, whose usage errors are replaced by the typo behind them when there is
/// one. `help` receives the help to name ("ident friction --help"). nullopt: run the subcommand;
/// else the exit code (0 after --help or --version, 2 after a usage error).
std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv, std::string& help) {
  // Deprecated spellings are replaced before parsing (a note each); usage errors name the
  // subcommand's own help.
  std::vector<std::string> args(argv + 1, argv + argc);
  const std::size_t at = subcommand_index(args);
  help = "ident --help";
  if (at < args.size() && find_subcommand(app, args[at])) {
    help = fmt::format("ident {} --help", args[at]);
    std::vector<std::string> notes;
    const std::vector<std::string> rest(args.begin() + static_cast<std::ptrdiff_t>(at) + 1,
                                        args.end());
    const std::vector<std::string> replaced = replace_deprecated(rest, args[at], notes);
    args.resize(at + 1);
    args.insert(args.end(), replaced.begin(), replaced.end());
    for (const std::string& note : notes) fmt::print(stderr, "note: {}\n", note);
  }
  try {
    std::vector<const char*> words = {argv[0]};
    for (const std::string& a : args) words.push_back(a.c_str());
    app.parse(static_cast<int>(words.size()), words.data());
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    const std::string what = typo_message(app, args).value_or(e.what());
    fmt::print(stderr, "error: {}\nRun '{}' for usage.\n", what, help);
    return 2;
  }
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
  ident::tune_heap_for_large_data();      // docs/performance.md: fewer page faults in the fits
  ident::remove_temporaries_on_signal();  // SIGINT/SIGTERM: no partial output, no temporary file
                                          // left
  CLI::App app{
      "ident: joint-friction and payload identification for sensorless collision detection"};
  app.set_version_flag("--version", std::string("ident ") + IDENT_VERSION);
  app.require_subcommand(1);

  InspectOptions inspect;
  CLI::App* cmd_inspect = add_inspect_command(app, inspect);

  SimulateOptions sim;
  CLI::App* cmd_sim = add_simulate_command(app, sim);

  FrictionOptions fr;
  CLI::App* cmd_fr = add_friction_command(app, fr);

  DetectOptions det;
  CLI::App* cmd_det = add_detect_command(app, det);

  DynamicsOptions dyn;
  CLI::App* cmd_dyn = add_dynamics_command(app, dyn);

  PayloadOptions pl;
  CLI::App* cmd_pl = add_payload_command(app, pl);

  ValidateOptions val;
  CLI::App* cmd_val = add_validate_command(app, val);

  ExciteOptions ex;
  CLI::App* cmd_ex = add_excite_command(app, ex);

  CalibrateOptions cal;
  CLI::App* cmd_cal = add_calibrate_command(app, cal);
  // A folder from `ident calibrate` fills what detect and validate are not given.
  std::string det_calibration, val_calibration;
  const char* calibration_help =
      "folder written by 'ident calibrate': its robot, friction, detector and read options for "
      "every one of them not given here";
  cmd_det->add_option("--calibration", det_calibration, calibration_help)
      ->check(CLI::ExistingDirectory);
  cmd_val->add_option("--calibration", val_calibration, calibration_help)
      ->check(CLI::ExistingDirectory);

  std::string help;  // "ident <subcommand> --help", named by every usage error
  if (const std::optional<int> exit_code = parse_command_line(app, argc, argv, help))
    return *exit_code;

  try {
    if (cmd_inspect->parsed()) return run_inspect(inspect);
    std::string command;
    for (int k = 0; k < argc; ++k) command += (k ? " " : "") + std::string(k ? argv[k] : "ident");
    if (cmd_fr->parsed()) {
      fr.command = command;
      fr.version = IDENT_VERSION;
      return run_friction(fr);
    }
    if (cmd_dyn->parsed()) {
      dyn.command = command;
      dyn.version = IDENT_VERSION;
      return run_dynamics(dyn);
    }
    if (cmd_pl->parsed()) {
      pl.command = command;
      pl.version = IDENT_VERSION;
      return run_payload(pl);
    }
    if (cmd_val->parsed()) {
      if (!val_calibration.empty()) apply_calibration(val_calibration, val);
      if (val.robot.empty()) throw UsageError("--robot is required (or --calibration DIR)");
      if (val.friction.empty()) throw UsageError("--friction is required (or --calibration DIR)");
      val.command = command;
      val.version = IDENT_VERSION;
      return run_validate(val);
    }
    if (cmd_det->parsed()) {
      if (!det_calibration.empty()) apply_calibration(det_calibration, det);
      if (det.robot.empty()) throw UsageError("--robot is required (or --calibration DIR)");
      det.command = command;
      det.version = IDENT_VERSION;
      return run_detect(det);
    }
    if (cmd_ex->parsed()) return run_excite(ex);
    if (cmd_cal->parsed()) {
      cal.command = command;
      cal.version = IDENT_VERSION;
      return run_calibrate(cal);
    }
    if (cmd_sim->parsed()) {
      for (int k = 0; k < argc; ++k)
        sim.command += (k ? " " : "") + std::string(k ? argv[k] : "ident");
      return run_simulate(sim);
    }
  } catch (const UsageError& e) {
    fmt::print(stderr, "error: {}\nRun '{}' for usage.\n", e.what(), help);
    return 2;
  } catch (const ident::InputError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: internal: {}\n", e.what());
    return 1;
  }
  return 2;
}
