// D-optimal poses for the payload's gravity parameters (header: the method).

#include "ident/payload/excitation_poses.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "ident/core/error.hpp"
#include "ident/model/payload_regressor.hpp"

namespace ident {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double uniform(std::mt19937_64& rng, double lo, double hi) {
  // 53 random bits -> [0, 1): the same numbers with every standard library.
  const double u = static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
  return lo + (hi - lo) * u;
}

Eigen::VectorXd sigma_of(const RobotModel& model, const Eigen::VectorXd& sigma) {
  if (sigma.size() == 0) return default_torque_sigma(model);
  if (sigma.size() != model.dof())
    throw_size_mismatch("PoseSelectionOptions::sigma", static_cast<std::size_t>(model.dof()),
                        static_cast<std::size_t>(sigma.size()));
  return sigma;
}

std::vector<Eigen::VectorXd> candidates_of(const RobotModel& model, const PoseSelectionOptions& o) {
  const int n = model.dof();
  std::mt19937_64 rng(o.seed);
  Eigen::VectorXd mid(n), half(n);
  for (int j = 0; j < n; ++j) {
    const BodyInfo& b = model.bodies()[static_cast<std::size_t>(j)];
    mid[j] = b.lower && b.upper ? 0.5 * (*b.lower + *b.upper) : 0.0;
    half[j] = std::min(M_PI, b.lower && b.upper ? 0.5 * (*b.upper - *b.lower) : M_PI) * o.range;
  }
  std::vector<Eigen::VectorXd> out(static_cast<std::size_t>(o.candidates), Eigen::VectorXd(n));
  for (auto& q : out) {
    for (int j = 0; j < n; ++j) q[j] = uniform(rng, mid[j] - half[j], mid[j] + half[j]);
  }
  return out;
}

/// W Yg(q), n×4.
Eigen::MatrixXd weighted_regressor(const RobotModel& model, DynamicsWorkspace& ws,
                                   PayloadRegressor& reg, const Eigen::VectorXd& q,
                                   const Eigen::VectorXd& sigma) {
  compute_payload_gravity_regressor(model, ws, q, reg);
  return sigma.cwiseInverse().asDiagonal() * reg.Yg;
}

/// Condition of the column-scaled stack whose Gram matrix is G (4×4).
double scaled_condition(const Eigen::Matrix4d& G) {
  Eigen::Vector4d d;
  for (int i = 0; i < 4; ++i) {
    if (!(G(i, i) > 0.0)) return kInf;
    d[i] = 1.0 / std::sqrt(G(i, i));
  }
  const Eigen::Matrix4d S = d.asDiagonal() * G * d.asDiagonal();
  const Eigen::Vector4d ev =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(S, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(ev[0] > ev[3] * 1e-14)) return kInf;  // condition beyond 1e7: rank-deficient to rounding
  return std::sqrt(ev[3] / ev[0]);
}

}  // namespace

Eigen::VectorXd default_torque_sigma(const RobotModel& model) {
  Eigen::VectorXd s(model.dof());
  for (int j = 0; j < model.dof(); ++j) {
    const auto& lim = model.drives()[static_cast<std::size_t>(j)].torque_limit;
    s[j] = lim && *lim > 0.0 ? 0.01 * *lim : 1.0;
  }
  return s;
}

double payload_pose_condition(const RobotModel& model, const std::vector<Eigen::VectorXd>& poses,
                              const Eigen::VectorXd& sigma_in) {
  const Eigen::VectorXd sigma = sigma_of(model, sigma_in);
  DynamicsWorkspace ws(model);
  PayloadRegressor reg(model.dof());
  Eigen::Matrix4d G = Eigen::Matrix4d::Zero();
  for (const Eigen::VectorXd& q : poses) {
    const Eigen::MatrixXd A = weighted_regressor(model, ws, reg, q, sigma);
    G += A.transpose() * A;
  }
  return scaled_condition(G);
}

PoseSelection select_payload_poses(const RobotModel& model, const PoseSelectionOptions& o) {
  if (o.poses < 1) throw std::invalid_argument("select_payload_poses: poses must be >= 1");
  if (o.candidates < o.poses)
    throw std::invalid_argument("select_payload_poses: candidates must be >= poses");
  if (!(o.range > 0.0 && o.range <= 1.0))
    throw std::invalid_argument("select_payload_poses: range must be in (0, 1]");
  const Eigen::VectorXd sigma = sigma_of(model, o.sigma);
  const std::vector<Eigen::VectorXd> cand = candidates_of(model, o);
  DynamicsWorkspace ws(model);
  PayloadRegressor reg(model.dof());
  std::vector<Eigen::Matrix4d> info(cand.size());
  double mean_trace = 0.0;
  for (std::size_t i = 0; i < cand.size(); ++i) {
    const Eigen::MatrixXd A = weighted_regressor(model, ws, reg, cand[i], sigma);
    info[i] = A.transpose() * A;
    mean_trace += info[i].trace() / static_cast<double>(cand.size());
  }
  Eigen::Matrix4d G = Eigen::Matrix4d::Zero();
  for (const Eigen::VectorXd& q : o.prior) {
    const Eigen::MatrixXd A = weighted_regressor(model, ws, reg, q, sigma);
    G += A.transpose() * A;
  }
  const Eigen::Matrix4d delta = Eigen::Matrix4d::Identity() * (1e-9 * mean_trace / 4.0);
  PoseSelection out;
  std::vector<char> used(cand.size(), 0);
  for (int k = 0; k < o.poses; ++k) {
    double best = -kInf;
    std::size_t best_i = 0;
    for (std::size_t i = 0; i < cand.size(); ++i) {
      if (used[i] != 0) continue;
      const Eigen::LLT<Eigen::Matrix4d> llt(G + info[i] + delta);
      double logdet = 0.0;
      for (int r = 0; r < 4; ++r) logdet += 2.0 * std::log(llt.matrixL()(r, r));
      if (logdet > best) {
        best = logdet;
        best_i = i;
      }
    }
    used[best_i] = 1;
    G += info[best_i];
    out.poses.push_back(cand[best_i]);
    out.condition.push_back(scaled_condition(G));
  }
  out.final_condition = out.condition.back();
  // For comparison: random sets of the same size from the same candidates (fixed seed).
  std::mt19937_64 rng(o.seed ^ 0x9e3779b97f4a7c15ULL);
  std::vector<double> conds;
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Matrix4d Gr = Eigen::Matrix4d::Zero();
    for (const Eigen::VectorXd& q : o.prior) {
      const Eigen::MatrixXd A = weighted_regressor(model, ws, reg, q, sigma);
      Gr += A.transpose() * A;
    }
    for (int k = 0; k < o.poses; ++k) Gr += info[static_cast<std::size_t>(rng() % cand.size())];
    conds.push_back(scaled_condition(Gr));
  }
  std::nth_element(conds.begin(), conds.begin() + 25, conds.end());
  out.random_condition = conds[25];
  return out;
}

std::vector<Eigen::VectorXd> poses_observing(const RobotModel& model,
                                             const Eigen::MatrixXd& direction,
                                             const PoseSelectionOptions& o, int count) {
  if (direction.rows() != 4)
    throw_size_mismatch("poses_observing: direction rows", 4,
                        static_cast<std::size_t>(direction.rows()));
  const Eigen::VectorXd sigma = sigma_of(model, o.sigma);
  const std::vector<Eigen::VectorXd> cand = candidates_of(model, o);
  DynamicsWorkspace ws(model);
  PayloadRegressor reg(model.dof());
  const double dn = direction.norm();
  std::vector<std::pair<double, std::size_t>> scored;
  for (std::size_t i = 0; i < cand.size(); ++i) {
    const Eigen::MatrixXd A = weighted_regressor(model, ws, reg, cand[i], sigma);
    const double f = A.norm();
    scored.emplace_back(f > 0.0 && dn > 0.0 ? (A * direction).norm() / (f * dn) : 0.0, i);
  }
  std::stable_sort(scored.begin(), scored.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<Eigen::VectorXd> out;
  for (const auto& [score, i] : scored) {
    if (static_cast<int>(out.size()) >= count) break;
    bool distinct = true;
    for (const Eigen::VectorXd& q : out)
      distinct = distinct && (q - cand[i]).cwiseAbs().maxCoeff() >= 0.5;
    if (distinct) out.push_back(cand[i]);
  }
  return out;
}

}  // namespace ident
