// Writers for the simulator's outputs: the log CSV and truth.yaml. Deterministic text.

#include <fmt/format.h>

#include <cmath>
#include <iterator>

#include "ident/core/atomic_file.hpp"
#include "ident/sim/simulator.hpp"
#include "yaml/strict_yaml.hpp"

namespace ident::sim {
namespace {

const char* excitation_name(Excitation e) {
  switch (e) {
    case Excitation::kFriction:
      return "friction";
    case Excitation::kPayload:
      return "payload";
    case Excitation::kCollision:
      return "collision";
    case Excitation::kFourier:
      return "fourier";
  }
  return "?";
}

// Fixed-point number without a negative zero.
void put(std::string& out, double v, int decimals) {
  const double scale = std::pow(10.0, decimals);
  if (std::abs(v) * scale < 0.5) v = 0.0;
  fmt::format_to(std::back_inserter(out), "{:.{}f}", v, decimals);
}

std::string list(const std::array<double, 3>& v) {
  return fmt::format("[{}, {}, {}]", v[0], v[1], v[2]);
}

}  // namespace

void write_sim_log(const std::string& path, const SimResult& r, const SimOptions& opt,
                   const std::string& command) {
  const Log& log = r.log;
  const int n = log.n_joints;
  std::string out;
  out.reserve(log.n_samples() * static_cast<std::size_t>(n) * 60 + 1024);
  out += "# generator: ident simulate\n";
  out += "# command: " + command + "\n";
  out += fmt::format("# seed: {}\n", opt.seed);
  out += "# truth: see the truth.yaml written with this log\n";
  out += "t";
  auto names = [&](const char* prefix) {
    for (int j = 1; j <= n; ++j) out += fmt::format(",{}{}", prefix, j);
  };
  names("q");
  names("dq");
  names(opt.sensors.log_current ? "i" : "tau");
  names("dq_des");
  names("q_des");
  out += ",contact";
  if (opt.sensors.torque_sensor) names("tau_j");
  if (log.has_temperature) names("temp");
  if (opt.truth_columns) {
    names("tau_f");
    names("tau_c");
  }
  out += "\n";
  // Decimals near each sensor's resolution: q 1e-6 rad (encoder step 6e-6 rad), dq 1e-5 rad/s
  // (velocity noise ~1e-3 rad/s), current 1 mA, time 1 us.
  const int dec_i =
      opt.sensors.current_resolution > 0
          ? std::max(3, static_cast<int>(std::ceil(-std::log10(opt.sensors.current_resolution))))
          : 6;
  for (std::size_t k = 0; k < log.n_samples(); ++k) {
    const auto c = static_cast<Eigen::Index>(k);
    put(out, log.t[k], 6);
    for (int j = 0; j < n; ++j) out += ',', put(out, log.q(j, c), 6);
    for (int j = 0; j < n; ++j) out += ',', put(out, log.dq(j, c), 5);
    for (int j = 0; j < n; ++j)
      out += ',', put(out, opt.sensors.log_current ? r.current(j, c) : log.tau(j, c),
                      opt.sensors.log_current ? dec_i : 3);
    for (int j = 0; j < n; ++j) out += ',', put(out, log.dq_des(j, c), 5);
    for (int j = 0; j < n; ++j) out += ',', put(out, log.q_des(j, c), 6);
    out += log.contact[k] > 0.5 ? ",1" : ",0";
    if (opt.sensors.torque_sensor) {
      for (int j = 0; j < n; ++j) out += ',', put(out, log.tau_j(j, c), 4);
    }
    if (log.has_temperature) {
      for (int j = 0; j < n; ++j) out += ',', put(out, log.temperature(j, c), 3);
    }
    if (opt.truth_columns) {
      for (int j = 0; j < n; ++j) out += ',', put(out, r.tau_f(j, c), 5);
      for (int j = 0; j < n; ++j) out += ',', put(out, r.tau_c(j, c), 5);
    }
    out += '\n';
  }
  write_file_atomically(path, out);
}

void write_truth(const std::string& path, const RobotModel& model, const SimResult& r,
                 const SimOptions& opt, const std::string& command) {
  std::string y = "format: ident-truth/1\n";
  if (opt.controller_model != nullptr) {
    // A true model unlike the URDF: `robot` is the nominal one (the controller's, the one a fit
    // is given); the physics ran on `true_robot`.
    y += "robot: " + yaml::quoted(opt.controller_model->robot_yaml_path()) + "\n";
    y += "true_robot: " + yaml::quoted(model.robot_yaml_path()) + "\n";
    y += "true_urdf: " + yaml::quoted(model.urdf_path()) + "\n";
  } else {
    y += "robot: " + yaml::quoted(model.robot_yaml_path()) + "\n";
  }
  y += "command: " + yaml::quoted(command) + "\n";
  y += fmt::format("seed: {}\n", opt.seed);
  const FrictionForm form = r.friction.empty() ? FrictionForm::kOdd : r.friction.front().form;
  // Without terms, today's keys (stribeck_velocity: 0); with any, friction.yaml's: a `terms:`
  // list and per side stribeck {velocity, exponent}, temperature {...} (per °C) and load, per
  // joint reference_temperature.
  FrictionTerms terms;
  for (const auto& f : r.friction) {
    const FrictionTerms t = f.terms();
    terms.stribeck = terms.stribeck || t.stribeck;
    terms.temperature = terms.temperature || t.temperature;
    terms.load = terms.load || t.load;
  }
  if (terms.any()) {
    y += "friction:               # the keys of friction.yaml (docs/formats.md)\n";
    std::string names;
    for (const std::string& t : friction_term_names(terms))
      names += (names.empty() ? "" : ", ") + t;
    y += fmt::format("  format: ident-friction/1\n  model: {}\n  terms: [{}]\n  joints:\n",
                     form_name(form), names);
  } else {
    y += "friction:               # the keys of friction.yaml (docs/formats.md), plus "
         "stribeck_velocity\n";
    y += fmt::format("  format: ident-friction/1\n  model: {}\n  joints:\n", form_name(form));
  }
  auto branch = [&](const FrictionBranch& b, const char* indent, const std::string& joint_level) {
    std::string s;
    s += fmt::format("{}coulomb: {}\n{}static: {}\n{}viscous: {}\n", indent, b.coulomb, indent,
                     b.static_friction, indent, list(b.viscous));
    if (!terms.any()) {
      s += fmt::format("{}stribeck_velocity: {}\n", indent, b.stribeck_velocity);
      return s;
    }
    if (terms.stribeck) {
      s += fmt::format("{}stribeck: {{velocity: {}, exponent: {}}}\n", indent, b.stribeck_velocity,
                       b.stribeck_exponent);
    }
    s += joint_level;
    if (terms.temperature) {
      const FrictionCoefficients& c = b.temperature;
      s += fmt::format("{}temperature: {{coulomb: {}, static: {}, viscous: {}}}\n", indent,
                       c.coulomb, c.static_friction, list(c.viscous));
    }
    if (terms.load) s += fmt::format("{}load: {}\n", indent, b.load);
    return s;
  };
  for (const auto& f : r.friction) {
    y += "    - name: " + f.name + "\n";
    const std::string t_ref =
        terms.temperature ? fmt::format("reference_temperature: {}\n", f.reference_temperature)
                          : "";
    if (f.form == FrictionForm::kAsymmetric) {
      if (!t_ref.empty()) y += "      " + t_ref;
      y += "      positive:\n" + branch(f.positive, "        ", "");
      y += "      negative:\n" + branch(f.negative, "        ", "");
    } else {
      y += branch(f.positive, "      ", t_ref.empty() ? "" : "      " + t_ref);
    }
  }
  if (r.payload) {
    const Payload& p = *r.payload;
    y += fmt::format(
        "payload:                # the keys of payload.yaml (docs/formats.md)\n  format: "
        "ident-payload/1\n  frame: {}\n  mass: {}\n",
        model.tip_link(), p.mass);
    y += fmt::format("  com: [{}, {}, {}]\n", p.com.x(), p.com.y(), p.com.z());
    y += fmt::format("  inertia: [{}, {}, {}, {}, {}, {}]\n", p.inertia(0, 0), p.inertia(1, 1),
                     p.inertia(2, 2), p.inertia(0, 1), p.inertia(0, 2), p.inertia(1, 2));
  } else {
    y += "payload: null\n";
  }
  if (r.contacts.empty()) {
    y += "contacts: []\n";
  } else {
    y += "contacts:\n";
    for (const auto& c : r.contacts) {
      y += fmt::format("  - {{kind: {}, onset: {}, end: {}, body: {}, link: {}, peak_force: {}}}\n",
                       c.kind, c.onset, c.end, c.body, c.link, c.peak_force);
    }
  }
  y += "rest_intervals:         # commanded velocity exactly zero\n";
  for (const auto& h : r.holds) y += fmt::format("  - [{}, {}]\n", h.first, h.second);
  y += "simulation:\n";
  y += fmt::format(
      "  excitation: {}\n  rate: {}\n  log_every: {}\n  substeps: {}\n  samples: {}\n  "
      "dropped_samples: {}\n",
      excitation_name(opt.excitation), opt.rate, opt.log_every, opt.substeps, r.log.n_samples(),
      r.dropped_samples);
  y += fmt::format("  breakaway_events: {}\n  stick_events: {}\n", r.breakaway_events,
                   r.stick_events);
  y += fmt::format(
      "  controller: {{bandwidth_hz: {}, damping: {}, model_error: {}, friction_feedforward: "
      "{}}}\n",
      opt.controller.bandwidth_hz, opt.controller.damping, opt.controller.model_error,
      opt.controller.friction_feedforward);
  const auto& s = opt.sensors;
  y += fmt::format(
      "  sensors: {{encoder_counts_per_rev: {}, velocity_filter_hz: {}, current_noise: {}, "
      "current_resolution: {}, timing_jitter: {}, drop_probability: {}, log_current: {}}}\n",
      s.encoder_counts_per_rev, s.velocity_filter_hz, s.current_noise, s.current_resolution,
      s.timing_jitter, s.drop_probability, s.log_current);
  if (opt.warmup) {
    const WarmUp& w = *opt.warmup;
    auto vec = [](const Eigen::VectorXd& v) {
      std::string t;
      for (Eigen::Index i = 0; i < v.size(); ++i) t += fmt::format("{}{}", i > 0 ? ", " : "", v[i]);
      return "[" + t + "]";
    };
    y += fmt::format(
        "  warmup: {{start: {}, rise: {}, time_constant: {}}}   # temp<j> columns: T = start + "
        "rise (1 - exp(-t / time_constant)), °C\n",
        vec(w.start), vec(w.rise), vec(w.time_constant));
  }
  if (terms.load)
    y += "  load_torque: previous physics step's tau_m - tau_f   # tau_l of the load term\n";
  if (s.torque_sensor)
    y += fmt::format(
        "  torque_sensor: {{enabled: true, noise: {}}}   # tau_j<j> columns: tau_m - tau_f - "
        "armature q'', sigma = noise x torque_limit\n",
        s.torque_sensor_noise);
  write_file_atomically(path, y);
}

}  // namespace ident::sim
