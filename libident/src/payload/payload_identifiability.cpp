// fit_payload's identifiability step (payload_fit_steps.hpp; the rule: payload_fit.hpp's header):
// the regressor's spectrum in reference units, the null subspace beyond max_condition, why the
// torques do not see it, and the poses that would.

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "ident/payload/excitation_poses.hpp"
#include "payload_fit_steps.hpp"

namespace ident::payload_steps {
namespace {

/// Reference sizes of pi's entries: 1 kg, 1 kg at 0.1 m, 1 kg at 0.1 m squared. Scaling the
/// regressor's columns by them compares the torques that payloads of these sizes cause, so a
/// column that no torque depends on stays small (column-norm scaling would blow it up to unit
/// size and hide it; see docs/payload.md §4).
/// A parameter whose unit vector projects onto the unobserved subspace (reference units) by at
/// least this much is not identifiable: its value would depend on the arbitrary null component.
constexpr double kConfounded = 0.1;

const double kReference[10] = {1.0, 0.1, 0.1, 0.1, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01};

std::string pose_text(const Eigen::VectorXd& q) {
  std::string out = "[";
  for (Eigen::Index j = 0; j < q.size(); ++j) out += fmt::format("{}{:.2f}", j ? ", " : "", q[j]);
  return out + "]";
}

/// The eigen-directions of `sp` (all but the largest) whose singular value ratio is below
/// 1/max_condition, or 1/max_condition_inertia for a direction mostly in the inertia terms.
std::vector<Eigen::Index> null_directions(const ScaledSpectrum& sp, const PayloadFitOptions& opt) {
  const double lmax = sp.eigenvalues[sp.eigenvalues.size() - 1];
  std::vector<Eigen::Index> null_cols;
  for (Eigen::Index c = 0; c + 1 < sp.eigenvalues.size(); ++c) {
    double inertia_share = 0.0;
    for (std::size_t a = 0; a < sp.cols.size(); ++a) {
      if (sp.cols[a] >= 4)
        inertia_share += sp.eigenvectors(static_cast<Eigen::Index>(a), c) *
                         sp.eigenvectors(static_cast<Eigen::Index>(a), c);
    }
    const double limit = inertia_share > 0.5 ? opt.max_condition_inertia : opt.max_condition;
    if (!(std::sqrt(std::max(sp.eigenvalues[c], 0.0) / lmax) > 1.0 / limit)) null_cols.push_back(c);
  }
  return null_cols;
}

/// The null subspace spanned by `null_cols` of `sp`: its basis, description, the parameters to
/// fix and those it confounds, and the reason text (why the torques do not see it, what to add).
UnobservedDirections describe_unobserved(const RobotModel& model, const ScaledSpectrum& sp,
                                         const std::vector<Eigen::Index>& null_cols,
                                         const PayloadSetup& setup, const PayloadFitOptions& opt,
                                         const PayloadRows& rows, const PayloadFitResult& res,
                                         const PoseSelectionOptions& sugg) {
  const int n = setup.n;
  const int m = setup.m;
  const bool with_inertia = setup.with_inertia;
  const auto& sym = payload_parameter_symbols();
  const Eigen::Matrix3d& gscatter = rows.gscatter;
  const Eigen::Vector3d& gsum = rows.gsum;
  const std::size_t gcount = rows.gcount;
  const double lmax = sp.eigenvalues[sp.eigenvalues.size() - 1];
  const int k = static_cast<int>(null_cols.size());
  Eigen::MatrixXd Nb(static_cast<Eigen::Index>(sp.cols.size()),
                     k);  // scaled coordinates, selected columns
  Eigen::VectorXd null_ev(k);
  for (int c = 0; c < k; ++c) {
    Nb.col(c) = sp.eigenvectors.col(null_cols[static_cast<std::size_t>(c)]);
    null_ev[c] = sp.eigenvalues[null_cols[static_cast<std::size_t>(c)]];
  }
  UnobservedDirections ud;
  ud.basis = Eigen::MatrixXd::Zero(m, k);
  for (int c = 0; c < k; ++c) {
    for (std::size_t a = 0; a < sp.cols.size(); ++a)
      ud.basis(sp.cols[a], c) =
          Nb(static_cast<Eigen::Index>(a), c) * sp.scale[static_cast<Eigen::Index>(a)];
    ud.basis.col(c).normalize();
    ud.singular_ratio.push_back(std::sqrt(std::max(null_ev[c], 0.0) / lmax));
    Eigen::Index imax = 0;
    Nb.col(c).cwiseAbs().maxCoeff(&imax);
    const double sgn = Nb(imax, c) < 0.0 ? -1.0 : 1.0;
    std::string d;
    for (std::size_t a = 0; a < sp.cols.size(); ++a) {
      const double v = sgn * Nb(static_cast<Eigen::Index>(a), c);
      if (std::abs(v) < 0.05) continue;
      const char* name = sym[static_cast<std::size_t>(sp.cols[a])];
      d += d.empty() ? fmt::format("{:.2f} {}", v, name)
                     : fmt::format(" {} {:.2f} {}", v < 0 ? "-" : "+", std::abs(v), name);
    }
    ud.description.push_back(d);
  }
  // Leave out k parameters whose columns restore full rank (pivots of the null basis), so that
  // every combination the data do determine comes out right; report as unknown every parameter
  // the null subspace touches (a value that depends on the arbitrary choice).
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Nb.transpose());
  for (int c = 0; c < k; ++c)
    ud.fixed.push_back(sp.cols[static_cast<std::size_t>(qr.colsPermutation().indices()[c])]);
  for (std::size_t a = 0; a < sp.cols.size(); ++a) {
    const bool fixed = std::find(ud.fixed.begin(), ud.fixed.end(), sp.cols[a]) != ud.fixed.end();
    if (fixed || Nb.row(static_cast<Eigen::Index>(a)).norm() >= kConfounded)
      ud.confounded.push_back(sp.cols[a]);
  }
  std::sort(ud.confounded.begin(), ud.confounded.end());
  std::string dirs;
  std::string ratios;
  for (int c = 0; c < k; ++c) {
    dirs +=
        (c == 0 ? "" : (c + 1 == k ? " nor " : ", ")) + ud.description[static_cast<std::size_t>(c)];
    ratios +=
        fmt::format("{}{:.2g}", c == 0 ? "" : ", ", ud.singular_ratio[static_cast<std::size_t>(c)]);
  }
  std::string text = fmt::format(
      "not identifiable from these poses: the joint torques do not change along {} (in units of 1 "
      "kg, "
      "0.1 kg·m, 0.01 kg·m²: singular value ratio{} {}, limit 1/{:g}{})",
      dirs, k > 1 ? "s" : "", ratios, opt.max_condition,
      with_inertia ? fmt::format(", 1/{:g} for inertia", opt.max_condition_inertia)
                   : std::string());
  bool gravity_part = false;
  for (int i : ud.confounded) gravity_part = gravity_part || i < 4;
  // Did gravity keep one direction in the tip frame, and is the CoM component along it unseen?
  const Eigen::Vector3d ev =
      gcount > 0
          ? Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(gscatter / static_cast<double>(gcount))
                .eigenvalues()
          : Eigen::Vector3d::Zero();
  const bool one_orientation = gcount > 0 && ev[1] < 1e-3;
  int explained = 0;
  if (one_orientation && gsum.norm() > 0.0) {
    const Eigen::Vector3d gt = gsum.normalized();
    Eigen::VectorXd w = Eigen::VectorXd::Zero(
        static_cast<Eigen::Index>(sp.cols.size()));  // m c along gravity, scaled coordinates
    for (std::size_t a = 0; a < sp.cols.size(); ++a) {
      const int c = sp.cols[a];
      if (c >= 1 && c <= 3)
        w[static_cast<Eigen::Index>(a)] = gt[c - 1] / sp.scale[static_cast<Eigen::Index>(a)];
    }
    if (w.norm() > 0.0 && (Nb.transpose() * w).norm() / w.norm() > 0.95) {
      ud.gravity_axis = true;
      ud.gravity_tip = gt;
      explained = 1;
      text += fmt::format(
          "; gravity pointed along ({:.2f}, {:.2f}, {:.2f}) in the {} frame in every sample used "
          "(spread {:.1f} deg), so the "
          "centre of mass component along that axis changes no joint torque",
          gt.x(), gt.y(), gt.z(), model.tip_link(), std::sqrt(std::max(ev[1], 0.0)) * 180.0 / M_PI);
    }
  }
  if (gravity_part && k > explained) {
    std::string joints;
    for (int j = 0; j < n; ++j) {
      if (res.joints[static_cast<std::size_t>(j)].rows > 0)
        joints += fmt::format("{}{}", joints.empty() ? "" : ", ", j + 1);
    }
    text += fmt::format(
        "; {}the joints that moved with known friction ({}) do not feel {} at the {} seen",
        explained ? "and " : "", joints.empty() ? "none" : joints,
        k - explained > 1 ? "these" : "it",
        one_orientation ? "single flange orientation" : "flange orientations");
  }
  if (gravity_part) {
    Eigen::MatrixXd d4 = ud.basis.topRows(4);
    if (d4.norm() > 1e-12) ud.suggested_poses = poses_observing(model, d4, sugg, 3);
    std::string fix;
    for (const Eigen::VectorXd& q : ud.suggested_poses)
      fix += (fix.empty() ? "" : "; ") + pose_text(q);
    if (!fix.empty())
      text += fmt::format("; add slow moves through poses that observe {}, e.g. q = {} rad",
                          k > 1 ? "them" : "it", fix);
  }
  bool inertia_part = false;
  for (int i : ud.confounded) inertia_part = inertia_part || i >= 4;
  if (inertia_part) {
    text +=
        "; the flange did not rotate fast enough (or about enough axes) for the inertia to show in "
        "the torques: add a faster "
        "excitation that turns the wrist about all three axes, or fit without the inertia terms";
  }
  ud.reason = text;
  return ud;
}

}  // namespace

ScaledSpectrum scaled_spectrum(const Eigen::MatrixXd& G, const std::vector<bool>& select,
                               bool reference) {
  ScaledSpectrum s;
  for (int i = 0; i < static_cast<int>(select.size()); ++i) {
    if (select[static_cast<std::size_t>(i)]) s.cols.push_back(i);
  }
  const Eigen::Index k = static_cast<Eigen::Index>(s.cols.size());
  if (k == 0) return s;
  Eigen::MatrixXd S(k, k);
  s.scale.resize(k);
  for (Eigen::Index a = 0; a < k; ++a) {
    const int c = s.cols[static_cast<std::size_t>(a)];
    s.scale[a] = reference ? kReference[c] : 1.0 / std::sqrt(G(c, c));
  }
  for (Eigen::Index a = 0; a < k; ++a) {
    for (Eigen::Index b = 0; b < k; ++b) {
      S(a, b) = G(s.cols[static_cast<std::size_t>(a)], s.cols[static_cast<std::size_t>(b)]) *
                s.scale[a] * s.scale[b];
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S);
  s.eigenvalues = es.eigenvalues();
  s.eigenvectors = es.eigenvectors();
  const double lmax = s.eigenvalues[k - 1], lmin = std::max(0.0, s.eigenvalues[0]);
  s.condition = lmin > 0.0 ? std::sqrt(lmax / lmin) : kInf;
  return s;
}

void diagnose_identifiability(const RobotModel& model, const PayloadSetup& setup,
                              const PayloadFitOptions& opt, const PayloadRows& rows,
                              PayloadFitResult& res, std::vector<bool>& select,
                              std::vector<std::string>& reason) {
  const int n = setup.n;
  const int m = setup.m;
  const bool dynamic = setup.dynamic;
  const Eigen::MatrixXd& G = rows.G;
  const auto& sym = payload_parameter_symbols();
  const std::size_t need = opt.min_rows_per_parameter * static_cast<std::size_t>(m);
  if (res.rows < need) {
    for (int i = 0; i < m; ++i) {
      select[static_cast<std::size_t>(i)] = false;
      reason[static_cast<std::size_t>(i)] = fmt::format(
          "too little data: {} rows (joint-samples in slip with |dq| >= max(eps, {:g} rad/s){}), "
          "at least {} needed for {} parameters",
          res.rows, opt.min_speed, dynamic ? "" : " while the arm moved slowly", need, m);
    }
  }
  for (int i = 0; i < m; ++i) {
    if (select[static_cast<std::size_t>(i)] && !(G(i, i) > 0.0)) {
      select[static_cast<std::size_t>(i)] = false;
      reason[static_cast<std::size_t>(i)] =
          res.rows == 0 ? "no usable samples: no joint slipped with known friction" +
                              std::string(dynamic ? "" : " while the arm moved slowly")
                        : fmt::format("no sample depends on {}", sym[static_cast<std::size_t>(i)]);
    }
  }
  {
    const ScaledSpectrum full = scaled_spectrum(G, select, true);
    res.reference_condition = full.condition;
  }
  PoseSelectionOptions sugg = opt.suggestions;
  if (sugg.sigma.size() == 0) {
    sugg.sigma.resize(n);
    for (int j = 0; j < n; ++j)
      sugg.sigma[j] = 1.0 / res.joints[static_cast<std::size_t>(j)].weight;
  }
  for (;;) {
    const ScaledSpectrum sp = scaled_spectrum(G, select, true);
    if (sp.cols.size() <= 1 ||
        sp.condition <= std::min(opt.max_condition, opt.max_condition_inertia))
      break;
    // The whole null subspace at once: with a degenerate spectrum any single eigenvector is an
    // arbitrary mixture, and removing parameters one direction at a time can leave a second one
    // hidden behind a surviving parameter.
    // A direction is unobserved when its singular value ratio is below 1/max_condition, or below
    // 1/max_condition_inertia for a direction that lies mostly in the inertia terms (which are
    // inherently seen far less than the mass: a Fourier excitation gives ~150 in these units).
    const std::vector<Eigen::Index> null_cols = null_directions(sp, opt);
    if (null_cols.empty()) break;
    UnobservedDirections ud =
        describe_unobserved(model, sp, null_cols, setup, opt, rows, res, sugg);
    for (int i : ud.fixed) select[static_cast<std::size_t>(i)] = false;
    for (int i : ud.confounded) reason[static_cast<std::size_t>(i)] = ud.reason;
    res.unobserved.push_back(std::move(ud));
  }
}

}  // namespace ident::payload_steps
