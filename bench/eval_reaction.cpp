// Collision reactions compared on one simulated hit, in the manner of Cho et al. 2012 Table 1
// (not a timed benchmark):   build/bench/ident_eval_reaction   -> docs/detector.md
//
// UR10e-class arm, 1 kHz, default simulated sensors. Friction identified on a 60 s friction run
// (seed 301), detector thresholds from a 120 s collision-free run (seed 302, auto x1.5). The hit:
// a 5 cm sphere (MuJoCo contact) placed where the tip is commanded to be at the moment of the
// fastest tip motion of a point-to-point run (seed 410); the same run once per reaction mode,
// the runtime detector and the reaction in the control loop (ident::sim::ReactionLoop).

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "ident/fit/friction_fit.hpp"
#include "ident/model/dynamics.hpp"
#include "ident/runtime/detector_config.hpp"
#include "ident/runtime/reaction.hpp"
#include "ident/sim/reaction_loop.hpp"
#include "ident/sim/simulator.hpp"

using namespace ident;
using namespace ident::runtime;

namespace {

Eigen::Vector3d tip(const RobotModel& m, DynamicsWorkspace& ws, const Eigen::VectorXd& q) {
  return (body_pose(m, ws, q, m.dof()) * m.tip_offset()).translation();
}

}  // namespace

int main(int argc, char** argv) {
  const std::uint64_t hit_seed = argc > 1 ? std::stoull(argv[1]) : 410;
  const RobotModel model =
      RobotModel::load(std::string(IDENT_SOURCE_DIR) + "/models/ur10e/robot.yaml");
  const int n = model.dof();
  DynamicsWorkspace ws(model);

  sim::SimOptions base;
  base.excitation = sim::Excitation::kFriction;
  base.duration = 60;
  base.seed = 301;
  const auto friction_run = sim::simulate(model, base);
  FrictionFitOptions fo;
  fo.model = FrictionModelType::kOdd;
  const FrictionFitResult fit = fit_friction(model, {friction_run.log}, fo);
  const FrictionSet friction = friction_set(fit.file);
  base.excitation = sim::Excitation::kCollision;
  base.duration = 120;
  base.seed = 302;
  const auto calibration = sim::simulate(model, base);
  DetectorConfig dc = detector_config(fit.file);
  dc.thresholds = auto_thresholds(model, friction, dc, {calibration.log}, 1.5, 0.02);

  // The hit: where the tip moves fastest in [3, 7] s of the free run.
  sim::SimOptions hit;
  hit.excitation = sim::Excitation::kCollision;
  hit.duration = 10;
  hit.seed = hit_seed;
  hit.truth_columns = true;
  const auto free_run = sim::simulate(model, hit);
  double t_star = 0.0, v_star = -1.0;
  for (std::size_t k = 1; k < free_run.log.n_samples(); ++k) {
    const double t = free_run.log.t[k];
    if (t < 3.0 || t > 7.0) continue;
    const auto c = static_cast<Eigen::Index>(k);
    const double v =
        (tip(model, ws, free_run.log.q_des.col(c)) - tip(model, ws, free_run.log.q_des.col(c - 1)))
            .norm() /
        (t - free_run.log.t[k - 1]);
    if (v > v_star) {
      v_star = v;
      t_star = t;
    }
  }
  sim::Obstacle ob;
  ob.at_time = t_star;
  ob.radius = 0.05;
  hit.obstacle = ob;
  std::printf(
      "UR10e-class arm, 1 kHz; hit seed %llu: sphere r = 5 cm where the tip is commanded at t = "
      "%.3f s (tip speed %.2f m/s)\n",
      static_cast<unsigned long long>(hit_seed), t_star, v_star);
  std::printf("thresholds moving:");
  for (int j = 0; j < n; ++j) std::printf(" %.2f", dc.thresholds.moving[j]);
  std::printf(" N·m\n\n");

  const Eigen::VectorXd inertia = sim::inertia_diagonal(model, free_run.log.q.col(0));
  const ReactionMode modes[] = {ReactionMode::kNone,         ReactionMode::kStop,
                                ReactionMode::kWithdraw,     ReactionMode::kReflex,
                                ReactionMode::kFloat,        ReactionMode::kDamper,
                                ReactionMode::kSpringDamper, ReactionMode::kAdmittance};
  std::printf(
      "| reaction | detected after touch (ms) | peak contact force (N) | peak contact torque from "
      "5 ms after detection (N·m) | contact torque 1 s after touch (N·m) | separation after touch "
      "(ms) | peak \\|tau_ext\\| per joint, first 0.5 s (N·m) | max | tip travel 0.5 s after "
      "detection (mm) | at rest 1.5-2 s after detection |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const ReactionMode mode : modes) {
    const ReactionParams rp = default_reaction_params(mode, inertia);
    sim::ReactionLoop loop(model, friction, dc, rp, hit);
    sim::SimOptions o = hit;
    o.control_hook = &loop;
    const sim::SimResult r = sim::simulate(model, o);
    const sim::ReactionTrace& tr = loop.trace();
    const Log& log = r.log;
    double onset = std::nan(""), last_contact = std::nan(""), peak_force = 0.0;
    for (const auto& c : r.contacts) {
      if (c.kind != "obstacle") continue;
      if (std::isnan(onset)) onset = c.onset;
      peak_force = std::max(peak_force, c.peak_force);
    }
    Eigen::VectorXd peak_r = Eigen::VectorXd::Zero(n);
    for (std::size_t k = 0; k < tr.t.size(); ++k)
      if (tr.t[k] >= onset - 0.01 && tr.t[k] <= onset + 0.5)
        peak_r = peak_r.cwiseMax(tr.tau_ext[k].cwiseAbs());
    // True contact torque (max over joints): its peak once the reaction has acted (from 5 ms after
    // the detection), and what is left 1 s after the touch (clamping).
    double tc_after = 0.0, tc_1s = 0.0, quiet_since = std::nan("");
    for (std::size_t k = 0; k < log.n_samples(); ++k) {
      const double a = r.tau_c.col(static_cast<Eigen::Index>(k)).cwiseAbs().maxCoeff();
      if (tr.t_detect && log.t[k] >= *tr.t_detect + 0.005) tc_after = std::max(tc_after, a);
      if (std::abs(log.t[k] - (onset + 1.0)) < 0.5e-3) tc_1s = a;
      // Separation: the true contact torque below 1 N·m for 100 ms on end (first time after the
      // touch).
      if (log.t[k] >= onset && std::isnan(last_contact)) {
        if (a > 1.0) {
          quiet_since = std::nan("");
        } else if (std::isnan(quiet_since)) {
          quiet_since = log.t[k];
        } else if (log.t[k] - quiet_since >= 0.1) {
          last_contact = quiet_since;
        }
      }
    }
    std::string travel = "-", rest = "-", delay = "not detected";
    if (tr.t_detect) {
      delay = fmt::format("{:.0f}", 1e3 * (*tr.t_detect - onset));
      const Eigen::Vector3d p0 = tip(model, ws, tr.q_detect);
      double far = 0.0, vmax = 0.0;
      bool finite = true;
      for (std::size_t k = 0; k < log.n_samples(); ++k) {
        const double t = log.t[k];
        const auto c = static_cast<Eigen::Index>(k);
        finite = finite && log.q.col(c).allFinite();
        if (t >= *tr.t_detect && t <= *tr.t_detect + 0.5)
          far = std::max(far, (tip(model, ws, log.q.col(c)) - p0).norm());
        if (t >= *tr.t_detect + 1.5 && t <= *tr.t_detect + 2.0)
          vmax = std::max(vmax, log.dq.col(c).cwiseAbs().maxCoeff());
      }
      travel = fmt::format("{:.0f}", 1e3 * far);
      if (mode == ReactionMode::kNone) {
        rest = "(trajectory continues)";
      } else {
        rest = finite && vmax < 0.02 ? fmt::format("yes (max abs dq {:.3f} rad/s)", vmax)
                                     : fmt::format("no (max abs dq {:.3f} rad/s)", vmax);
      }
    }
    const bool held = std::isnan(last_contact);
    std::string peaks;
    for (int j = 0; j < n; ++j) peaks += fmt::format("{}{:.1f}", j ? " / " : "", peak_r[j]);
    std::printf("| %s | %s | %.0f | %.1f | %.1f | %s | %s | %.1f | %s | %s |\n",
                reaction_mode_name(mode), delay.c_str(), peak_force, tc_after, tc_1s,
                std::isnan(onset) ? "no contact"
                : held            ? "never (still pressing at the end)"
                                  : fmt::format("{:.0f}", 1e3 * (last_contact - onset)).c_str(),
                peaks.c_str(), peak_r.maxCoeff(), travel.c_str(), rest.c_str());
  }
  return 0;
}
