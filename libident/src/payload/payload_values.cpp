// fit_payload's result steps (payload_fit_steps.hpp): residuals, the payload's values with their
// standard errors, and which payload.yaml values are unknown.

#include <cmath>
#include <fmt/format.h>

#include "payload_fit_steps.hpp"

namespace ident::payload_steps {
namespace {

constexpr const char* kAxis[3] = {"x", "y", "z"};
constexpr const char* kInertia[6] = {"xx", "yy", "zz", "xy", "xz", "yz"};

/// Inertia about the com [xx, yy, zz, xy, xz, yz] from pi (about the tip origin), entry by entry
/// so that an unknown entry of pi makes only the entries that depend on it unknown.
Eigen::Matrix<double, 6, 1> inertia_about_com(const Eigen::VectorXd& th) {
  const double m = th[0];
  const double cx = th[1] / m, cy = th[2] / m, cz = th[3] / m;
  Eigen::Matrix<double, 6, 1> ic;
  ic << th[4] - m * (cy * cy + cz * cz), th[5] - m * (cx * cx + cz * cz),
      th[6] - m * (cx * cx + cy * cy), th[7] + m * cx * cy, th[8] + m * cx * cz,
      th[9] + m * cy * cz;
  return ic;
}

/// First-order standard errors of com and inertia about the com (res.standard_error) from theta's
/// covariance; th = theta padded to 10 entries with NaN.
void value_stderr(const PayloadSetup& setup, const Eigen::VectorXd& th, PayloadFitResult& res) {
  const int m = setup.m;
  const bool with_inertia = setup.with_inertia;
  // d(value)/d(theta) by central differences, over the finite (fitted) entries only.
  const int nv = with_inertia ? 9 : 3;
  auto values = [&](const Eigen::VectorXd& t) {
    Eigen::VectorXd v(nv);
    v.head<3>() = t.segment<3>(1) / t[0];
    if (with_inertia) v.tail<6>() = inertia_about_com(t);
    return v;
  };
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(nv, m);
  Eigen::MatrixXd C = res.covariance;
  const Eigen::VectorXd t0 = th.head(m);
  for (int i = 0; i < m; ++i) {
    if (!std::isfinite(t0[i])) {
      C.row(i).setZero();
      C.col(i).setZero();
      continue;
    }
    const double step = 1e-6 * std::max(std::abs(t0[i]), 1e-3);
    Eigen::VectorXd tp = t0, tm = t0;
    tp[i] += step;
    tm[i] -= step;
    J.col(i) = (values(tp) - values(tm)) / (2.0 * step);
  }
  J = J.unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; });
  C = C.unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; });
  const Eigen::VectorXd var = (J * C * J.transpose()).diagonal();
  const Eigen::VectorXd val = values(t0);
  for (int i = 0; i < nv; ++i) {
    const double s = std::isfinite(val[i]) ? std::sqrt(std::max(var[i], 0.0)) : kNaN;
    if (i < 3)
      res.standard_error.com[i] = s;
    else
      res.standard_error.inertia[i - 3] = s;
  }
}

}  // namespace

void residual_rms(const PayloadSetup& setup, const PayloadRows& rows, PayloadFitResult& res) {
  const int n = setup.n;
  const int m = setup.m;
  const std::vector<Eigen::MatrixXd>& Gj = rows.Gj;
  // Unweighted residual RMS, total and per joint (theta with unknown entries at 0, as fitted).
  const Eigen::VectorXd th0 =
      res.theta.unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; });
  Eigen::VectorXd ext(m + 1);
  ext << th0, -1.0;
  double rss_all = 0.0;
  for (int j = 0; j < n; ++j) {
    JointRows& jr = res.joints[static_cast<std::size_t>(j)];
    const double rss = std::max(0.0, ext.dot(Gj[static_cast<std::size_t>(j)] * ext));
    rss_all += rss;
    jr.rms = jr.rows > 0 ? std::sqrt(rss / static_cast<double>(jr.rows)) : kNaN;
  }
  res.rms = res.rows > 0 ? std::sqrt(rss_all / static_cast<double>(res.rows)) : kNaN;
}

void payload_values(const PayloadSetup& setup, PayloadFitResult& res) {
  const int m = setup.m;
  const bool with_inertia = setup.with_inertia;
  // Mass, centre of mass, inertia about the centre of mass, with first-order standard errors.
  Eigen::VectorXd th = Eigen::VectorXd::Constant(10, kNaN);
  th.head(m) = res.theta;
  res.value.mass = th[0];
  res.value.com = th.segment<3>(1) / th[0];
  res.value.inertia =
      with_inertia ? inertia_about_com(th) : Eigen::Matrix<double, 6, 1>::Constant(kNaN);
  res.standard_error.mass = res.theta_stderr[0];
  res.standard_error.com.setConstant(kNaN);
  res.standard_error.inertia.setConstant(kNaN);
  value_stderr(setup, th, res);
}

void unknown_values(const PayloadSetup& setup, const std::vector<std::string>& reason,
                    PayloadFitResult& res) {
  const int m = setup.m;
  const bool with_inertia = setup.with_inertia;
  // Which payload.yaml values are unknown, and why.
  auto param_reason = [&](int i) -> std::string {
    return i < m ? reason[static_cast<std::size_t>(i)] : std::string();
  };
  if (!param_reason(0).empty()) res.not_identifiable["mass"] = param_reason(0);
  for (int a = 0; a < 3; ++a) {
    if (std::isfinite(res.value.com[a])) continue;
    res.not_identifiable[std::string("com.") + kAxis[a]] =
        !param_reason(1 + a).empty() ? param_reason(1 + a)
                                     : std::string("needs the mass, which is not identifiable");
  }
  if (with_inertia) {
    for (int a = 0; a < 6; ++a) {
      if (std::isfinite(res.value.inertia[a])) continue;
      std::string r = param_reason(4 + a);
      if (r.empty())
        r = "about the centre of mass it needs the mass and centre of mass, which are not all "
            "identifiable";
      res.not_identifiable[std::string("inertia.") + kInertia[a]] = r;
    }
  }
  res.identifiable = res.not_identifiable.empty();
}

}  // namespace ident::payload_steps
