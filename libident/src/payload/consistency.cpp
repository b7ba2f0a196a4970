// Physical consistency of a payload estimate (header: the rules).

#include "ident/payload/consistency.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <fmt/format.h>

namespace ident {

PhysicalCheck check_payload_consistency(double mass, const Eigen::Vector3d& com,
                                        const Eigen::Matrix3d* inertia_com, double max_com_radius,
                                        double tolerance) {
  PhysicalCheck out;
  auto violate = [&](std::string text) {
    out.consistent = false;
    out.violations.push_back(std::move(text));
  };
  if (std::isfinite(mass)) {
    out.checked.emplace_back("mass");
    if (!(mass > 0.0))
      violate(fmt::format(
          "mass {:.4g} kg is not positive (no payload, or the fit absorbed a model error)", mass));
  }
  if (com.allFinite()) {
    out.checked.emplace_back("com");
    const double r = com.norm();
    if (r > max_com_radius) {
      violate(
          fmt::format("centre of mass {:.4g} m from the tip frame's origin, beyond the plausible "
                      "radius {:.4g} m",
                      r, max_com_radius));
    }
  }
  if (inertia_com != nullptr && inertia_com->allFinite()) {
    out.checked.emplace_back("inertia");
    const Eigen::Matrix3d& I = *inertia_com;
    if ((I - I.transpose()).cwiseAbs().maxCoeff() > tolerance)
      violate("inertia tensor is not symmetric");
    const Eigen::Matrix3d S = 0.5 * (I + I.transpose());
    const Eigen::Vector3d p =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S, Eigen::EigenvaluesOnly)
            .eigenvalues();  // ascending
    if (p[0] <= tolerance) {
      violate(
          fmt::format("inertia about the centre of mass is not positive definite (principal "
                      "moments {:.4g}, {:.4g}, {:.4g} kg·m²)",
                      p[0], p[1], p[2]));
    }
    // With p ascending, p0 + p1 >= p2 is the only triangle inequality that can fail.
    if (p[0] + p[1] < p[2] - tolerance) {
      violate(
          fmt::format("principal moments {:.4g} + {:.4g} < {:.4g} kg·m² violate the triangle "
                      "inequality (no mass distribution "
                      "has them)",
                      p[0], p[1], p[2]));
    }
  }
  return out;
}

}  // namespace ident
