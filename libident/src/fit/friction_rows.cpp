// fit_friction's per-log step (friction_fit_steps.hpp): the observer on the log, its regions and
// breakaway events, and every joint's regressor rows into its accumulator.

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <utility>

#include "friction_fit_steps.hpp"
#include "ident/core/parallel.hpp"
#include "ident/observe/filter.hpp"
#include "ident/observe/motor_observer.hpp"

namespace ident::friction_steps {
namespace {

/// Overwrites u (n x N, the observer run's u_direct) with beta - (p_k - p_{k-1}) / h from the
/// logged velocity on the samples a breakaway event may read: before every start from rest in
/// `regions`, back by BreakawayOptions' longest window plus ramp_min_samples + 4 steps.
void logged_direct_input(const RobotModel& model, const Log& log, const Eigen::MatrixXd& tau,
                         const RegionMap& regions, const FrictionFitOptions& opt,
                         Eigen::MatrixXd& u) {
  const std::size_t N = log.n_samples();
  if (N < 2) return;
  const BreakawayOptions& b = opt.breakaway;
  const double h = log.dt_median > 0.0
                       ? log.dt_median
                       : (log.t.back() - log.t.front()) / static_cast<double>(N - 1);
  const double before =
      std::max(b.pre_window, b.ramp_window + b.ramp_lookback) + (b.ramp_min_samples + 4) * h;
  std::vector<char> need(N, 0);
  for (int j = 0; j < regions.n; ++j) {
    for (std::size_t k = 1; k < N; ++k) {
      if (regions.at(j, k) != Region::kSlip || regions.at(j, k - 1) == Region::kSlip) continue;
      for (std::size_t i = k + 1; i-- > 0 && log.t[i] >= log.t[k] - before;) need[i] = 1;
      if (k + 1 < N) need[k + 1] = 1;
    }
  }
  auto fill = [&](auto& obs, auto&& feed) {
    for (std::size_t a = 0; a < N;) {
      if (!need[a]) {
        ++a;
        continue;
      }
      std::size_t e = a;
      while (e < N && need[e]) ++e;
      // Segment [a, e): start one sample early for p_{k-1}.
      const std::size_t s0 = a > 0 ? a - 1 : a;
      obs.reset();
      Eigen::VectorXd prev_p;
      for (std::size_t i = s0; i < e; ++i) {
        feed(i);
        if (i > s0)
          u.col(static_cast<Eigen::Index>(i)) =
              obs.beta() - (obs.momentum() - prev_p) / (log.t[i] - log.t[i - 1]);
        prev_p = obs.momentum();
      }
      a = e;
    }
  };
  if (opt.source == FrictionSource::kTorqueSensor) {
    MotorFrictionObserver obs(model.armature(), opt.observer);
    fill(obs, [&](std::size_t i) {
      const auto c = static_cast<Eigen::Index>(i);
      obs.update(log.t[i], log.dq.col(c), tau.col(c), log.tau_j.col(c));
    });
  } else {
    MomentumObserver obs(model, opt.observer);
    fill(obs, [&](std::size_t i) {
      const auto c = static_cast<Eigen::Index>(i);
      obs.update(log.t[i], log.q.col(c), log.dq.col(c), tau.col(c));
    });
  }
}

/// The observer run on one log, with the drive torque it was given (despiked or as logged).
struct ObservedLog {
  ObserverRun run;
  Eigen::MatrixXd despiked;   // the despiked torque, when despiking changed a sample; else empty
  bool own_velocity = false;  // true: the observer's velocity is not the logged dq
  /// The torque the observer used (no copy of the log's: n x N doubles).
  [[nodiscard]] const Eigen::MatrixXd& tau(const Log& log) const {
    return despiked.size() ? despiked : log.tau;
  }
};

/// The observer's inputs as the options say (velocity: observer_velocity(); torque: despike()),
/// and its run. Notes: the measured lag, despiked samples, an unstable Euler step, time gaps.
ObservedLog observe_log(const RobotModel& model, const Log& log, const std::string& name,
                        const FrictionFitOptions& opt, std::vector<std::string>& notes) {
  const std::size_t N = log.n_samples();
  // The observer's momentum p = M dq is where a lagging (causally filtered) logged velocity
  // does harm: K (p - p(0)) carries M q'' x lag into r. Offline, the velocity can come from the
  // positions with a zero-phase central difference instead (the regions and the regressor get
  // theirs from RegressorVelocity, the breakaway events keep the logged one: accumulate_log).
  Eigen::MatrixXd v_observer;  // empty: the logged dq
  if (opt.observer_velocity != ObserverVelocity::kLogged && N >= 3) {
    std::string note;
    v_observer = observer_velocity(log, opt.observer_velocity, &note);
    if (!note.empty()) notes.push_back(name + ": " + note);
  }
  const Eigen::MatrixXd& dq_observer = v_observer.size() ? v_observer : log.dq;
  Eigen::MatrixXd despiked;  // empty: the logged torque
  if (opt.despike) {
    // despike() treats each joint's row on its own: one joint per task (the observe library it
    // lives in is the runtime's, which links no thread pool).
    despiked.resize(log.tau.rows(), log.tau.cols());
    std::vector<std::size_t> per_joint(static_cast<std::size_t>(log.tau.rows()), 0);
    parallel_for(log.tau.rows(), [&](std::ptrdiff_t b, std::ptrdiff_t e) {
      for (std::ptrdiff_t j = b; j < e; ++j)
        despiked.row(j) =
            despike(log.tau.row(j), opt.despike_threshold, &per_joint[static_cast<std::size_t>(j)]);
    });
    std::size_t spikes = 0;
    for (std::size_t c : per_joint) spikes += c;
    if (spikes > 0) {
      notes.push_back(
          fmt::format("{}: despiking replaced {} drive torque {} (single-sample spikes above {} "
                      "robust sigma of their "
                      "+-3-sample neighbourhood) by the neighbourhood's median",
                      name, spikes, spikes == 1 ? "sample" : "samples", opt.despike_threshold));
    } else {
      despiked.resize(0, 0);
    }
  }
  const Eigen::MatrixXd& tau_observer = despiked.size() ? despiked : log.tau;
  ObservedLog out;
  out.run = opt.source == FrictionSource::kTorqueSensor
                ? run_motor_observer(model.armature(), log, opt.observer, dq_observer, tau_observer)
                : run_observer(model, log, opt.observer, dq_observer, tau_observer);
  out.despiked = std::move(despiked);
  out.own_velocity = v_observer.size() != 0;
  const ObserverRun& run = out.run;
  if (opt.observer.discretization == Discretization::kEuler && run.max_gain_step > 1.0) {
    notes.push_back(
        fmt::format("{}: Euler observer with K*dt up to {:.3g} ({}): use the exact discretization",
                    name, run.max_gain_step, run.max_gain_step >= 2.0 ? "unstable" : "rings"));
  }
  if (!log.gaps.empty()) {
    notes.push_back(fmt::format("{}: {} (longest {:.4g} s); the observer uses the real time steps",
                                name, count_text(log.gaps.size(), "time gap"), log.dt_max));
  }
  return out;
}

/// 1 at the samples of log li inside a FrictionFitOptions::exclude segment.
std::vector<char> excluded_samples(const Log& log, std::size_t li,
                                   const std::vector<TimeSegment>& exclude) {
  const std::size_t N = log.n_samples();
  std::vector<char> excluded(N, 0);
  for (const TimeSegment& s : exclude) {
    if (s.log != -1 && s.log != static_cast<int>(li)) continue;
    for (std::size_t k = 0; k < N; ++k) {
      if (log.t[k] >= s.t0 && log.t[k] <= s.t1) excluded[k] = 1;
    }
  }
  return excluded;
}

/// The breakaway events of one log outside the excluded samples, into each joint's accumulator.
/// `regions` are the logged velocity's (the events read the holding torque up to the first slip
/// sample, and a zero-phase velocity sees the motion before it starts).
void add_breakaway_events(const RobotModel& model, const Log& log, const FrictionFitOptions& opt,
                          const Eigen::VectorXd& K, const ObservedLog& obs,
                          const RegionMap& regions, const std::vector<char>& excluded,
                          std::vector<JointAccumulator>& acc) {
  // The events' holding torque u_direct with the logged velocity, computed only where an
  // event can read it (before every start from rest); elsewhere it stays the observer run's.
  Eigen::MatrixXd u_events;
  if (obs.own_velocity && !log.dq_differentiated) {
    u_events = obs.run.u_direct;
    logged_direct_input(model, log, obs.tau(log), regions, opt, u_events);
  }
  const Eigen::MatrixXd& u_ev = u_events.size() ? u_events : obs.run.u_direct;
  for (const BreakawayEvent& ev :
       find_breakaway_events(log, regions, u_ev, obs.run.r, K, opt.breakaway)) {
    if (excluded[ev.sample] != 0) continue;
    JointAccumulator& a = acc[static_cast<std::size_t>(ev.joint)];
    a.events.push_back(ev);
    // The joint's temperature while it held (the last rest sample before the start).
    const std::size_t k = ev.sample > 0 ? ev.sample - 1 : 0;
    a.event_temperature.push_back(
        log.has_temperature ? log.temperature(ev.joint, static_cast<Eigen::Index>(k)) : kNaN);
  }
}

/// Joint j's regressor rows of log li (the filtered or plain regressor of the header) into `a`,
/// with its region counts, the holding torques of its breakaway samples and column support.
/// `vlog` carries the velocity of the regions and the regressor; `tau_l` the transmitted torque
/// (n x N, load term; empty otherwise). With the terms, the row is friction_regressor's at the
/// sample's temperature (log.temperature, NaN: T_ref) and tau_l, with a.shape's v_s and T_ref;
/// a Stribeck profile's extra columns (JointAccumulator) follow it.
void add_joint_rows(int j, const Log& log, std::size_t li, const Log& vlog,
                    const RegionMap& regions, const ObserverRun& run, const FrictionFitOptions& opt,
                    double K, const std::vector<char>& excluded, const Eigen::MatrixXd& tau_l,
                    JointAccumulator& a) {
  const FrictionModelType type = opt.model;
  const bool offset = opt.offset;
  const FrictionTerms& terms = opt.terms;
  const int m_model = a.model_m;
  const int m = a.ls.size();
  const int G = static_cast<int>(a.profile_vs.size());
  const double delta = a.shape.positive.stribeck_exponent;
  const bool temps = log.has_temperature && log.temperature.cols() > 0;
  const bool filtered = opt.regressor == RegressorKind::kFiltered;
  const Discretization disc = opt.observer.discretization;
  const bool measured = opt.rest == RestSamples::kMeasured;
  const bool asym = type == FrictionModelType::kAsymmetric;
  const std::size_t N = log.n_samples();
  Eigen::VectorXd raw(m), raw_prev(m), filt(m);
  filt.setZero();
  double z_filt = 0.0, z_prev = 0.0;  // the known rest input and its filtered value
  const double warmup = filtered ? 0.0 : opt.warmup_periods / K;
  for (std::size_t k = 0; k < N; ++k) {
    const Eigen::Index kk = static_cast<Eigen::Index>(k);
    const Region region = regions.at(j, k);
    const double dq = vlog.dq(j, kk);
    const double hold = sign_of(run.r(j, kk));
    const bool at_rest = region != Region::kSlip;
    double z = 0.0;
    const double temp = temps ? log.temperature(j, kk) : kNaN;
    if (measured && at_rest) {
      raw.setZero();
      z = run.u_direct(j, kk);
    } else if (terms.any()) {
      FrictionInput in;
      in.region = region;
      in.dq = dq;
      in.hold_sign = hold;
      in.temperature = temp;
      in.load_torque = tau_l.size() ? tau_l(j, kk) : 0.0;
      friction_regressor(type, terms, offset, a.shape, in, raw.head(m_model));
    } else {
      friction_regressor(type, offset, region, dq, hold, raw.head(m_model));
    }
    if (G > 0) {
      raw.tail(m - m_model).setZero();
      if (region == Region::kSlip) {
        const int side = asym && dq < 0.0 ? 1 : 0;
        for (int g = 0; g < G; ++g)
          raw[m_model + side * G + g] =
              sign_of(dq) * stribeck_weight(dq, a.profile_vs[static_cast<std::size_t>(g)], delta);
      }
    }
    const double* row = raw.data();
    if (filtered) {
      if (k > 0) {
        const FilterStep fs = filter_step(K, log.t[k] - log.t[k - 1], disc);
        filt = fs.a * filt + fs.b0 * raw_prev + fs.b1 * raw;
        z_filt = fs.a * z_filt + fs.b0 * z_prev + fs.b1 * z;
      }
      raw_prev = raw;
      z_prev = z;
      row = filt.data();
    } else if (log.t[k] - log.t[0] < warmup || (measured && at_rest)) {
      continue;
    }
    if (excluded[k] != 0) continue;
    if (std::isfinite(temp)) {
      a.t_min = std::isnan(a.t_min) ? temp : std::min(a.t_min, temp);
      a.t_max = std::isnan(a.t_max) ? temp : std::max(a.t_max, temp);
    }
    switch (region) {
      case Region::kSlip:
        (dq > 0.0 ? a.slip_pos : a.slip_neg) += 1;
        break;
      case Region::kStick:
        ++a.stick;
        break;
      case Region::kBreakaway: {
        ++a.breakaway;
        const int side = asym && hold < 0.0 ? 1 : 0;
        a.hold_sum[static_cast<std::size_t>(side)] += hold * run.u_direct(j, kk);
        a.hold_count[static_cast<std::size_t>(side)] += 1;
        break;
      }
    }
    for (int i = 0; i < m; ++i) a.support[static_cast<std::size_t>(i)] += raw[i] != 0.0 ? 1 : 0;
    const double y = run.r(j, kk) - z_filt;
    a.ls.add(row, y);
    if (a.keep) {
      a.rows.add(row, y);
      a.row_t.push_back(log.t[k]);
      a.row_v.push_back(std::abs(dq));
      a.row_log.push_back(static_cast<int>(li));
    }
  }
}

}  // namespace

void accumulate_log(const RobotModel& model, const Log& log, std::size_t li,
                    const FrictionFitOptions& opt, const Eigen::VectorXd& K,
                    const RegionOptions& ropt, std::vector<JointAccumulator>& acc,
                    std::vector<std::string>& notes) {
  const std::string name = log.path.empty() ? fmt::format("log {}", li + 1) : log.path;
  const ObservedLog obs = observe_log(model, log, name, opt, notes);
  // Velocity of the regions and the regressor: the logged one, or a wide central difference of
  // q (zero phase; averaging over 2w steps divides the encoder quantization's step by 2w).
  const bool from_positions =
      opt.regressor_velocity == RegressorVelocity::kFromPositions && log.n_samples() >= 3;
  const Log vel = from_positions ? velocity_log(log, opt.velocity_window) : Log();
  const Log& vlog = vel.n_samples() ? vel : log;
  const RegionMap regions = classify_regions(vlog, ropt);
  // Breakaway events (static friction) keep the causal logged velocity: the holding torque's
  // ramp is read up to the first slip sample, and a zero-phase velocity (regions or the
  // observer's momentum) sees the motion, and the drop of the holding torque, before it starts.
  const RegionMap event_regions = &vlog == &log ? RegionMap() : classify_regions(log, ropt);
  const RegionMap& ev_regions = event_regions.n > 0 ? event_regions : regions;
  const std::vector<char> excluded = excluded_samples(log, li, opt.exclude);
  add_breakaway_events(model, log, opt, K, obs, ev_regions, excluded, acc);
  // The transmitted torque of the load term: the drive torque minus the observer's residual
  // (sensorless: ~ the rigid-body torque), or the measured joint torque (torque sensor).
  Eigen::MatrixXd tau_l;
  if (opt.terms.load) {
    tau_l = opt.source == FrictionSource::kTorqueSensor ? log.tau_j
                                                        : Eigen::MatrixXd(obs.tau(log) - obs.run.r);
  }
  // Joints in parallel: joint j reads the shared inputs and writes acc[j] only, in sample order
  // (the same sums as a serial loop, for any thread count).
  parallel_for(log.n_joints, [&](std::ptrdiff_t b, std::ptrdiff_t e) {
    for (std::ptrdiff_t j = b; j < e; ++j) {
      add_joint_rows(static_cast<int>(j), log, li, vlog, regions, obs.run, opt,
                     K[static_cast<Eigen::Index>(j)], excluded, tau_l,
                     acc[static_cast<std::size_t>(j)]);
    }
  });
}

}  // namespace ident::friction_steps
