// fit_payload's rest-pose step (payload_fit_steps.hpp; the rule: payload_fit.hpp's header): the
// holding friction the estimate implies at every rest pose, and the rest-only estimate.

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "payload_fit_steps.hpp"

namespace ident::payload_steps {

void check_rest_poses(const RobotModel& model, const PayloadSetup& setup,
                      const PayloadFitOptions& opt, PayloadWorkspace& work,
                      std::vector<RestPose> poses, PayloadFitResult& res) {
  const int n = setup.n;
  const int m = setup.m;
  const std::vector<JointLaw>& law = setup.law;
  DynamicsWorkspace& ws = work.ws;
  Eigen::VectorXd th = Eigen::VectorXd::Constant(10, kNaN);
  th.head(m) = res.theta;
  // Rest poses: implied holding friction, and the rest-only estimate with its friction bound.
  RestPoseCheck& rc = res.rest;
  rc.poses = std::move(poses);
  {
    PayloadRegressor greg(n);
    const Eigen::Vector4d pi4 = th.head<4>();
    const std::size_t P = rc.poses.size();
    Eigen::MatrixXd A(static_cast<Eigen::Index>(P) * n, 4);
    Eigen::VectorXd b(A.rows()), band(A.rows());
    for (std::size_t p = 0; p < P; ++p) {
      RestPose& rp = rc.poses[p];
      compute_payload_gravity_regressor(model, ws, rp.q, greg);
      for (int j = 0; j < n; ++j) {
        const Eigen::Index r = static_cast<Eigen::Index>(p) * n + j;
        const double w = res.joints[static_cast<std::size_t>(j)].weight;
        A.row(r) = w * greg.Yg.row(j);
        b[r] = w * rp.u[j];
        const JointLaw& L = law[static_cast<std::size_t>(j)];
        band[r] = w * std::max(L.band_pos, L.band_neg);
        if (pi4.allFinite()) {
          rp.friction[j] = rp.u[j] - greg.Yg.row(j).dot(pi4);
          const double lim = rp.friction[j] >= 0.0 ? L.band_pos : L.band_neg;
          if (std::isfinite(lim) && lim > 0.0) {
            ++rc.checked;
            const double ratio = std::abs(rp.friction[j]) / lim;
            rc.max_ratio = std::max(rc.max_ratio, ratio);
            if (ratio <= 1.0) ++rc.within_band;
          }
        }
      }
    }
    if (P >= 2 && band.allFinite()) {
      Eigen::MatrixXd Gr = A.transpose() * A;
      const ScaledSpectrum sp = scaled_spectrum(Gr, std::vector<bool>(4, true), true);
      rc.rest_only_condition = sp.condition;
      if (sp.condition <= opt.max_condition) {
        const Eigen::MatrixXd pinv = Gr.ldlt().solve(A.transpose());  // 4 × rows
        rc.rest_only = pinv * b;
        rc.rest_only_bound = pinv.cwiseAbs() * band;
        rc.rest_only_available = true;
      }
    }
  }
  if (!rc.poses.empty() && rc.checked > 0 && rc.within_band < rc.checked) {
    res.notes.push_back(
        fmt::format("rest poses: the estimate implies holding friction beyond tau_s at {} of {} "
                    "joint-poses (max {:.2f} tau_s): "
                    "check the friction file and the payload",
                    rc.checked - rc.within_band, rc.checked, rc.max_ratio));
  }
}

}  // namespace ident::payload_steps
