// The detector and a reaction in the simulator's loop: the same obstacle hit (MuJoCo contact,
// UR10e) with no reaction, stop and damper. Without a reaction the position controller keeps
// driving its reference into the sphere, so the contact torque grows with the reference's travel
// (M wn^2 x travel); stop freezes the reference and damper drops the position loop, so once they
// act the contact can only unload.

#include <catch2/catch.hpp>

#include <cmath>

#include "../support/paths.hpp"
#include "../support/truth_friction.hpp"
#include "ident/sim/reaction_loop.hpp"

using namespace ident;
using namespace ident::runtime;
using Eigen::VectorXd;

namespace {

using test::truth_friction;

struct Hit {
  sim::SimResult run;
  sim::ReactionTrace trace;
  double onset = 0.0;
  double peak_after = 0.0;  ///< max_j |tau_c| from 5 ms after detection, N·m
  double at_1s = 0.0;       ///< max_j |tau_c| 1 s after the touch, N·m
};

Hit run_hit(const RobotModel& model, ReactionMode mode) {
  sim::SimOptions o;
  o.excitation = sim::Excitation::kCollision;
  o.duration = 6.0;
  o.seed = 410;
  o.truth_columns = true;
  sim::Obstacle ob;
  ob.at_time = 3.48;  // the fastest tip motion of this run (bench/eval_reaction.cpp picks it)
  o.obstacle = ob;
  const sim::SimResult probe = sim::simulate(model, [&] {
    auto p = o;
    p.obstacle.reset();
    return p;
  }());
  DetectorConfig dc;
  const int n = model.dof();
  VectorXd th(n);
  for (int j = 0; j < n; ++j)
    th[j] = 0.1 * *model.drives()[static_cast<std::size_t>(j)].torque_limit;  // Cho 2012: 10 %
  dc.thresholds = {th, th, VectorXd::Zero(n)};
  const ReactionParams rp =
      default_reaction_params(mode, sim::inertia_diagonal(model, probe.log.q.col(0)));
  sim::ReactionLoop loop(model, truth_friction(probe.friction), dc, rp, o);
  o.control_hook = &loop;
  Hit h;
  h.run = sim::simulate(model, o);
  h.trace = loop.trace();
  h.onset = std::nan("");
  for (const auto& c : h.run.contacts)
    if (c.kind == "obstacle" && std::isnan(h.onset)) h.onset = c.onset;
  REQUIRE(!std::isnan(h.onset));
  REQUIRE(h.trace.t_detect);
  const Log& log = h.run.log;
  for (std::size_t k = 0; k < log.n_samples(); ++k) {
    const double a = h.run.tau_c.col(static_cast<Eigen::Index>(k)).cwiseAbs().maxCoeff();
    if (log.t[k] >= *h.trace.t_detect + 0.005) h.peak_after = std::max(h.peak_after, a);
    if (std::abs(log.t[k] - (h.onset + 1.0)) < 0.5e-3) h.at_1s = a;
  }
  return h;
}

}  // namespace

TEST_CASE("closed loop: stop and damper cut the contact torque after detection against no reaction",
          "[sim][reaction][obstacle]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  const Hit none = run_hit(model, ReactionMode::kNone);
  const Hit stop = run_hit(model, ReactionMode::kStop);
  const Hit damper = run_hit(model, ReactionMode::kDamper);
  // The detector fires on the hit, not before it, within a few control cycles of a hard impact.
  for (const Hit* h : {&none, &stop, &damper}) {
    CHECK(*h->trace.t_detect >= h->onset);
    CHECK(*h->trace.t_detect <= h->onset + 0.02);
    CHECK(h->trace.faults == 0);
  }
  // Up to the reaction the three runs are the same physics: the impact looks alike.
  CHECK(stop.trace.t_detect == none.trace.t_detect);
  INFO("peak contact torque after detection: none "
       << none.peak_after << ", stop " << stop.peak_after << ", damper " << damper.peak_after
       << "; 1 s after the touch: none " << none.at_1s << ", stop " << stop.at_1s << ", damper "
       << damper.at_1s);
  // Without a reaction the controller pushes on: more than the impact (the torque at detection).
  double at_detect = 0.0;
  for (std::size_t k = 0; k < none.run.log.n_samples(); ++k)
    if (none.run.log.t[k] <= *none.trace.t_detect)
      at_detect = none.run.tau_c.col(static_cast<Eigen::Index>(k)).cwiseAbs().maxCoeff();
  CHECK(none.peak_after > at_detect);
  // A reaction must not add to the impact: its peak after acting stays below the torque already
  // there at detection, and far below the pushing controller's.
  CHECK(stop.peak_after < at_detect);
  CHECK(damper.peak_after < at_detect);
  CHECK(stop.peak_after < 0.25 * none.peak_after);
  CHECK(damper.peak_after < 0.25 * none.peak_after);
  // One second later: no reaction still presses with the full controller effort; stop holds the
  // pose at the touch (only the penetration at detection, a few cycles' travel, stays loaded),
  // damper rests against the sphere under gravity compensation (at most the stiction can hold).
  CHECK(stop.at_1s < 0.25 * none.at_1s);
  CHECK(damper.at_1s < 0.25 * none.at_1s);

  // Stop holds: after the reaction the arm stays within |dq_detect| / wn of the detection pose
  // (a PD stop from velocity v with damping ratio 0.9 travels less than v / wn) plus the contact's
  // static deflection, and is at rest 1 s later.
  const double wn = 2.0 * M_PI * 10.0;
  const Log& log = stop.run.log;
  std::size_t k_det = 0;
  while (log.t[k_det] < *stop.trace.t_detect) ++k_det;
  const VectorXd q_det = log.q.col(static_cast<Eigen::Index>(k_det));
  const double v_det = log.dq.col(static_cast<Eigen::Index>(k_det)).cwiseAbs().maxCoeff();
  double excursion = 0.0, v_late = 0.0;
  for (std::size_t k = k_det; k < log.n_samples(); ++k) {
    const auto c = static_cast<Eigen::Index>(k);
    excursion = std::max(excursion, (log.q.col(c) - q_det).cwiseAbs().maxCoeff());
    if (log.t[k] > *stop.trace.t_detect + 1.0)
      v_late = std::max(v_late, log.dq.col(c).cwiseAbs().maxCoeff());
  }
  INFO("stop: excursion " << excursion << " rad, v at detection " << v_det << " rad/s, late |dq| "
                          << v_late);
  CHECK(excursion < v_det / wn + 1e-3);
  CHECK(v_late < 1e-3);
}
