// fit_friction's per-joint step (friction_fit_steps.hpp): which columns the data support, the LS
// (and robust) solve, auto-exclude, static friction, and the joint's friction.yaml entry.

#include <cmath>
#include <fmt/format.h>

#include "friction_fit_steps.hpp"

namespace ident::friction_steps {

/// Leaves out the columns joint j's rows cannot identify (header of friction_fit.hpp: never
/// moved, one direction only, a side without motion, a column no row supports; with the
/// temperature term, a joint whose fit samples span less than opt.min_temperature_spread).
void drop_unsupported(const FrictionFitOptions& opt, const JointAccumulator& a, double eps,
                      ColumnSelection& cols) {
  const int m = static_cast<int>(cols.select.size());
  const bool asym = opt.model == FrictionModelType::kAsymmetric;
  const ColumnLayout lay(opt.model, opt.terms, opt.offset);
  auto drop = [&](int col, const std::string& why) { cols.drop(col, why); };
  const std::size_t slip = a.slip_pos + a.slip_neg;
  const std::size_t need = opt.min_support;
  if (slip < need) {
    const std::string why =
        fmt::format("joint never moved ({} with |dq| >= {:.3g} rad/s; {} needed)",
                    count_text(slip, "sample"), eps, need);
    for (int c = 0; c < lay.block * lay.sides; ++c) drop(c, why);
  } else if (!asym && (a.slip_pos < need || a.slip_neg < need)) {
    const std::string why = fmt::format(
        "motion in one direction only ({} with dq > 0, {} with dq < 0): a symmetric "
        "model cannot be identified from it; use model asymmetric for the side that moved",
        a.slip_pos, a.slip_neg);
    for (int k : {0, 2, 3, 4})
      for (int c : lay.family(0, k)) drop(c, why);
  } else if (asym) {
    for (int side = 0; side < 2; ++side) {
      const std::size_t got = side == 0 ? a.slip_pos : a.slip_neg;
      if (got >= need) continue;
      for (int c : lay.side_columns(side))
        drop(c, fmt::format("no motion with dq {} 0 ({}; {} needed)", side == 0 ? ">" : "<",
                            count_text(got, "sample"), need));
    }
  }
  if (opt.terms.temperature) {
    const double spread = a.t_max - a.t_min;
    if (!(spread >= opt.min_temperature_spread)) {
      const std::string why =
          std::isnan(spread)
              ? std::string("no temperature in the fit samples (temp<j> cells all NaN)")
              : fmt::format("the fit samples span {:.2g} °C ({:.1f} to {:.1f}; {} °C needed)",
                            spread, a.t_min, a.t_max, opt.min_temperature_spread);
      for (int side = 0; side < lay.sides; ++side)
        for (int k = 0; k < 5; ++k) drop(lay.temperature(side, k), why);
    }
  }
  for (int c = 0; c < m; ++c) {
    if (cols.select[static_cast<std::size_t>(c)] && a.support[static_cast<std::size_t>(c)] == 0) {
      const bool is_static = c < lay.block * lay.sides && c % lay.block == 1;
      drop(c, is_static ? "no breakaway samples" : "no samples support this column");
    }
  }
}

namespace {

/// LS over the selected columns (rank-deficient ones dropped with a reason), then the robust fit
/// from it over the kept rows when the method asks for one; the final theta, stderr, rms, r2 in d.
void solve_joint(const StreamingLeastSquares& ls, const RegressionRows& rows,
                 const FrictionFitOptions& opt, ColumnSelection& cols, JointFitDetail& d) {
  const int m = static_cast<int>(cols.select.size());
  d.ls = ls.solve(cols.select, opt.rank_tolerance);
  for (int c = 0; c < m; ++c) {
    if (d.ls.dropped[static_cast<std::size_t>(c)]) {
      cols.drop(c,
                "linearly dependent on the other columns on this data (rank-deficient regressor)");
    }
  }
  d.theta = d.ls.theta;
  d.standard_error = d.ls.standard_error;
  d.rms = d.ls.rms;
  d.r2 = d.ls.r2;
  bool any = false;
  for (bool s : cols.select) any = any || s;
  if (opt.method != FitMethod::kLeastSquares && any) {
    RobustOptions ro = opt.robust;
    ro.loss = opt.method == FitMethod::kHuber ? RobustLoss::kHuber : RobustLoss::kCauchy;
    d.robust =
        fit_robust(rows, cols.select,
                   d.ls.theta.unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; }), ro);
    d.robust_used = true;
    d.theta = d.robust.theta;
    d.standard_error = d.robust.standard_error;
    d.rms = d.robust.rms;
    d.r2 = d.robust.r2;
  }
}

/// Joint j's friction.yaml entry from its fit.
JointFriction joint_friction(const RobotModel& model, int j, const FrictionFitOptions& opt,
                             const JointFitDetail& d, const ColumnSelection& cols,
                             std::size_t used_events) {
  JointFriction jf;
  jf.name = model.drives()[static_cast<std::size_t>(j)].name;
  if (opt.terms.any()) {
    jf.params = friction_parameters(opt.model, opt.terms, d.theta, opt.offset, d.shape);
    JointFrictionParameters se_shape = d.shape;
    for (FrictionSide* s : {&se_shape.positive, &se_shape.negative}) {
      s->stribeck_velocity = d.stribeck_velocity_se;
      s->stribeck_exponent = kNaN;  // fixed, not fitted
    }
    se_shape.reference_temperature = kNaN;
    jf.standard_error =
        friction_parameters(opt.model, opt.terms, d.standard_error, opt.offset, se_shape);
  } else {
    jf.params = friction_parameters(opt.model, d.theta, opt.offset);
    jf.standard_error = friction_parameters(opt.model, d.standard_error, opt.offset);
  }
  jf.has_offset = opt.offset;
  jf.not_identifiable = cols.reasons;
  jf.fit.method = opt.method;
  jf.fit.samples = d.ls.rows;
  jf.fit.rms = d.rms;
  jf.fit.r2 = d.r2;
  jf.fit.condition = d.ls.condition;
  jf.fit.rank = d.ls.rank;
  jf.fit.identifiable = cols.reasons.empty();
  jf.fit.breakaway_events = used_events;
  return jf;
}

}  // namespace

void fit_joint(const RobotModel& model, int j, std::size_t n_logs, const FrictionFitOptions& opt,
               double K, double eps, JointAccumulator& a, FrictionFitResult& result) {
  const int m = friction_parameter_count(opt.model, opt.terms, opt.offset);
  JointFitDetail d;
  d.shape = a.shape;
  d.stribeck_velocity_se = a.stribeck_velocity_se;
  d.stribeck_profile = a.stribeck_profile;
  d.temperature_min = a.t_min;
  d.temperature_max = a.t_max;
  d.slip_positive = a.slip_pos;
  d.slip_negative = a.slip_neg;
  d.stick = a.stick;
  d.breakaway = a.breakaway;
  d.events = a.events;
  ColumnSelection cols;
  cols.names = friction_parameter_names(opt.model, opt.terms, opt.offset);
  for (const auto& [name, why] : a.shape_reasons) cols.reasons[name] = why;
  cols.select.assign(static_cast<std::size_t>(m), true);
  drop_unsupported(opt, a, eps, cols);
  auto solve = [&](const StreamingLeastSquares& ls) { solve_joint(ls, a.rows, opt, cols, d); };
  solve(a.ls);
  if (opt.auto_exclude && a.rows.rows() > 0)
    auto_exclude(j, n_logs, K, opt, a, d, solve, result.notes);
  if (d.robust_used && !d.robust.converged) {
    result.notes.push_back(
        fmt::format("joint {}: robust fit did not converge: {}", j + 1, d.robust.message));
  }
  const std::size_t used_events = static_friction(j, opt, a, d, cols, result.notes);
  for (int c = 0; c < m; ++c) {
    if (cols.reasons.count(cols.names[static_cast<std::size_t>(c)]) != 0) {
      d.theta[c] = kNaN;
      d.standard_error[c] = kNaN;
    }
  }
  result.file.joints.push_back(joint_friction(model, j, opt, d, cols, used_events));
  result.joints.push_back(std::move(d));
}

}  // namespace ident::friction_steps
