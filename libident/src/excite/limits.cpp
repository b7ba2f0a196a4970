// Limits of an excitation trajectory (limits.hpp).

#include "ident/excite/limits.hpp"

#include <fmt/format.h>

#include <cmath>

#include "ident/core/error.hpp"
#include "ident/model/dynamics.hpp"

namespace ident::excite {

namespace {
constexpr double kPi = 3.141592653589793;
Eigen::VectorXd per_joint(const std::vector<double>& v, int n, const char* flag) {
  if (v.size() == 1) return Eigen::VectorXd::Constant(n, v[0]);
  if (static_cast<int>(v.size()) != n)
    throw InputError(fmt::format("{}: expected 1 or {} values, got {}", flag, n, v.size()));
  return Eigen::Map<const Eigen::VectorXd>(v.data(), n);
}
}  // namespace

Limits make_limits(const RobotModel& model, const LimitOptions& o) {
  const int n = model.dof();
  const std::string& urdf = model.urdf_path();
  const std::string& robot = model.robot_yaml_path();
  Limits L;
  L.start.resize(n);
  L.lower.resize(n);
  L.upper.resize(n);
  L.velocity.resize(n);
  L.torque.resize(n);
  if (!(o.margin >= 0.0)) throw InputError(fmt::format("--margin: must be >= 0, got {}", o.margin));
  if (!o.start.empty() && static_cast<int>(o.start.size()) != n)
    throw InputError(fmt::format("--start: expected {} values, got {}", n, o.start.size()));
  const Eigen::VectorXd vflag =
      o.velocity.empty() ? Eigen::VectorXd() : per_joint(o.velocity, n, "--velocity-limit");
  L.acceleration = per_joint(o.acceleration, n, "--acceleration-limit");
  for (int j = 0; j < n; ++j) {
    const BodyInfo& b = model.bodies()[static_cast<std::size_t>(j)];
    const double lo = b.lower.value_or(-kPi), hi = b.upper.value_or(kPi);
    if (hi - lo <= 2.0 * o.margin)
      throw InputError(fmt::format(
          "{}: joint '{}': position range [{:g}, {:g}] rad is not wider than twice the margin "
          "{:g} rad",
          urdf, b.joint, lo, hi, o.margin));
    L.lower[j] = lo + o.margin;
    L.upper[j] = hi - o.margin;
    L.start[j] = o.start.empty() ? 0.5 * (lo + hi) : o.start[static_cast<std::size_t>(j)];
    if (L.start[j] < L.lower[j] || L.start[j] > L.upper[j])
      throw InputError(fmt::format(
          "--start: joint '{}': {:g} rad is outside its position limits minus the margin "
          "[{:g}, {:g}] rad",
          b.joint, L.start[j], L.lower[j], L.upper[j]));
    if (vflag.size())
      L.velocity[j] = vflag[j];
    else if (b.velocity_limit && *b.velocity_limit > 0.0)
      L.velocity[j] = *b.velocity_limit;
    else
      throw InputError(
          fmt::format("{}: joint '{}': no velocity limit (give --velocity-limit)", urdf, b.joint));
    if (!(L.velocity[j] > 0.0))
      throw InputError(fmt::format("--velocity-limit: joint '{}': must be > 0, got {:g}", b.joint,
                                   L.velocity[j]));
    if (!(L.acceleration[j] > 0.0))
      throw InputError(fmt::format("--acceleration-limit: joint '{}': must be > 0, got {:g}",
                                   b.joint, L.acceleration[j]));
    const auto& tl = model.drives()[static_cast<std::size_t>(j)].torque_limit;
    if (tl)
      L.torque[j] = *tl;
    else if (b.effort_limit && *b.effort_limit > 0.0)
      L.torque[j] = *b.effort_limit;
    else
      L.torque[j] = std::numeric_limits<double>::infinity();
  }
  DynamicsWorkspace ws(model);
  compute_gravity(model, ws, L.start);
  for (int j = 0; j < n; ++j) {
    if (std::abs(ws.g[j]) >= L.torque[j]) {
      const auto& tl = model.drives()[static_cast<std::size_t>(j)].torque_limit;
      throw InputError(fmt::format(
          "{}: joint '{}': {} {:g} N·m is below the gravity torque {:.4g} N·m at the start pose",
          tl ? robot : urdf, model.bodies()[static_cast<std::size_t>(j)].joint,
          tl ? "torque_limit" : "effort", L.torque[j], std::abs(ws.g[j])));
    }
  }
  return L;
}

Eigen::MatrixXd predicted_torque(const RobotModel& model, const TrajectorySamples& s) {
  DynamicsWorkspace ws(model);
  Eigen::MatrixXd tau(model.dof(), s.size());
  for (Eigen::Index k = 0; k < s.size(); ++k) {
    compute_mass_matrix(model, ws, s.q.col(k));
    compute_gravity(model, ws, s.q.col(k));
    compute_coriolis(model, ws, s.q.col(k), s.dq.col(k));
    tau.col(k) = ws.M * s.ddq.col(k) + ws.c + ws.g;
  }
  return tau;
}

LimitUse check_limits(const RobotModel& model, const Limits& L, const TrajectorySamples& s) {
  const int n = model.dof();
  LimitUse u{Eigen::VectorXd::Constant(n, -1e300), Eigen::VectorXd::Zero(n),
             Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)};
  const Eigen::MatrixXd tau = predicted_torque(model, s);
  for (Eigen::Index k = 0; k < s.size(); ++k) {
    for (int j = 0; j < n; ++j) {
      u.position_excess[j] =
          std::max({u.position_excess[j], s.q(j, k) - L.upper[j], L.lower[j] - s.q(j, k)});
      u.velocity[j] = std::max(u.velocity[j], std::abs(s.dq(j, k)) / L.velocity[j]);
      u.acceleration[j] = std::max(u.acceleration[j], std::abs(s.ddq(j, k)) / L.acceleration[j]);
      u.torque[j] = std::max(u.torque[j], std::abs(tau(j, k)) / L.torque[j]);
    }
  }
  return u;
}

bool LimitUse::ok() const { return first_violation().empty(); }

std::string LimitUse::first_violation() const {
  for (Eigen::Index j = 0; j < velocity.size(); ++j) {
    if (position_excess[j] > 1e-9)
      return fmt::format("joint {} position {:.3g} rad beyond its limit", j + 1,
                         position_excess[j]);
    if (velocity[j] > 1.0 + 1e-9)
      return fmt::format("joint {} velocity {:.4g} of the limit", j + 1, velocity[j]);
    if (acceleration[j] > 1.0 + 1e-9)
      return fmt::format("joint {} acceleration {:.4g} of the limit", j + 1, acceleration[j]);
    if (torque[j] > 1.0 + 1e-9)
      return fmt::format("joint {} torque {:.4g} of the limit", j + 1, torque[j]);
  }
  return "";
}

}  // namespace ident::excite
