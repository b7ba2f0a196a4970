// fit_payload's per-log step (payload_fit_steps.hpp): the observer, the rest poses, and the slip
// segments' rows (filters restarted at each segment's start; header of payload_fit.hpp).

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "ident/observe/friction_model.hpp"
#include "ident/observe/momentum_observer.hpp"
#include "payload_fit_steps.hpp"

namespace ident::payload_steps {
namespace {

double median_step(const Log& log) {
  if (std::isfinite(log.dt_median) && log.dt_median > 0.0) return log.dt_median;
  std::vector<double> h;
  for (std::size_t k = 1; k < log.t.size(); ++k) h.push_back(log.t[k] - log.t[k - 1]);
  if (h.empty()) return kNaN;
  std::nth_element(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(h.size() / 2), h.end());
  return h[h.size() / 2];
}

/// max_j |ddq_j| at every sample: central difference of dq over +-w seconds (clamped at the ends).
std::vector<double> max_acceleration(const Log& log, double w) {
  const std::size_t N = log.n_samples();
  std::vector<double> out(N, 0.0);
  std::size_t lo = 0, hi = 0;
  for (std::size_t k = 0; k < N; ++k) {
    while (lo < k && log.t[k] - log.t[lo] > w) ++lo;
    while (hi + 1 < N && log.t[hi + 1] - log.t[k] <= w) ++hi;
    if (hi < k) hi = k;
    const double dt = log.t[hi] - log.t[lo];
    if (!(dt > 0.0)) continue;
    out[k] =
        ((log.dq.col(static_cast<Eigen::Index>(hi)) - log.dq.col(static_cast<Eigen::Index>(lo))) /
         dt)
            .cwiseAbs()
            .maxCoeff();
  }
  return out;
}

/// Rest poses of one log: every joint at rest (|dq| < eps) for >= min_rest, outside the excluded
/// samples; q and u_direct averaged over the second half of the rest.
void find_rest_poses(const Log& log, std::size_t li, const PayloadSetup& setup,
                     const PayloadFitOptions& opt, const ObserverRun& run,
                     const std::vector<char>& excluded, std::vector<RestPose>& rest_poses) {
  const int n = setup.n;
  const Eigen::VectorXd& eps = setup.eps;
  const std::size_t N = log.n_samples();
  std::size_t start = 0;
  bool in_rest = false;
  for (std::size_t k = 0; k <= N; ++k) {
    bool rest = k < N && excluded[k] == 0;
    for (int j = 0; rest && j < n; ++j)
      rest = std::abs(log.dq(j, static_cast<Eigen::Index>(k))) < eps[j];
    if (rest && !in_rest) {
      start = k;
      in_rest = true;
    } else if (!rest && in_rest) {
      in_rest = false;
      const std::size_t end = k - 1;
      if (log.t[end] - log.t[start] >= opt.min_rest) {
        const double tm = 0.5 * (log.t[start] + log.t[end]);
        RestPose p;
        p.log = li;
        p.q = Eigen::VectorXd::Zero(n);
        p.u = Eigen::VectorXd::Zero(n);
        std::size_t cnt = 0;
        for (std::size_t i = start; i <= end; ++i) {
          if (log.t[i] < tm) continue;
          if (cnt == 0) p.t0 = log.t[i];
          p.t1 = log.t[i];
          p.q += log.q.col(static_cast<Eigen::Index>(i));
          p.u += run.u_direct.col(static_cast<Eigen::Index>(i));
          ++cnt;
        }
        if (cnt > 0) {
          p.q /= static_cast<double>(cnt);
          p.u /= static_cast<double>(cnt);
          p.friction = Eigen::VectorXd::Constant(n, kNaN);
          rest_poses.push_back(std::move(p));
        }
      }
    }
  }
}

/// `p` with the term parameters the friction fit could not identify (NaN) at 0 (they then add
/// nothing, as in the runtime detector); a NaN Stribeck velocity already means no dip.
JointFrictionParameters usable_terms(JointFrictionParameters p) {
  const auto zero_nan = [](double& x) {
    if (!std::isfinite(x)) x = 0.0;
  };
  for (FrictionSide* s : {&p.positive, &p.negative}) {
    zero_nan(s->temperature.coulomb);
    zero_nan(s->temperature.static_friction);
    for (double& b : s->temperature.viscous) zero_nan(b);
    zero_nan(s->load);
  }
  return p;
}

/// The slip rows of one log: per joint, the samples with a known law, not excluded, `slow` (the
/// static method) and |dq| >= vmin; the filters restart where a segment starts (a sign change,
/// a gap, a skipped sample). Returns the number of rows added.
std::size_t add_slip_rows(const RobotModel& model, const Log& log, const FrictionFile& friction,
                          const PayloadSetup& setup, const PayloadFitOptions& opt,
                          const ObserverRun& run, double h_med, const std::vector<char>& excluded,
                          const std::vector<char>& slow, PayloadWorkspace& work, PayloadRows& acc,
                          PayloadFitResult& res) {
  const int n = setup.n;
  const int m = setup.m;
  const bool dynamic = setup.dynamic;
  const bool robust = setup.robust;
  const std::vector<JointLaw>& law = setup.law;
  const Eigen::VectorXd& K = setup.K;
  const Eigen::VectorXd& vmin = setup.vmin;
  const ObserverOptions& obs = setup.obs;
  const std::size_t N = log.n_samples();
  DynamicsWorkspace& ws = work.ws;
  PayloadRegressor* reg = work.reg;
  PayloadRegressorFilter& filter = work.filter;
  Eigen::VectorXd& row = work.row;
  Eigen::VectorXd& aug = work.aug;
  const Eigen::Vector3d& g_base = work.g_base;
  StreamingLeastSquares& ls = acc.ls;
  RegressionRows& rows = acc.rows;
  Eigen::MatrixXd& G = acc.G;
  std::vector<Eigen::MatrixXd>& Gj = acc.Gj;
  Eigen::Matrix3d& gscatter = acc.gscatter;
  Eigen::Vector3d& gsum = acc.gsum;
  std::size_t& gcount = acc.gcount;
  double& inflation_sum = acc.inflation_sum;
  Eigen::VectorXd z = Eigen::VectorXd::Zero(n), fz = Eigen::VectorXd::Zero(n),
                  tf_prev = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd sgn_prev = Eigen::VectorXd::Zero(n);
  std::vector<char> active(static_cast<std::size_t>(n), 0),
      seg_used(static_cast<std::size_t>(n), 0);
  std::vector<char> usable(static_cast<std::size_t>(n), 0);
  bool have_prev = false;
  int cur = 0;
  std::size_t log_rows = 0;
  // The friction model subtracted (with terms: at the log's temperature, NaN or none = T_ref;
  // the load term's tau_l = drive torque - r, docs/detector.md "Friction that changes").
  const FrictionTerms& terms = friction.terms;
  std::vector<JointFrictionParameters> params;
  for (const JointLaw& l : law) params.push_back(usable_terms(l.params));
  for (std::size_t k = 0; k < N; ++k) {
    const Eigen::Index kk = static_cast<Eigen::Index>(k);
    bool any = false;
    for (int j = 0; j < n; ++j) {
      const bool u = law[static_cast<std::size_t>(j)].known && excluded[k] == 0 && slow[k] != 0 &&
                     std::abs(log.dq(j, kk)) >= vmin[j];
      usable[static_cast<std::size_t>(j)] = u ? 1 : 0;
      any = any || u;
    }
    if (!any) {
      std::fill(active.begin(), active.end(), 0);
      have_prev = false;
      continue;
    }
    PayloadRegressor& R = reg[cur];
    const PayloadRegressor& P = reg[1 - cur];
    if (dynamic)
      compute_payload_regressor(model, ws, log.q.col(kk), log.dq.col(kk), R);
    else
      compute_payload_gravity_regressor(model, ws, log.q.col(kk), R);
    const double h = k > 0 ? log.t[k] - log.t[k - 1] : 0.0;
    const bool gap = k > 0 && std::isfinite(h_med) && h > opt.gap_factor * h_med;
    bool added = false;
    for (int j = 0; j < n; ++j) {
      const std::size_t js = static_cast<std::size_t>(j);
      if (usable[js] == 0) {
        active[js] = 0;
        continue;
      }
      const double dq = log.dq(j, kk);
      double tf = 0.0;
      if (terms.any()) {
        FrictionInput in;
        in.region = Region::kSlip;
        in.dq = dq;
        in.temperature = log.has_temperature ? log.temperature(j, kk) : kNaN;
        in.load_torque = log.tau(j, kk) - run.r(j, kk);
        tf = friction_torque(friction.model, terms, params[js], friction.joints[js].has_offset, in);
      } else {
        tf = friction_torque(friction.model, law[js].params, friction.joints[js].has_offset,
                             Region::kSlip, dq, 0.0);
      }
      const double s = sign_of(dq);
      if (active[js] != 0 && have_prev && !gap && s == sgn_prev[j]) {
        const FilterStep fs = filter_step(K[j], h, obs.discretization);
        filter.step(j, fs, P, R);
        fz[j] = fs.a * fz[j] + fs.b0 * tf_prev[j] + fs.b1 * tf;
        z[j] *= fs.a;
        const double y = run.r(j, kk) - z[j] - fz[j];
        const double w = res.joints[js].weight;
        row = filter.phi().row(j).head(m).transpose();
        aug << row, y;
        Gj[js].noalias() += aug * aug.transpose();
        row *= w;
        G.noalias() += row * row.transpose();
        ls.add(row, w * y);
        if (robust) rows.add(row.data(), w * y);
        res.joints[js].rows += 1;
        if (seg_used[js] == 0) {
          seg_used[js] = 1;
          res.joints[js].segments += 1;
        }
        const double a_med = std::exp(-K[j] * h_med);
        inflation_sum += (1.0 + a_med) / (1.0 - a_med);
        added = true;
        ++log_rows;
      } else {
        filter.restart(j);
        fz[j] = 0.0;
        z[j] = run.r(j, kk);
        active[js] = 1;
        seg_used[js] = 0;
      }
      tf_prev[j] = tf;
      sgn_prev[j] = s;
    }
    if (added) {
      const Eigen::Isometry3d tip = body_pose(model, ws, log.q.col(kk), n) * model.tip_offset();
      const Eigen::Vector3d gt = tip.linear().transpose() * g_base;
      gscatter += gt * gt.transpose();
      gsum += gt;
      ++gcount;
    }
    have_prev = true;
    cur = 1 - cur;
  }
  return log_rows;
}

}  // namespace

void accumulate_payload_log(const RobotModel& model, const Log& log, std::size_t li,
                            const FrictionFile& friction, const PayloadSetup& setup,
                            const PayloadFitOptions& opt, PayloadWorkspace& work, PayloadRows& rows,
                            PayloadFitResult& res) {
  const bool dynamic = setup.dynamic;
  const ObserverOptions& obs = setup.obs;
  const std::string name = log.path.empty() ? fmt::format("log {}", li + 1) : log.path;
  const std::size_t N = log.n_samples();
  const ObserverRun run = run_observer(model, log, obs);
  const double h_med = median_step(log);
  if (!log.gaps.empty()) {
    res.notes.push_back(fmt::format(
        "{}: {} time gap{} (longest {:.4g} s); slip segments break at steps > {:g} x the median",
        name, log.gaps.size(), log.gaps.size() == 1 ? "" : "s", log.dt_max, opt.gap_factor));
  }
  std::vector<char> excluded(N, 0);
  for (const TimeSegment& s : opt.exclude) {
    if (s.log != -1 && s.log != static_cast<int>(li)) continue;
    for (std::size_t k = 0; k < N; ++k)
      excluded[k] = excluded[k] != 0 || (log.t[k] >= s.t0 && log.t[k] <= s.t1) ? 1 : 0;
  }
  std::vector<char> slow(N, 1);
  std::size_t slow_count = 0;
  if (!dynamic) {
    const std::vector<double> acc = max_acceleration(log, opt.acceleration_window);
    for (std::size_t k = 0; k < N; ++k) {
      slow[k] =
          log.dq.col(static_cast<Eigen::Index>(k)).cwiseAbs().maxCoeff() <= opt.slow_velocity &&
                  acc[k] <= opt.slow_acceleration
              ? 1
              : 0;
      slow_count += slow[k] != 0 ? 1 : 0;
    }
  }

  if (friction.terms.temperature && !log.has_temperature) {
    res.notes.push_back(fmt::format(
        "{}: no temperature (temp<j> columns): the friction model's temperature term is taken "
        "at its reference temperature",
        name));
  }
  find_rest_poses(log, li, setup, opt, run, excluded, rows.rest_poses);
  const std::size_t log_rows =
      add_slip_rows(model, log, friction, setup, opt, run, h_med, excluded, slow, work, rows, res);
  if (!dynamic) {
    res.notes.push_back(
        fmt::format("{}: {} of {} samples slow enough for the static method (|dq| <= {:g} rad/s, "
                    "|ddq| <= {:g} rad/s²); {} rows",
                    name, slow_count, N, opt.slow_velocity, opt.slow_acceleration, log_rows));
  }
}

}  // namespace ident::payload_steps
