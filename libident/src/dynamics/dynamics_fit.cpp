// fit_dynamics: base parameters -> rows (zero-phase q'', block means, slip rows) -> per-joint
// Gram matrices -> weighted LS with held directions -> consistent fit (Ceres) -> nominal friction.
// The steps are listed in ident/dynamics/dynamics_fit.hpp; each is a function below.

#include "ident/dynamics/dynamics_fit.hpp"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <array>
#include <limits>
#include <memory>

#include "ident/core/error.hpp"
#include "ident/dynamics/pseudo_inertia.hpp"
#include "ident/dynamics/regressor.hpp"
#include "ident/observe/regions.hpp"

namespace ident {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

/// Which columns the rows carry: the base columns of Y, the friction columns that are non-zero
/// on slip samples (static friction is a rest quantity: not in these rows).
struct RowLayout {
  int n = 0;
  int r = 0;
  std::vector<int> base_columns;  // into pi
  FrictionModelType type = FrictionModelType::kOdd;
  bool offset = false;
  int full = 0;                       // friction_parameter_count
  std::vector<int> friction_columns;  // into the full friction theta
  /// Drive-gain calibration only: 10 payload columns Y_n T (T: payload parameters in the tip
  /// frame -> body n's), between W and tau, non-zero on the logs marked loaded.
  bool payload = false;
  Eigen::Matrix<double, 10, 10> payload_map = Eigen::Matrix<double, 10, 10>::Identity();
  std::vector<bool> loaded;
  [[nodiscard]] int f() const { return static_cast<int>(friction_columns.size()); }
  [[nodiscard]] int e() const { return payload ? 10 : 0; }
  [[nodiscard]] int m() const { return r + n * f(); }
};

RowLayout make_layout(const RobotModel& model, const BaseParameters& base,
                      const DynamicsFitOptions& o) {
  RowLayout l;
  l.n = model.dof();
  l.r = base.rank;
  l.base_columns = base.independent;
  l.type = o.friction;
  l.offset = o.offset;
  l.full = friction_parameter_count(o.friction, o.offset);
  VectorXd plus(l.full), minus(l.full);
  friction_regressor(o.friction, o.offset, Region::kSlip, 1.0, 1.0, plus);
  friction_regressor(o.friction, o.offset, Region::kSlip, -1.0, -1.0, minus);
  for (int c = 0; c < l.full; ++c) {
    if (plus[c] != 0.0 || minus[c] != 0.0) l.friction_columns.push_back(c);
  }
  return l;
}

/// Per joint: Gram of [Y_b,j | W_j | tau_j] over its slip rows, the sum of tau and the row count.
struct JointGram {
  MatrixXd G;
  double tau_sum = 0.0;
  std::size_t rows = 0;
};

/// The rows behind one joint's Gram matrix, kept for plots: z = [regressor; tau] per block.
struct KeptRows {
  std::vector<int> log;
  std::vector<double> t;
  std::vector<VectorXd> z;
};

bool excluded(const std::vector<TimeSegment>& segments, int log_index, double t) {
  for (const TimeSegment& s : segments) {
    if ((s.log < 0 || s.log == log_index) && t >= s.t0 && t <= s.t1) return true;
  }
  return false;
}

/// Step 2 + 3: rows of every log folded into per-joint Grams.
std::vector<JointGram> accumulate_rows(const RobotModel& model, const std::vector<Log>& logs,
                                       const RowLayout& l, const DynamicsFitOptions& o,
                                       const VectorXd& eps, const std::vector<TimeSegment>& exclude,
                                       std::size_t* samples, std::vector<std::string>* notes,
                                       std::vector<KeptRows>* kept = nullptr) {
  const int n = l.n, r = l.r, f = l.f();
  std::vector<JointGram> grams(static_cast<std::size_t>(n));
  const int e = l.e();
  for (auto& g : grams) g.G = MatrixXd::Zero(r + f + e + 1, r + f + e + 1);
  if (kept) kept->assign(static_cast<std::size_t>(n), KeptRows{});
  RegressorWorkspace ws(model);
  MatrixXd ysum(n, r);
  MatrixXd wsum(n, f);
  VectorXd tsum(n), first_sign(n);
  std::vector<bool> valid(static_cast<std::size_t>(n));
  MatrixXd lsum(n, std::max(e, 1));
  VectorXd full_row(l.full), z(r + f + e + 1);
  for (std::size_t li = 0; li < logs.size(); ++li) {
    const Log& log = logs[li];
    if (log.n_joints != n)
      throw InputError(fmt::format("{}: {} joints, the robot has {}", log.path, log.n_joints, n));
    const std::size_t N = log.n_samples();
    if (N < 10) {
      if (notes) notes->push_back(fmt::format("{}: only {} samples: not used", log.path, N));
      continue;
    }
    const double h = log.dt_median;
    const MatrixXd tau = o.despike ? despike(log.tau, o.despike_threshold) : log.tau;
    const MatrixXd dq = smoothed_velocity(log.t, log.q, o.velocity_window);
    const MatrixXd ddq = smoothed_velocity(log.t, dq, o.velocity_window);
    const std::size_t w =
        static_cast<std::size_t>(std::max(1.0, std::floor(o.velocity_window / (2.0 * h))));
    const std::size_t D = static_cast<std::size_t>(std::max(1.0, std::round(o.block / h)));
    const std::size_t begin = 2 * w + 1, end = N > 2 * w + 1 ? N - 2 * w - 1 : 0;
    if (samples) *samples += N;
    const bool loaded = l.payload && li < l.loaded.size() && l.loaded[li];
    for (std::size_t k0 = begin; k0 + D <= end; k0 += D) {
      ysum.setZero();
      wsum.setZero();
      lsum.setZero();
      tsum.setZero();
      bool block_ok = true;
      for (int j = 0; j < n; ++j) {
        valid[static_cast<std::size_t>(j)] = true;
        first_sign[j] = sign_of(dq(j, static_cast<Eigen::Index>(k0)));
      }
      for (std::size_t k = k0; k < k0 + D && block_ok; ++k) {
        const auto kk = static_cast<Eigen::Index>(k);
        if (log.t[k] - log.t[k - 1] > kGapFactor * h ||
            excluded(exclude, static_cast<int>(li), log.t[k])) {
          block_ok = false;
          break;
        }
        compute_regressor(model, ws, log.q.col(kk), dq.col(kk), ddq.col(kk));
        for (int i = 0; i < r; ++i)
          ysum.col(i) += ws.Y.col(l.base_columns[static_cast<std::size_t>(i)]);
        if (loaded) lsum.noalias() += ws.Y.middleCols<10>(10 * (n - 1)) * l.payload_map;
        for (int j = 0; j < n; ++j) {
          const double v = dq(j, kk);
          if (std::abs(v) < eps[j] || sign_of(v) != first_sign[j])
            valid[static_cast<std::size_t>(j)] = false;
          friction_regressor(l.type, l.offset, Region::kSlip, v, sign_of(v), full_row);
          for (int c = 0; c < f; ++c)
            wsum(j, c) += full_row[l.friction_columns[static_cast<std::size_t>(c)]];
          tsum[j] += tau(j, kk);
        }
      }
      if (!block_ok) continue;
      const double inv = 1.0 / static_cast<double>(D);
      for (int j = 0; j < n; ++j) {
        if (!valid[static_cast<std::size_t>(j)]) continue;
        z.head(r) = ysum.row(j).transpose() * inv;
        z.segment(r, f) = wsum.row(j).transpose() * inv;
        if (e > 0) z.segment(r + f, e) = lsum.row(j).transpose() * inv;
        z[r + f + e] = tsum[j] * inv;
        JointGram& g = grams[static_cast<std::size_t>(j)];
        g.G.selfadjointView<Eigen::Lower>().rankUpdate(z);
        g.tau_sum += z[r + f + e];
        ++g.rows;
        if (kept) {
          KeptRows& kr = (*kept)[static_cast<std::size_t>(j)];
          kr.log.push_back(static_cast<int>(li));
          kr.t.push_back(0.5 * (log.t[k0] + log.t[k0 + D - 1]));
          kr.z.push_back(z);
        }
      }
    }
  }
  for (auto& g : grams) g.G = g.G.selfadjointView<Eigen::Lower>();
  return grams;
}

/// x = [beta; phi_1; ..; phi_n] -> joint j's local [beta; phi_j].
VectorXd local(const RowLayout& l, const VectorXd& x, int j) {
  VectorXd z(l.r + l.f());
  z.head(l.r) = x.head(l.r);
  z.tail(l.f()) = x.segment(l.r + j * l.f(), l.f());
  return z;
}

JointPrediction prediction(const JointGram& g, const VectorXd& z_local) {
  JointPrediction p;
  p.rows = g.rows;
  if (g.rows == 0) {
    p.rms = p.r2 = std::nan("");
    return p;
  }
  const Eigen::Index m = z_local.size();
  VectorXd z(m + 1);
  z.head(m) = z_local;
  z[m] = -1.0;
  const double rss = std::max(0.0, z.dot(g.G * z));
  const double N = static_cast<double>(g.rows);
  const double sst = g.G(m, m) - g.tau_sum * g.tau_sum / N;
  p.rms = std::sqrt(rss / N);
  p.r2 = sst > 0.0 ? 1.0 - rss / sst : std::nan("");
  return p;
}

/// The weighted normal equations A^T A x = A^T b of the whole problem, x = [beta; phi_1..n].
struct Normal {
  MatrixXd AtA;
  VectorXd Atb;
};

Normal assemble(const RowLayout& l, const std::vector<JointGram>& grams, const VectorXd& weight) {
  const int r = l.r, f = l.f(), m = l.m();
  Normal s{MatrixXd::Zero(m, m), VectorXd::Zero(m)};
  for (int j = 0; j < l.n; ++j) {
    const MatrixXd& G = grams[static_cast<std::size_t>(j)].G;
    const double w2 = weight[j] * weight[j];
    const int pj = r + j * f;
    s.AtA.topLeftCorner(r, r) += w2 * G.topLeftCorner(r, r);
    s.AtA.block(0, pj, r, f) += w2 * G.block(0, r, r, f);
    s.AtA.block(pj, 0, f, r) += w2 * G.block(r, 0, f, r);
    s.AtA.block(pj, pj, f, f) += w2 * G.block(r, r, f, f);
    s.Atb.head(r) += w2 * G.block(0, r + f, r, 1);
    s.Atb.segment(pj, f) += w2 * G.block(r, r + f, f, 1);
  }
  return s;
}

/// Symmetric pseudo-inverse with column scaling; eigenvalues below tol x the largest are dropped.
MatrixXd scaled_pinv(const MatrixXd& H, double tol, double* condition = nullptr) {
  const Eigen::Index m = H.rows();
  VectorXd d(m);
  for (Eigen::Index i = 0; i < m; ++i) d[i] = H(i, i) > 0.0 ? 1.0 / std::sqrt(H(i, i)) : 0.0;
  const MatrixXd S = d.asDiagonal() * H * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<MatrixXd> es(S);
  const VectorXd ev = es.eigenvalues();
  const double top = ev.size() ? ev.maxCoeff() : 0.0;
  VectorXd inv(m);
  double smallest = top;
  for (Eigen::Index i = 0; i < m; ++i) {
    inv[i] = ev[i] > tol * top ? 1.0 / ev[i] : 0.0;
    if (ev[i] > tol * top) smallest = std::min(smallest, ev[i]);
  }
  if (condition)
    *condition =
        smallest > 0.0 ? std::sqrt(top / smallest) : std::numeric_limits<double>::infinity();
  return d.asDiagonal() * es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose() *
         d.asDiagonal();
}

/// Step 4: LS in x0 + T z, T = blockdiag(V_excited, I).
struct LsSolution {
  VectorXd x;
  MatrixXd cov;
  double condition = 0.0;
};

LsSolution solve_held(const RowLayout& l, const Normal& s, const VectorXd& x0,
                      const MatrixXd& excited) {
  const int r = l.r, m = l.m(), re = static_cast<int>(excited.cols());
  MatrixXd T = MatrixXd::Zero(m, re + m - r);
  T.topLeftCorner(r, re) = excited;
  T.bottomRightCorner(m - r, m - r).setIdentity();
  const MatrixXd H = T.transpose() * s.AtA * T;
  const VectorXd g = T.transpose() * (s.Atb - s.AtA * x0);
  LsSolution out;
  const MatrixXd Hp = scaled_pinv(H, 1e-14, &out.condition);
  out.x = x0 + T * (Hp * g);
  out.cov = T * Hp * T.transpose();
  return out;
}

/// Step 5: Ceres. Data residual L^T x - c with A^T A = L L^T (eigen-factor), so that
/// |L^T x - c|^2 = |A x - b|^2 - const.
class DataCost final : public ceres::CostFunction {
 public:
  DataCost(const RowLayout& l, const MatrixXd& LT_pi, const MatrixXd& LT_phi, const VectorXd& c,
           const std::vector<Eigen::Matrix4d>& U0)
      : l_(l), LT_pi_(LT_pi), LT_phi_(LT_phi), c_(c), U0_(U0) {
    set_num_residuals(static_cast<int>(c.size()));
    for (int k = 0; k < l.n; ++k) mutable_parameter_block_sizes()->push_back(10);
    mutable_parameter_block_sizes()->push_back(l.n);
    mutable_parameter_block_sizes()->push_back(l.n * l.f());
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int n = l_.n;
    using Jet = ceres::Jet<double, 10>;
    VectorXd pi(11 * n);
    std::vector<Eigen::Matrix<double, 10, 10>> dpi(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      Jet th[10];
      for (int i = 0; i < 10; ++i) th[i] = Jet(parameters[k][i], i);
      const Eigen::Matrix<Jet, 10, 1> p =
          log_cholesky_parameters(U0_[static_cast<std::size_t>(k)], th);
      for (int i = 0; i < 10; ++i) {
        pi[10 * k + i] = p[i].a;
        dpi[static_cast<std::size_t>(k)].row(i) = p[i].v.transpose();
      }
    }
    for (int j = 0; j < n; ++j) pi[10 * n + j] = parameters[n][j];
    const Eigen::Map<const VectorXd> phi(parameters[n + 1], n * l_.f());
    Eigen::Map<VectorXd> res(residuals, c_.size());
    res = LT_pi_ * pi + LT_phi_ * phi - c_;
    if (jacobians) {
      const Eigen::Index rows = c_.size();
      for (int k = 0; k < n; ++k) {
        if (!jacobians[k]) continue;
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 10, Eigen::RowMajor>> J(jacobians[k], rows,
                                                                                 10);
        J = LT_pi_.middleCols(10 * k, 10) * dpi[static_cast<std::size_t>(k)];
      }
      if (jacobians[n]) {
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(
            jacobians[n], rows, n);
        J = LT_pi_.middleCols(10 * n, n);
      }
      if (jacobians[n + 1] && l_.f() > 0) {
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(
            jacobians[n + 1], rows, n * l_.f());
        J = LT_phi_;
      }
    }
    return true;
  }

 private:
  const RowLayout& l_;
  const MatrixXd& LT_pi_;
  const MatrixXd& LT_phi_;
  const VectorXd& c_;
  const std::vector<Eigen::Matrix4d>& U0_;
};

struct DivergenceCost {
  explicit DivergenceCost(double scale) : scale_(scale) {}
  template <typename T>
  bool operator()(const T* theta, T* r) const {
    divergence_residuals(theta, r);
    for (int i = 0; i < 10; ++i) r[i] *= T(scale_);
    return true;
  }
  double scale_;
};

/// Armature prior: sqrt(w_p) (Ia_j - Ia0_j) / s_j, linear.
class ArmaturePrior final : public ceres::CostFunction {
 public:
  ArmaturePrior(VectorXd a0, VectorXd scale, double sw)
      : a0_(std::move(a0)), scale_(std::move(scale)), sw_(sw) {
    set_num_residuals(static_cast<int>(a0_.size()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(a0_.size()));
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Index n = a0_.size();
    for (Eigen::Index j = 0; j < n; ++j)
      residuals[j] = sw_ * (parameters[0][j] - a0_[j]) / scale_[j];
    if (jacobians && jacobians[0]) {
      for (Eigen::Index i = 0; i < n * n; ++i) jacobians[0][i] = 0.0;
      for (Eigen::Index j = 0; j < n; ++j) jacobians[0][j * n + j] = sw_ / scale_[j];
    }
    return true;
  }

 private:
  VectorXd a0_, scale_;
  double sw_;
};

// The steps of fit_dynamics, in the order it calls them.

/// Step 2: per-joint slip speed: given (one value or one per joint), or twice the deadband the
/// logs show (on the smoothed velocity the rows use), at least o.min_slip_speed.
VectorXd resolve_slip_speed(const std::vector<Log>& logs, int n, const DynamicsFitOptions& o) {
  if (o.slip_speed.size() == 1 || o.slip_speed.size() == n) {
    return o.slip_speed.size() == 1 ? VectorXd::Constant(n, o.slip_speed[0]) : o.slip_speed;
  }
  if (o.slip_speed.size() != 0) {
    throw InputError(
        fmt::format("slip speed: expected 1 or {} values, got {}", n, o.slip_speed.size()));
  }
  std::vector<Log> vlogs;
  for (const Log& log : logs) {  // the velocity the rows use, with q (standstill is judged on q)
    Log v;
    v.n_joints = log.n_joints;
    v.t = log.t;
    v.q = log.q;
    v.dq = log.n_samples() >= 2 ? smoothed_velocity(log.t, log.q, o.velocity_window) : log.dq;
    v.dt_median = log.dt_median;
    vlogs.push_back(std::move(v));
  }
  std::vector<const Log*> ptrs;
  for (const Log& v : vlogs) ptrs.push_back(&v);
  const DeadbandEstimate dead = estimate_deadband(ptrs, DeadbandOptions{});
  return (2.0 * dead.eps).cwiseMax(o.min_slip_speed);
}

/// Step 3b: records each joint's slip-row count (with a note for the joints too thin to fit);
/// returns the total. @throws InputError when no joint has a slip row.
std::size_t count_rows(const RobotModel& model, const std::vector<JointGram>& grams,
                       DynamicsFitResult& res) {
  const int n = model.dof();
  std::size_t total_rows = 0;
  for (int j = 0; j < n; ++j) {
    res.rows.push_back(grams[static_cast<std::size_t>(j)].rows);
    total_rows += grams[static_cast<std::size_t>(j)].rows;
    if (grams[static_cast<std::size_t>(j)].rows < 20) {
      res.notes.push_back(
          fmt::format("joint {} ('{}'): {} slip rows: its friction is not identified (held at 0)",
                      j + 1, model.bodies()[static_cast<std::size_t>(j)].joint,
                      grams[static_cast<std::size_t>(j)].rows));
    }
  }
  if (total_rows == 0)
    throw InputError(
        "fit_dynamics: no joint moves in the logs (no slip rows): nothing to identify");
  return total_rows;
}

/// Step 3c: relative excitation of beta with friction eliminated (Schur complement per joint);
/// fills res.excitation and res.held, returns the excited directions as columns.
MatrixXd split_excited(const RowLayout& l, const std::vector<JointGram>& grams,
                       std::size_t total_rows, double threshold, DynamicsFitResult& res) {
  const int r = l.r, f = l.f();
  MatrixXd info = MatrixXd::Zero(r, r);
  for (const JointGram& g : grams) {
    if (g.rows == 0) continue;
    const MatrixXd Gff = g.G.block(r, r, f, f);
    const MatrixXd Gbf = g.G.block(0, r, r, f);
    info += g.G.topLeftCorner(r, r) - Gbf * scaled_pinv(Gff, 1e-12) * Gbf.transpose();
  }
  info /= static_cast<double>(total_rows);
  res.excitation = relative_excitation(res.base, info);
  std::vector<int> excited;
  for (int i = 0; i < r; ++i) {
    if (res.excitation.lambda[i] < threshold) {
      res.held.push_back(i);
    } else {
      excited.push_back(i);
    }
  }
  MatrixXd V_e(r, static_cast<Eigen::Index>(excited.size()));
  for (std::size_t i = 0; i < excited.size(); ++i)
    V_e.col(static_cast<Eigen::Index>(i)) = res.excitation.directions.col(excited[i]);
  return V_e;
}

/// 1/2 |A x - b|^2_W - const at x, in the units of the Ceres data cost.
double weighted_chi2(const RowLayout& l, const std::vector<JointGram>& grams, const VectorXd& x,
                     const VectorXd& sigma) {
  double chi2 = 0.0;
  for (int j = 0; j < l.n; ++j) {
    const JointPrediction p = prediction(grams[static_cast<std::size_t>(j)], local(l, x, j));
    if (p.rows > 0) chi2 += static_cast<double>(p.rows) * p.rms * p.rms / (sigma[j] * sigma[j]);
  }
  return chi2;
}

struct WeightedLs {
  LsSolution ls;
  Normal normal;  ///< weighted by 1/sigma
};

/// Step 4: LS, unweighted, then weighted by each joint's residual rms; fills res.sigma,
/// condition, ls_chi2, beta_ls and its standard errors.
WeightedLs weighted_ls(const RowLayout& l, const std::vector<JointGram>& grams, const VectorXd& x0,
                       const MatrixXd& V_e, DynamicsFitResult& res) {
  const int n = l.n, r = l.r;
  LsSolution ls = solve_held(l, assemble(l, grams, VectorXd::Ones(n)), x0, V_e);
  res.sigma = VectorXd::Ones(n);
  for (int j = 0; j < n; ++j) {
    const JointPrediction p = prediction(grams[static_cast<std::size_t>(j)], local(l, ls.x, j));
    if (p.rows > 0 && p.rms > 0.0) res.sigma[j] = p.rms;
  }
  const Normal normal = assemble(l, grams, res.sigma.cwiseInverse());
  ls = solve_held(l, normal, x0, V_e);
  res.condition = ls.condition;
  res.ls_chi2 = weighted_chi2(l, grams, ls.x, res.sigma);
  res.beta_ls = ls.x.head(r);
  res.beta_ls_stderr = ls.cov.diagonal().head(r).cwiseMax(0.0).cwiseSqrt();
  return {std::move(ls), normal};
}

/// Step 5a: upper Cholesky factors of the URDF's pseudo-inertias (the prior bodies), made
/// realizable where the URDF's are not (with a note).
std::vector<Eigen::Matrix4d> prior_bodies(const RobotModel& model, const VectorXd& pi0,
                                          std::vector<std::string>& notes) {
  const int n = model.dof();
  std::vector<Eigen::Matrix4d> U0(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const Vector10d p = pi0.segment<10>(10 * k);
    Eigen::Matrix4d J0 = pseudo_inertia(p);
    if (realizability_margin(p) < 1e-9) {
      J0 = make_realizable(J0);
      notes.push_back(
          fmt::format("link '{}': the URDF's inertial is not physically realizable (pseudo-inertia "
                      "not positive definite); the prior uses the nearest realizable body",
                      model.bodies()[static_cast<std::size_t>(k)].link));
    }
    U0[static_cast<std::size_t>(k)] = upper_cholesky(J0);
  }
  return U0;
}

/// The weighted normal equations as a square root: |LT x - c|^2 = x' AtA x - 2 x' Atb + const,
/// with LT's base block mapped onto pi (LT_pi) and its friction block (LT_phi).
struct DataRoot {
  MatrixXd LT_pi, LT_phi;
  VectorXd c;
};

/// Step 5b: the square root of the normal equations over AtA's non-null eigen-directions.
DataRoot data_root(const RowLayout& l, const Normal& normal, const MatrixXd& K) {
  const int r = l.r, m = l.m();
  const Eigen::SelfAdjointEigenSolver<MatrixXd> es(normal.AtA);
  const double top = es.eigenvalues().maxCoeff();
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < m; ++i) {
    if (es.eigenvalues()[i] > 1e-15 * top) keep.push_back(i);
  }
  MatrixXd LT(static_cast<Eigen::Index>(keep.size()), m);
  VectorXd c(static_cast<Eigen::Index>(keep.size()));
  for (std::size_t i = 0; i < keep.size(); ++i) {
    const double s = std::sqrt(es.eigenvalues()[keep[i]]);
    const auto row = static_cast<Eigen::Index>(i);
    LT.row(row) = s * es.eigenvectors().col(keep[i]).transpose();
    c[row] = es.eigenvectors().col(keep[i]).dot(normal.Atb) / s;
  }
  return {LT.leftCols(r) * K, LT.rightCols(m - r), c};
}

/// The consistent fit's unknowns: log-Cholesky offsets per body, armatures, friction.
struct ConsistentUnknowns {
  std::vector<std::array<double, 10>> theta;
  VectorXd arm;
  VectorXd phi;
};

/// Step 5c: the consistent fit (Ceres): data cost plus the divergence and armature priors, from
/// the URDF's bodies and the LS friction; fills the Ceres fields of res and its consistent_chi2.
ConsistentUnknowns consistent_fit(const RowLayout& l, const std::vector<JointGram>& grams,
                                  const DataRoot& root, const std::vector<Eigen::Matrix4d>& U0,
                                  const VectorXd& pi0, const VectorXd& phi_ls,
                                  const DynamicsFitOptions& o, DynamicsFitResult& res) {
  const int n = l.n, r = l.r, m = l.m();
  ConsistentUnknowns u;
  u.theta.resize(static_cast<std::size_t>(n));
  for (auto& t : u.theta) t.fill(0.0);
  u.arm = pi0.tail(n);
  u.phi = phi_ls;
  ceres::Problem problem;
  std::vector<double*> blocks;
  for (auto& t : u.theta) blocks.push_back(t.data());
  blocks.push_back(u.arm.data());
  blocks.push_back(u.phi.data());
  problem.AddResidualBlock(new DataCost(l, root.LT_pi, root.LT_phi, root.c, U0), nullptr, blocks);
  const double sw = std::sqrt(std::max(o.prior_weight, 0.0));
  for (auto& t : u.theta) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<DivergenceCost, 10, 10>(new DivergenceCost(sw)), nullptr,
        t.data());
  }
  problem.AddResidualBlock(
      new ArmaturePrior(pi0.tail(n), pi0.tail(n).cwiseMax(o.armature_scale), sw), nullptr,
      u.arm.data());
  for (int j = 0; j < n; ++j) problem.SetParameterLowerBound(u.arm.data(), j, 0.0);
  if (m - r == 0) problem.SetParameterBlockConstant(u.phi.data());
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = 1e-9;
  so.gradient_tolerance = 1e-10;
  so.parameter_tolerance = 1e-10;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  res.ceres_iterations = static_cast<int>(summary.iterations.size());
  res.ceres_report = summary.BriefReport();
  {
    VectorXd xc(m);
    VectorXd pic(11 * n);
    for (int k = 0; k < n; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      pic.segment<10>(10 * k) = log_cholesky_parameters(U0[ks], u.theta[ks].data());
    }
    pic.tail(n) = u.arm;
    xc.head(r) = res.base.K * pic;
    xc.tail(m - r) = u.phi;
    res.consistent_chi2 = weighted_chi2(l, grams, xc, res.sigma);
  }
  if (summary.termination_type == ceres::NO_CONVERGENCE) {
    res.notes.push_back(fmt::format("consistent fit: no convergence in {} iterations ({})",
                                    o.max_iterations, summary.BriefReport()));
  }
  return u;
}

/// Step 5d: the fitted bodies' parameters pi (and beta, each body's divergence from its prior).
VectorXd fitted_bodies(const RowLayout& l, const ConsistentUnknowns& u,
                       const std::vector<Eigen::Matrix4d>& U0, DynamicsFitResult& res) {
  const int n = l.n;
  VectorXd pi(11 * n);
  res.divergence.resize(n);
  for (int k = 0; k < n; ++k) {
    const auto& t = u.theta[static_cast<std::size_t>(k)];
    pi.segment<10>(10 * k) = log_cholesky_parameters(U0[static_cast<std::size_t>(k)], t.data());
    double rr[10];
    divergence_residuals(t.data(), rr);
    double d = 0.0;
    for (double v : rr) d += 0.5 * v * v;
    res.divergence[k] = d;
  }
  pi.tail(n) = u.arm;
  res.beta = res.base.K * pi;
  return pi;
}

/// Each joint's full friction theta from the stacked unknowns x (zero in unused columns).
std::vector<VectorXd> full_friction(const RowLayout& l, const VectorXd& x) {
  const int r = l.r, f = l.f();
  std::vector<VectorXd> out;
  for (int j = 0; j < l.n; ++j) {
    VectorXd th = VectorXd::Zero(l.full);
    for (int cidx = 0; cidx < f; ++cidx)
      th[l.friction_columns[static_cast<std::size_t>(cidx)]] = x[r + j * f + cidx];
    out.push_back(th);
  }
  return out;
}

/// Step 6: nominal: friction alone on the URDF's body parameters (x0's base part).
VectorXd nominal_friction(const RowLayout& l, const std::vector<JointGram>& grams,
                          const VectorXd& x0, const VectorXd& beta_urdf) {
  const int r = l.r, f = l.f();
  VectorXd x_nom = x0;
  for (int j = 0; j < l.n; ++j) {
    const MatrixXd& G = grams[static_cast<std::size_t>(j)].G;
    if (grams[static_cast<std::size_t>(j)].rows == 0) continue;
    const MatrixXd Hff = G.block(r, r, f, f);
    const VectorXd g = G.block(r, r + f, f, 1) - G.block(r, 0, f, r) * beta_urdf;
    x_nom.segment(r + j * f, f) = scaled_pinv(Hff, 1e-12) * g;
  }
  return x_nom;
}

}  // namespace

DynamicsFitResult fit_dynamics(const RobotModel& model, const std::vector<Log>& logs,
                               const DynamicsFitOptions& o) {
  if (logs.empty()) throw InputError("fit_dynamics: no logs given");
  const int n = model.dof();
  DynamicsFitResult res;

  // 1. Base parameters.
  res.base = compute_base_parameters(model, o.base);
  const RowLayout l = make_layout(model, res.base, o);
  const int r = l.r, m = l.m();
  const VectorXd pi0 = model.inertial_parameters();
  res.beta_urdf = res.base.K * pi0;

  // 2-3. Slip speed, rows, Grams, excited directions.
  res.slip_speed = resolve_slip_speed(logs, n, o);
  const std::vector<JointGram> grams =
      accumulate_rows(model, logs, l, o, res.slip_speed, o.exclude, &res.samples, &res.notes);
  const std::size_t total_rows = count_rows(model, grams, res);
  const MatrixXd V_e = split_excited(l, grams, total_rows, o.excitation_threshold, res);

  // 4. LS: unweighted, then weighted by each joint's residual rms.
  VectorXd x0 = VectorXd::Zero(m);
  x0.head(r) = res.beta_urdf;
  const WeightedLs wls = weighted_ls(l, grams, x0, V_e, res);

  // 5. Consistent fit.
  const std::vector<Eigen::Matrix4d> U0 = prior_bodies(model, pi0, res.notes);
  const DataRoot root = data_root(l, wls.normal, res.base.K);
  const ConsistentUnknowns u =
      consistent_fit(l, grams, root, U0, pi0, wls.ls.x.tail(m - r), o, res);
  const VectorXd pi = fitted_bodies(l, u, U0, res);
  VectorXd x_corr(m);
  x_corr.head(r) = res.beta;
  x_corr.tail(m - r) = u.phi;
  res.corrected.pi = pi;
  res.corrected.friction = full_friction(l, x_corr);

  // 6. Nominal: friction alone on the URDF's body parameters.
  const VectorXd x_nom = nominal_friction(l, grams, x0, res.beta_urdf);
  res.nominal.pi = pi0;
  res.nominal.friction = full_friction(l, x_nom);
  for (int j = 0; j < n; ++j) {
    res.fit_nominal.push_back(prediction(grams[static_cast<std::size_t>(j)], local(l, x_nom, j)));
    res.fit_corrected.push_back(
        prediction(grams[static_cast<std::size_t>(j)], local(l, x_corr, j)));
  }
  if (!res.held.empty()) {
    res.notes.push_back(
        fmt::format("{} of {} base-parameter directions are not excited by the logs (relative "
                    "excitation < {:g}): held at the URDF's values",
                    res.held.size(), r, o.excitation_threshold));
  }
  return res;
}

DriveGainResult calibrate_drive_gains(const RobotModel& model, const std::vector<Log>& logs,
                                      const std::vector<Log>& payload_logs, double m_L,
                                      const DynamicsFitOptions& o) {
  if (!(m_L > 0.0) || !std::isfinite(m_L))
    throw InputError(fmt::format("--payload-mass: must be > 0 kg, got {}", m_L));
  const int n = model.dof();
  const VectorXd k0 = model.current_gains();
  for (int j = 0; j < n; ++j) {
    if (!std::isfinite(k0[j]))
      throw InputError(fmt::format(
          "{}: joint '{}': drive gains need gear_ratio and torque_constant (or drive_gain)",
          model.robot_yaml_path(), model.drives()[static_cast<std::size_t>(j)].name));
  }
  std::vector<Log> all = logs;
  for (const Log& log : payload_logs) all.push_back(log);
  for (const Log& log : all) {
    if (!log.tau_from_current)
      throw InputError(
          fmt::format("{}: drive gains need motor-current logs (i<j> columns)", log.path));
  }
  const BaseParameters base = compute_base_parameters(model, o.base);
  RowLayout l = make_layout(model, base, o);
  l.payload = true;
  l.loaded.assign(all.size(), false);
  for (std::size_t i = logs.size(); i < all.size(); ++i) l.loaded[i] = true;
  // Payload parameters in the tip frame -> body n's frame: J' = X J X^T, X = [[R, p], [0, 1]].
  {
    Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
    X.topLeftCorner<3, 3>() = model.tip_offset().linear();
    X.topRightCorner<3, 1>() = model.tip_offset().translation();
    for (int i = 0; i < 10; ++i) {
      Vector10d e = Vector10d::Zero();
      e[i] = 1.0;
      l.payload_map.col(i) = parameters_from_pseudo_inertia(X * pseudo_inertia(e) * X.transpose());
    }
  }
  std::vector<Log> vlogs;
  VectorXd eps =
      o.slip_speed.size() == n
          ? o.slip_speed
          : VectorXd::Constant(n, o.slip_speed.size() == 1 ? o.slip_speed[0] : o.min_slip_speed);
  std::vector<std::string> notes;
  const std::vector<JointGram> grams = accumulate_rows(model, all, l, o, eps, {}, nullptr, &notes);
  const int r = l.r, f = l.f();
  // Global unknowns x = [beta (r); phi (n f); pi_L without m (9); s (n)].
  const int m = r + n * f + 9 + n;
  const int local = r + f + 10 + 1;
  // The objective, in the log's torque units (docs/dynamics.md §5):
  //   F = sum_j sum_rows (tau_j - (Y_b beta + W phi_j + Y_L pi_L) / s_j)^2 / sigma_j^2.
  // Minimised by alternation: for fixed s it is linear in y = [beta, phi, pi_L without m] (rows
  // weighted 1 / (s_j sigma_j)); for fixed y each s_j has a closed form. The linear form with s
  // among the unknowns (s_j tau_j - ... = 0) would not do: its residual is in units of s_j tau,
  // and shrinking every s_j with beta and phi makes the unloaded rows cost nothing.
  const int my = r + n * f + 9;
  auto local_map = [&](int j, const VectorXd& s_cur, MatrixXd& E, VectorXd& eb) {
    E = MatrixXd::Zero(local, my);
    eb = VectorXd::Zero(local);
    for (int i = 0; i < r; ++i) E(i, i) = 1.0;
    for (int c = 0; c < f; ++c) E(r + c, r + j * f + c) = 1.0;
    for (int c = 1; c < 10; ++c) E(r + f + c, r + n * f + c - 1) = 1.0;
    eb[r + f] = -m_L;           // the known mass term to the right-hand side
    eb[r + f + 10] = s_cur[j];  // s_j tau_j
  };
  VectorXd s_cur = VectorXd::Ones(n), sigma = VectorXd::Ones(n), y = VectorXd::Zero(my);
  MatrixXd cov;
  auto solve_y = [&]() {
    MatrixXd AtA = MatrixXd::Zero(my, my);
    VectorXd Atb = VectorXd::Zero(my);
    for (int j = 0; j < n; ++j) {
      MatrixXd E;
      VectorXd eb;
      local_map(j, s_cur, E, eb);
      const MatrixXd& G = grams[static_cast<std::size_t>(j)].G;
      const double w = 1.0 / (sigma[j] * s_cur[j]);
      AtA += w * w * E.transpose() * G * E;
      Atb += w * w * E.transpose() * G * eb;
    }
    cov = scaled_pinv(AtA, 1e-12);
    y = cov * Atb;
  };
  // Prediction a_j = Y_b beta + W phi_j + Y_L pi_L in local coordinates (tau entry 0).
  auto prediction_vector = [&](int j) {
    VectorXd v = VectorXd::Zero(local);
    v.head(r) = y.head(r);
    v.segment(r, f) = y.segment(r + j * f, f);
    v[r + f] = m_L;
    v.segment(r + f + 1, 9) = y.segment(r + n * f, 9);
    return v;
  };
  auto update_s = [&]() {
    double change = 0.0;
    for (int j = 0; j < n; ++j) {
      const JointGram& g = grams[static_cast<std::size_t>(j)];
      if (g.rows == 0) continue;
      const VectorXd a = prediction_vector(j);
      const double aa = a.dot(g.G * a), at = a.dot(g.G.col(local - 1));
      if (!(aa > 0.0) || !(at > 0.0)) continue;
      const double s_new = aa / at;  // u = 1 / s = a.tau / a.a
      change = std::max(change, std::abs(s_new - s_cur[j]) / std::abs(s_cur[j]));
      s_cur[j] = s_new;
      // sigma_j in the log's units: rms of tau - a / s.
      VectorXd v = a / s_cur[j];
      v[local - 1] = -1.0;
      sigma[j] =
          std::max(std::sqrt(std::max(0.0, v.dot(g.G * v)) / static_cast<double>(g.rows)), 1e-9);
    }
    return change;
  };
  solve_y();
  int iterations = 0;
  for (; iterations < 500; ++iterations) {
    const double change = update_s();
    solve_y();
    if (change < 1e-8) break;
  }
  if (iterations == 500)
    notes.push_back("drive gains: the alternation did not settle in 500 steps");
  // 1-sigma of s: the linear problem in (y, s) at the solution, rows weighted 1 / (s_j sigma_j).
  VectorXd x(m);
  x.head(my) = y;
  x.tail(n) = s_cur;
  {
    MatrixXd AtA = MatrixXd::Zero(m, m);
    for (int j = 0; j < n; ++j) {
      MatrixXd E = MatrixXd::Zero(local, m);
      for (int i = 0; i < r; ++i) E(i, i) = 1.0;
      for (int c = 0; c < f; ++c) E(r + c, r + j * f + c) = 1.0;
      for (int c = 1; c < 10; ++c) E(r + f + c, r + n * f + c - 1) = 1.0;
      E(r + f + 10, r + n * f + 9 + j) = -1.0;
      const double w = 1.0 / (sigma[j] * s_cur[j]);
      AtA += w * w * E.transpose() * grams[static_cast<std::size_t>(j)].G * E;
    }
    cov = scaled_pinv(AtA, 1e-12);
  }
  DriveGainResult out;
  out.notes = notes;
  out.scale = x.tail(n);
  out.scale_stderr = cov.diagonal().tail(n).cwiseMax(0.0).cwiseSqrt();
  // The weights make sigma = 1 per row: cov is the covariance as it stands (independent rows
  // assumed).
  out.gain = out.scale.cwiseProduct(k0);
  out.payload_com = x.segment(r + n * f, 3) / m_L;
  for (int j = 0; j < n; ++j) out.rows.push_back(grams[static_cast<std::size_t>(j)].rows);
  return out;
}

std::vector<JointPrediction> predict_dynamics(const RobotModel& model, const std::vector<Log>& logs,
                                              const DynamicsParameters& params,
                                              const DynamicsFitOptions& o,
                                              const VectorXd& slip_speed,
                                              std::vector<PredictionSeries>* series,
                                              const std::vector<TimeSegment>& exclude) {
  const BaseParameters base = compute_base_parameters(model, o.base);
  const RowLayout l = make_layout(model, base, o);
  const int n = l.n, r = l.r, f = l.f();
  std::vector<KeptRows> kept;
  const std::vector<JointGram> grams = accumulate_rows(model, logs, l, o, slip_speed, exclude,
                                                       nullptr, nullptr, series ? &kept : nullptr);
  if (series) series->assign(static_cast<std::size_t>(n), PredictionSeries{});
  const VectorXd beta = base.K * params.pi;
  std::vector<JointPrediction> out;
  for (int j = 0; j < n; ++j) {
    VectorXd z(r + f);
    z.head(r) = beta;
    for (int c = 0; c < f; ++c)
      z[r + c] = params.friction[static_cast<std::size_t>(j)]
                                [l.friction_columns[static_cast<std::size_t>(c)]];
    out.push_back(prediction(grams[static_cast<std::size_t>(j)], z));
    if (series) {
      const KeptRows& kr = kept[static_cast<std::size_t>(j)];
      PredictionSeries& ps = (*series)[static_cast<std::size_t>(j)];
      ps.log = kr.log;
      ps.t = kr.t;
      for (const VectorXd& row : kr.z) {
        ps.measured.push_back(row[row.size() - 1]);
        ps.predicted.push_back(row.head(r + f).dot(z));
      }
    }
  }
  return out;
}

}  // namespace ident
