#include "ident/sim/perturb.hpp"

#include <Eigen/Eigenvalues>
#include <random>

namespace ident::sim {

Eigen::VectorXd perturb_inertials(const RobotModel& model, std::uint64_t seed,
                                  const PerturbRanges& r) {
  const int n = model.dof();
  std::mt19937_64 rng(seed);
  // 53-bit uniforms from the raw engine: the same numbers on every platform (std::uniform_real
  // distribution is implementation-defined).
  auto u01 = [&] { return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0); };
  auto in = [&](double lo, double hi) { return lo + (hi - lo) * u01(); };
  Eigen::VectorXd pi(11 * n);
  for (int k = 0; k < n; ++k) {
    const BodyInfo& b = model.bodies()[static_cast<std::size_t>(k)];
    const double fm = in(r.mass_lo, r.mass_hi);
    const Eigen::Vector3d d(in(-r.com_offset, r.com_offset), in(-r.com_offset, r.com_offset),
                            in(-r.com_offset, r.com_offset));
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(b.inertia_com);
    const Eigen::Vector3d lambda = es.eigenvalues().cwiseMax(0.0);
    Eigen::Vector3d scaled = lambda;
    // Rejection keeps the factors' distribution inside the realizable set; a body whose URDF
    // moments are already at the triangle's edge (a rod) gets one common factor after 100 tries.
    bool ok = false;
    for (int attempt = 0; attempt < 100 && !ok; ++attempt) {
      for (int a = 0; a < 3; ++a) scaled[a] = lambda[a] * in(r.inertia_lo, r.inertia_hi);
      ok = scaled[0] <= scaled[1] + scaled[2] && scaled[1] <= scaled[0] + scaled[2] &&
           scaled[2] <= scaled[0] + scaled[1];
    }
    if (!ok) scaled = lambda * in(r.inertia_lo, r.inertia_hi);
    const Eigen::Matrix3d ic =
        es.eigenvectors() * scaled.asDiagonal() * es.eigenvectors().transpose();
    const double m = b.mass * fm;
    const Eigen::Vector3d c = b.com + d;
    pi.segment<10>(10 * k) = body_inertial_parameters(m, c, 0.5 * (ic + ic.transpose()));
    pi[10 * n + k] =
        model.drives()[static_cast<std::size_t>(k)].armature * in(r.armature_lo, r.armature_hi);
  }
  return pi;
}

}  // namespace ident::sim
