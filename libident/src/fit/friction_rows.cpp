// fit_friction's per-log step (friction_fit_steps.hpp): the observer on the log, its regions and
// breakaway events, and every joint's regressor rows into its accumulator.

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <utility>

#include "friction_fit_steps.hpp"
#include "ident/core/parallel.hpp"
#include "ident/observe/filter.hpp"
#include "ident/observe/despike.hpp"
#include "ident/observe/motor_observer.hpp"
#include "ident/observe/observer_run.hpp"
#include "ident/observe/regions.hpp"
#include "ident/observe/velocity.hpp"

namespace ident::friction_steps {
namespace {

/// The drive torque the observer is given: the logged one, with the samples despike() replaces
/// (per joint, in sample order) when despiking is on. No n x N copy.
struct DriveTorque {
  const Log& log;
  std::vector<std::vector<std::pair<Eigen::Index, double>>> fixed;  ///< per joint (k, value)
  /// Columns [k0, k0 + nb) into tau (sized).
  void fill(Eigen::Index k0, Eigen::Index nb, Eigen::MatrixXd& tau) const {
    tau = log.tau.middleCols(k0, nb);
    for (std::size_t j = 0; j < fixed.size(); ++j) {
      const auto& f = fixed[j];
      auto it = std::lower_bound(
          f.begin(), f.end(), k0,
          [](const std::pair<Eigen::Index, double>& a, Eigen::Index k) { return a.first < k; });
      for (; it != f.end() && it->first < k0 + nb; ++it)
        tau(static_cast<Eigen::Index>(j), it->first - k0) = it->second;
    }
  }
};

/// The despiked samples of every joint (one joint per task), and the note when there are any.
DriveTorque drive_torque(const Log& log, const std::string& name, const FrictionFitOptions& opt,
                         std::vector<std::string>& notes) {
  DriveTorque tau{log, {}};
  if (!opt.despike) return tau;
  // despike_row treats each joint's row on its own: one joint per task (the observe library it
  // lives in is the runtime's, which links no thread pool).
  const Eigen::Index n = log.tau.rows();
  tau.fixed.resize(static_cast<std::size_t>(n));
  parallel_for(n, [&](std::ptrdiff_t b, std::ptrdiff_t e) {
    for (std::ptrdiff_t j = b; j < e; ++j) {
      auto& f = tau.fixed[static_cast<std::size_t>(j)];
      (void)despike_row(log.tau.data() + j, log.tau.cols(), n, opt.despike_threshold,
                        [&f](Eigen::Index k, double m) { f.emplace_back(k, m); });
    }
  });
  std::size_t spikes = 0;
  for (const auto& f : tau.fixed) spikes += f.size();
  if (spikes > 0) {
    notes.push_back(
        fmt::format("{}: despiking replaced {} drive torque {} (single-sample spikes above {} "
                    "robust sigma of their "
                    "+-3-sample neighbourhood) by the neighbourhood's median",
                    name, spikes, spikes == 1 ? "sample" : "samples", opt.despike_threshold));
  } else {
    tau.fixed.clear();
  }
  return tau;
}

/// The breakaway events of one log while its observer streams: each event's window of u_direct
/// and r (breakaway_windows), filled block by block.
struct EventSamples {
  std::vector<BreakawayWindow> windows;
  std::vector<std::vector<double>> u, r;  ///< per window: [u_begin, sample), [r_begin, r_end)
  std::vector<std::vector<std::size_t>> of_joint;  ///< per joint, its windows in sample order

  EventSamples(std::vector<BreakawayWindow> w, int n) : windows(std::move(w)) {
    u.resize(windows.size());
    r.resize(windows.size());
    of_joint.resize(static_cast<std::size_t>(n));
    for (std::size_t e = 0; e < windows.size(); ++e) {
      u[e].resize(windows[e].event.sample - windows[e].u_begin);
      r[e].resize(windows[e].r_end - windows[e].r_begin);
      of_joint[static_cast<std::size_t>(windows[e].event.joint)].push_back(e);
    }
  }
  /// The block's part of every window.
  void gather(const ObserverBlock& blk) {
    const auto k0 = static_cast<std::size_t>(blk.k0);
    const std::size_t k1 = k0 + static_cast<std::size_t>(blk.r.cols());
    for (std::size_t e = 0; e < windows.size(); ++e) {
      const BreakawayWindow& w = windows[e];
      const auto j = static_cast<Eigen::Index>(w.event.joint);
      for (std::size_t i = std::max(k0, w.u_begin); i < std::min(k1, w.event.sample); ++i)
        u[e][i - w.u_begin] = blk.u_direct(j, static_cast<Eigen::Index>(i - k0));
      for (std::size_t i = std::max(k0, w.r_begin); i < std::min(k1, w.r_end); ++i)
        r[e][i - w.r_begin] = blk.r(j, static_cast<Eigen::Index>(i - k0));
    }
  }
  /// Sets u_direct of joint j at sample i where an event window reads it.
  void set_u(int j, std::size_t i, double value) {
    const std::vector<std::size_t>& list = of_joint[static_cast<std::size_t>(j)];
    const auto it =
        std::upper_bound(list.begin(), list.end(), i,
                         [&](std::size_t k, std::size_t e) { return k < windows[e].event.sample; });
    if (it == list.end()) return;
    const BreakawayWindow& w = windows[*it];
    if (i >= w.u_begin) u[*it][i - w.u_begin] = value;
  }
};

/// Overwrites the events' u_direct with beta - (p_k - p_{k-1}) / h from the logged velocity on
/// the samples a breakaway event may read: before every start from rest in `regions`, back by
/// BreakawayOptions' longest window plus ramp_min_samples + 4 steps.
void logged_direct_input(const RobotModel& model, const Log& log, const DriveTorque& tau,
                         const RegionMap& regions, const FrictionFitOptions& opt,
                         EventSamples& events) {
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
  Eigen::MatrixXd tau_i;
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
      Eigen::VectorXd prev_p, u;
      for (std::size_t i = s0; i < e; ++i) {
        tau.fill(static_cast<Eigen::Index>(i), 1, tau_i);
        feed(i, tau_i.col(0));
        if (i > s0) {
          u = obs.beta() - (obs.momentum() - prev_p) / (log.t[i] - log.t[i - 1]);
          for (int j = 0; j < regions.n; ++j) events.set_u(j, i, u[j]);
        }
        prev_p = obs.momentum();
      }
      a = e;
    }
  };
  if (opt.source == FrictionSource::kTorqueSensor) {
    MotorFrictionObserver obs(model.armature(), opt.observer);
    fill(obs, [&](std::size_t i, const auto& tau_c) {
      const auto c = static_cast<Eigen::Index>(i);
      obs.update(log.t[i], log.dq.col(c), tau_c, log.tau_j.col(c));
    });
  } else {
    MomentumObserver obs(model, opt.observer);
    fill(obs, [&](std::size_t i, const auto& tau_c) {
      const auto c = static_cast<Eigen::Index>(i);
      obs.update(log.t[i], log.q.col(c), log.dq.col(c), tau_c);
    });
  }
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

/// One joint's regressor filter state, carried from block to block.
struct RowState {
  explicit RowState(int m) : raw_prev(Eigen::VectorXd::Zero(m)), filt(Eigen::VectorXd::Zero(m)) {}
  Eigen::VectorXd raw_prev, filt;
  double z_filt = 0.0, z_prev = 0.0;  // the known rest input and its filtered value
  FilterStepCache step;               // the filter's coefficients of the last step
};

/// What one block of the observer's run gives joint j's rows: the block's residual and direct
/// input, the regressor's velocity and the transmitted torque (load term; empty otherwise).
struct RowBlock {
  Eigen::Index k0 = 0, nb = 0;
  const Eigen::MatrixXd* r = nullptr;
  const Eigen::MatrixXd* u_direct = nullptr;
  const Eigen::MatrixXd* dq = nullptr;
  const Eigen::MatrixXd* tau_l = nullptr;
};

/// Joint j's regressor rows of one block of log li (the filtered or plain regressor of the
/// header) into `a`, with its region counts, the holding torques of its breakaway samples and
/// column support. With the terms, the row is friction_regressor's at the sample's temperature
/// (log.temperature, NaN: T_ref) and tau_l, with a.shape's v_s and T_ref; a Stribeck profile's
/// extra columns (JointAccumulator) follow it.
void add_joint_rows(int j, const Log& log, std::size_t li, const RegionMap& regions,
                    const RowBlock& blk, const FrictionFitOptions& opt, double K,
                    const std::vector<char>& excluded, RowState& st, JointAccumulator& a) {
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
  // The joint's state and counts in locals while the block runs, a cache line apart from
  // anything another joint's task writes (neighbouring joints' small blocks share lines).
  constexpr Eigen::Index kPad = 8;
  Eigen::VectorXd work(3 * m + 4 * kPad);
  auto raw = work.segment(kPad, m);
  auto raw_prev = work.segment(m + 2 * kPad, m);
  auto filt = work.segment(2 * m + 3 * kPad, m);
  raw_prev = st.raw_prev;
  filt = st.filt;
  double z_filt = st.z_filt, z_prev = st.z_prev;
  FilterStepCache step = st.step;
  std::vector<std::size_t> support(static_cast<std::size_t>(m + 2 * kPad), 0);
  std::size_t slip_pos = 0, slip_neg = 0, stick = 0, breakaway = 0;
  double hold_sum[2] = {a.hold_sum[0], a.hold_sum[1]};  // summed in sample order, as one loop
  std::size_t hold_count[2] = {0, 0};
  double t_min = a.t_min, t_max = a.t_max;
  const double warmup = filtered ? 0.0 : opt.warmup_periods / K;
  for (Eigen::Index i = 0; i < blk.nb; ++i) {
    const Eigen::Index kk = blk.k0 + i;
    const auto k = static_cast<std::size_t>(kk);
    const Region region = regions.at(j, k);
    const double dq = (*blk.dq)(j, i);
    const double r = (*blk.r)(j, i);
    const double u_direct = (*blk.u_direct)(j, i);
    const double hold = sign_of(r);
    const bool at_rest = region != Region::kSlip;
    double z = 0.0;
    const double temp = temps ? log.temperature(j, kk) : kNaN;
    if (measured && at_rest) {
      raw.setZero();
      z = u_direct;
    } else if (terms.any()) {
      FrictionInput in;
      in.region = region;
      in.dq = dq;
      in.hold_sign = hold;
      in.temperature = temp;
      in.load_torque = blk.tau_l ? (*blk.tau_l)(j, i) : 0.0;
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
        const FilterStep& fs = step(K, log.t[k] - log.t[k - 1], disc);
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
      t_min = std::isnan(t_min) ? temp : std::min(t_min, temp);
      t_max = std::isnan(t_max) ? temp : std::max(t_max, temp);
    }
    switch (region) {
      case Region::kSlip:
        (dq > 0.0 ? slip_pos : slip_neg) += 1;
        break;
      case Region::kStick:
        ++stick;
        break;
      case Region::kBreakaway: {
        ++breakaway;
        const int side = asym && hold < 0.0 ? 1 : 0;
        hold_sum[side] += hold * u_direct;
        hold_count[side] += 1;
        break;
      }
    }
    for (int c = 0; c < m; ++c)
      support[static_cast<std::size_t>(kPad + c)] += raw[c] != 0.0 ? 1 : 0;
    const double y = r - z_filt;
    a.ls.add(row, y);
    if (a.keep) {
      a.rows.add(row, y);
      a.row_t.push_back(log.t[k]);
      a.row_v.push_back(std::abs(dq));
      a.row_log.push_back(static_cast<int>(li));
    }
  }
  st.raw_prev = raw_prev;
  st.filt = filt;
  st.z_filt = z_filt;
  st.z_prev = z_prev;
  st.step = step;
  for (int c = 0; c < m; ++c)
    a.support[static_cast<std::size_t>(c)] += support[static_cast<std::size_t>(kPad + c)];
  a.slip_pos += slip_pos;
  a.slip_neg += slip_neg;
  a.stick += stick;
  a.breakaway += breakaway;
  for (int side = 0; side < 2; ++side) {
    a.hold_sum[side] = hold_sum[side];
    a.hold_count[side] += hold_count[side];
  }
  a.t_min = t_min;
  a.t_max = t_max;
}

}  // namespace

void accumulate_log(const RobotModel& model, const Log& log, std::size_t li,
                    const FrictionFitOptions& opt, const Eigen::VectorXd& K,
                    const RegionOptions& ropt, std::vector<JointAccumulator>& acc,
                    std::vector<std::string>& notes) {
  const std::string name = log.path.empty() ? fmt::format("log {}", li + 1) : log.path;
  const int n = log.n_joints;
  const std::size_t N = log.n_samples();
  // Nothing of size n x N is kept: the observer streams block by block (stream_observer), and
  // each block's velocities, torques, residuals and rows are made and used in it. What stays for
  // the whole log: the region maps and exclusions (a byte a sample), the despiked samples, the
  // samples the breakaway events read.
  //
  // The observer's momentum p = M dq is where a lagging (causally filtered) logged velocity
  // does harm: K (p - p(0)) carries M q'' x lag into r. Offline, the velocity can come from the
  // positions with a zero-phase central difference instead (the regions and the regressor get
  // theirs from RegressorVelocity, the breakaway events keep the logged one).
  const bool own_velocity = opt.observer_velocity != ObserverVelocity::kLogged && N >= 3;
  Eigen::MatrixXd v_lag;  // the lag-corrected velocity (a whole-log estimate), when chosen
  if (own_velocity && opt.observer_velocity == ObserverVelocity::kLagCorrected) {
    std::string note;
    v_lag = lag_corrected_velocity(log, &note);
    if (!note.empty()) notes.push_back(name + ": " + note);
  }
  const DriveTorque tau = drive_torque(log, name, opt, notes);
  auto observer_input = [&](Eigen::Index k0, Eigen::Index nb, Eigen::MatrixXd& dq,
                            Eigen::MatrixXd& tau_b) {
    if (!own_velocity)
      dq = log.dq.middleCols(k0, nb);
    else if (v_lag.size())
      dq = v_lag.middleCols(k0, nb);
    else
      differentiate_columns(log.t, log.q, k0, nb, dq);
    tau.fill(k0, nb, tau_b);
  };
  // Velocity of the regions and the regressor: the logged one, or a wide central difference of
  // q (zero phase; averaging over 2w steps divides the encoder quantization's step by 2w).
  const bool from_positions = opt.regressor_velocity == RegressorVelocity::kFromPositions && N >= 3;
  const std::size_t w = from_positions ? smoothing_half_width(log.t, opt.velocity_window) : 0;
  auto regressor_velocity = [&](Eigen::Index k0, Eigen::Index nb, Eigen::MatrixXd& dq) {
    if (from_positions)
      smoothed_velocity_columns(log.t, log.q, w, k0, nb, dq);
    else
      dq = log.dq.middleCols(k0, nb);
  };
  const RegionMap regions = from_positions
                                ? classify_regions(log, ropt, regressor_velocity, kObserverBlock)
                                : classify_regions(log, ropt);
  // Breakaway events (static friction) keep the causal logged velocity: the holding torque's
  // ramp is read up to the first slip sample, and a zero-phase velocity (regions or the
  // observer's momentum) sees the motion, and the drop of the holding torque, before it starts.
  const RegionMap event_regions = from_positions ? classify_regions(log, ropt) : RegionMap();
  const RegionMap& ev_regions = from_positions ? event_regions : regions;
  const std::vector<char> excluded = excluded_samples(log, li, opt.exclude);
  EventSamples events(breakaway_windows(log, ev_regions, K, opt.breakaway), n);

  // The observer, block by block: the events' samples, the transmitted torque of the load term
  // (the drive torque minus the observer's residual, sensorless: ~ the rigid-body torque; or the
  // measured joint torque), then every joint's rows.
  std::vector<RowState> state;
  for (int j = 0; j < n; ++j) state.emplace_back(acc[static_cast<std::size_t>(j)].ls.size());
  Eigen::MatrixXd v_block, tau_l;
  auto sink = [&](const ObserverBlock& blk) {
    events.gather(blk);
    RowBlock rb;
    rb.k0 = blk.k0;
    rb.nb = blk.r.cols();
    rb.r = &blk.r;
    rb.u_direct = &blk.u_direct;
    regressor_velocity(rb.k0, rb.nb, v_block);
    rb.dq = &v_block;
    if (opt.terms.load) {
      if (opt.source == FrictionSource::kTorqueSensor)
        tau_l = log.tau_j.middleCols(rb.k0, rb.nb);
      else
        tau_l = blk.tau - blk.r;
      rb.tau_l = &tau_l;
    }
    // Joints in parallel: joint j reads the shared inputs and writes acc[j] only, in sample order
    // (the same sums as a serial loop, for any thread count).
    parallel_for(n, [&](std::ptrdiff_t b, std::ptrdiff_t e) {
      for (std::ptrdiff_t j = b; j < e; ++j) {
        const auto ju = static_cast<std::size_t>(j);
        add_joint_rows(static_cast<int>(j), log, li, regions, rb, opt,
                       K[static_cast<Eigen::Index>(j)], excluded, state[ju], acc[ju]);
      }
    });
  };
  const double max_gain_step =
      opt.source == FrictionSource::kTorqueSensor
          ? stream_motor_observer(model.armature(), log, opt.observer, observer_input, sink)
          : stream_observer(model, log, opt.observer, observer_input, sink);
  if (opt.observer.discretization == Discretization::kEuler && max_gain_step > 1.0) {
    notes.push_back(
        fmt::format("{}: Euler observer with K*dt up to {:.3g} ({}): use the exact discretization",
                    name, max_gain_step, max_gain_step >= 2.0 ? "unstable" : "rings"));
  }
  if (!log.gaps.empty()) {
    notes.push_back(fmt::format("{}: {} (longest {:.4g} s); the observer uses the real time steps",
                                name, count_text(log.gaps.size(), "time gap"), log.dt_max));
  }

  // The breakaway events outside the excluded samples, into each joint's accumulator. Their
  // holding torque u_direct comes from the logged velocity where an event can read it (before
  // every start from rest), when the observer had its own.
  if (own_velocity && !log.dq_differentiated)
    logged_direct_input(model, log, tau, ev_regions, opt, events);
  for (std::size_t e = 0; e < events.windows.size(); ++e) {
    const BreakawayEvent ev = finish_breakaway(events.windows[e], log.t, events.u[e].data(),
                                               events.r[e].data(), opt.breakaway);
    if (excluded[ev.sample] != 0) continue;
    JointAccumulator& a = acc[static_cast<std::size_t>(ev.joint)];
    a.events.push_back(ev);
    // The joint's temperature while it held (the last rest sample before the start).
    const std::size_t k = ev.sample > 0 ? ev.sample - 1 : 0;
    a.event_temperature.push_back(
        log.has_temperature ? log.temperature(ev.joint, static_cast<Eigen::Index>(k)) : kNaN);
  }
}

}  // namespace ident::friction_steps
