// The excitation criterion (information.hpp).

#include "ident/excite/information.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <algorithm>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>

#include "ident/core/error.hpp"
#include "ident/dynamics/base_parameters.hpp"
#include "ident/dynamics/regressor.hpp"
#include "ident/excite/payload_torque.hpp"
#include "ident/observe/regions.hpp"

namespace ident::excite {

bool parse_parameter_set(const std::string& text, ParameterSet& set) {
  ParameterSet s;
  std::stringstream in(text);
  std::string item;
  int count = 0;
  while (std::getline(in, item, ',')) {
    if (item == "friction")
      s.friction = true;
    else if (item == "payload")
      s.payload = true;
    else if (item == "dynamics")
      s.dynamics = true;
    else
      return false;
    ++count;
  }
  if (count == 0 || s.empty()) return false;
  set = s;
  return true;
}

std::string to_string(const ParameterSet& set) {
  std::string s;
  for (auto [on, name] : {std::pair{set.friction, "friction"}, std::pair{set.payload, "payload"},
                          std::pair{set.dynamics, "dynamics"}})
    if (on) s += (s.empty() ? "" : ",") + std::string(name);
  return s;
}

double log_det(const Eigen::MatrixXd& F) {
  Eigen::LLT<Eigen::MatrixXd> llt(F);
  if (llt.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
  const Eigen::VectorXd d = llt.matrixLLT().diagonal();
  double s = 0.0;
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    if (!(d[i] > 0.0)) return -std::numeric_limits<double>::infinity();
    s += 2.0 * std::log(d[i]);
  }
  return s;
}

FrictionStates friction_states(const Eigen::VectorXd& t, const Eigen::MatrixXd& dq,
                               const InformationOptions& options) {
  const int n = static_cast<int>(dq.rows());
  const Eigen::Index K = dq.cols();
  Log log;
  log.n_joints = n;
  log.t.assign(t.data(), t.data() + t.size());
  log.dq = dq;
  RegionOptions ro;
  ro.eps = Eigen::VectorXd::Constant(n, options.deadband);
  ro.lookahead = options.lookahead;
  ro.use_dq_des = false;
  const RegionMap map = classify_regions(log, ro);
  FrictionStates st;
  st.region = map.data;
  st.hold = Eigen::MatrixXd::Zero(n, K);
  st.breakaways.assign(static_cast<std::size_t>(n), 0);
  for (int j = 0; j < n; ++j) {
    double last = 0.0;  // direction of the last slip
    double rest_since = t.size() ? t[0] : 0.0;
    bool resting = false;
    for (Eigen::Index k = 0; k < K; ++k) {
      if (map.at(j, static_cast<std::size_t>(k)) == Region::kSlip) {
        last = sign_of(dq(j, k));
        if (resting && t[k] - rest_since >= options.min_rest)
          ++st.breakaways[static_cast<std::size_t>(j)];
        resting = false;
      } else {
        if (!resting) rest_since = t[k];
        resting = true;
        st.hold(j, k) = last;
      }
    }
    double next = 0.0;  // breakaway: the direction of the motion that follows
    for (Eigen::Index k = K; k-- > 0;) {
      const Region r = map.at(j, static_cast<std::size_t>(k));
      if (r == Region::kSlip)
        next = sign_of(dq(j, k));
      else if (r == Region::kBreakaway)
        st.hold(j, k) = next;
    }
  }
  return st;
}

struct InformationModel::Impl {
  RobotModel model;
  ParameterSet set;
  InformationOptions options;
  int n = 0;
  int n_friction = 0, n_payload = 0, n_dynamics = 0;  // full column counts
  std::unique_ptr<RegressorWorkspace> links;          // ident/dynamics/regressor.hpp
  std::unique_ptr<PayloadTorqueRegressor> payload;
  std::vector<int> kept;           // indices into the full columns
  std::vector<std::string> names;  // kept
  Eigen::VectorXd units;           // kept
  Eigen::VectorXd sigma;           // per joint, N·m
  Eigen::MatrixXd full, Yp;
  Eigen::VectorXd row;

  Impl(const RobotModel& m, const ParameterSet& s, const InformationOptions& o)
      : model(m), set(s), options(o), n(m.dof()) {
    if (set.empty()) throw std::invalid_argument("InformationModel: empty parameter set");
    if (options.velocity_limit.size() == 0) options.velocity_limit = Eigen::VectorXd::Ones(n);
    if (options.velocity_limit.size() != n)
      throw_size_mismatch("InformationOptions velocity_limit", static_cast<std::size_t>(n),
                          static_cast<std::size_t>(options.velocity_limit.size()));
    sigma.resize(n);
    for (int j = 0; j < n; ++j) {
      const auto& lim = model.drives()[static_cast<std::size_t>(j)].torque_limit;
      sigma[j] = options.noise * (lim ? *lim : 100.0);
    }
    std::vector<std::string> all_names;
    std::vector<double> all_units;
    if (set.friction) {
      n_friction = 5 * n;
      const auto fn = friction_parameter_names(FrictionModelType::kOdd, false);
      for (int j = 0; j < n; ++j) {
        const double u = sigma[j], v = options.velocity_limit[j];
        const double us[5] = {u, u, u / (v * v * v), u / (v * v), u / v};
        for (int c = 0; c < 5; ++c) {
          all_names.push_back(fmt::format("joint{}.{}", j + 1, fn[static_cast<std::size_t>(c)]));
          all_units.push_back(us[c]);
        }
      }
    }
    if (set.payload) {
      n_payload = 10;
      payload = std::make_unique<PayloadTorqueRegressor>(model);
      const char* pn[10] = {"m",    "m c_x", "m c_y", "m c_z", "I_xx",
                            "I_yy", "I_zz",  "I_xy",  "I_xz",  "I_yz"};
      const double pu[10] = {1, 0.1, 0.1, 0.1, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01};
      for (int c = 0; c < 10; ++c) {
        all_names.push_back(fmt::format("payload.{}", pn[c]));
        all_units.push_back(pu[c]);
      }
    }
    if (set.dynamics) {
      // pi of ident/dynamics/regressor.hpp: per body [m, m c, Ixx Ixy Ixz Iyy Iyz Izz], then the
      // armatures. Units: the body's URDF mass m_i (1 kg if massless), 0.1 m_i kg·m,
      // 0.01 m_i kg·m²; 0.01 kg·m² for armatures.
      links = std::make_unique<RegressorWorkspace>(model);
      n_dynamics = inertial_parameter_count(model);
      const auto ln = inertial_parameter_names(model);
      all_names.insert(all_names.end(), ln.begin(), ln.end());
      const Eigen::VectorXd pi = model.inertial_parameters();
      for (int c = 0; c < n_dynamics; ++c) {
        if (c >= 10 * n) {
          all_units.push_back(0.01);
          continue;
        }
        const double mass = pi[10 * (c / 10)] > 0.0 ? pi[10 * (c / 10)] : 1.0;
        const int k = c % 10;
        all_units.push_back(k == 0 ? mass : k < 4 ? 0.1 * mass : 0.01 * mass);
      }
    }
    const int P = n_friction + n_payload + n_dynamics;
    full.resize(n, P);
    Yp.resize(n, 10);
    row.resize(5);
    Eigen::VectorXd all_u = Eigen::Map<Eigen::VectorXd>(all_units.data(), P);
    for (int c = 0; c < n_friction; ++c) kept.push_back(c);
    if (n_payload + n_dynamics > 0) select_base(all_u);
    for (int c : kept) names.push_back(all_names[static_cast<std::size_t>(c)]);
    units.resize(static_cast<Eigen::Index>(kept.size()));
    for (std::size_t i = 0; i < kept.size(); ++i)
      units[static_cast<Eigen::Index>(i)] = all_u[kept[i]];
  }

  void fill_inertial(const VectorCRef& q, const VectorCRef& dq, const VectorCRef& ddq) {
    if (payload) {
      payload->compute(q, dq, ddq, Yp);
      full.middleCols(n_friction, 10) = Yp;
    }
    if (links) {
      compute_regressor(model, *links, q, dq, ddq);
      full.middleCols(n_friction + n_payload, n_dynamics) = links->Y;
    }
  }

  // The inertial base set. Rigid-body columns: the base parameters of ident/dynamics (taken in
  // pi's order, base_parameters.hpp). Payload columns: kept when independent of the columns
  // already kept, tested by ordered orthogonalisation of Ybar stacked over random states within
  // the joint ranges (fixed seed); with `dynamics` they are the last body's columns in another
  // frame and all drop out (folded into body n).
  void select_base(const Eigen::VectorXd& all_u) {
    std::vector<int> candidates;  // into the full columns, in the order tested
    if (set.dynamics) {
      const BaseParameters base = compute_base_parameters(model);
      for (int i : base.independent) candidates.push_back(n_friction + n_payload + i);
    }
    for (int c = 0; c < n_payload; ++c) candidates.push_back(n_friction + c);
    const int Pi = static_cast<int>(candidates.size());
    const int states = std::max(60, 4 * Pi / std::max(n, 1));
    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::MatrixXd stack(states * n, Pi);
    Eigen::VectorXd q(n), dq(n), ddq(n);
    for (int s = 0; s < states; ++s) {
      for (int j = 0; j < n; ++j) {
        const BodyInfo& b = model.bodies()[static_cast<std::size_t>(j)];
        const double lo = b.lower.value_or(-3.14), hi = b.upper.value_or(3.14);
        q[j] = 0.5 * (lo + hi) + 0.5 * (hi - lo) * u(rng);
        dq[j] = options.velocity_limit[j] * u(rng);
        ddq[j] = 3.0 * u(rng);
      }
      fill_inertial(q, dq, ddq);
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < Pi; ++i) {
          const int c = candidates[static_cast<std::size_t>(i)];
          stack(s * n + j, i) = full(j, c) * all_u[c] / sigma[j];
        }
    }
    // Modified Gram-Schmidt in the candidates' order (twice, for orthogonality to rounding).
    constexpr double kTolerance = 1e-7;  // relative residual of a dependent column
    Eigen::MatrixXd basis(stack.rows(), Pi);
    int r = 0;
    std::vector<int> base;
    for (int i = 0; i < Pi; ++i) {
      Eigen::VectorXd v = stack.col(i);
      const double norm = v.norm();
      if (!(norm > 0.0)) continue;
      for (int pass = 0; pass < 2; ++pass)
        for (int b = 0; b < r; ++b) v -= basis.col(b).dot(v) * basis.col(b);
      if (v.norm() <= kTolerance * norm) continue;
      basis.col(r++) = v / v.norm();
      base.push_back(candidates[static_cast<std::size_t>(i)]);
    }
    std::sort(base.begin(), base.end());
    kept.insert(kept.end(), base.begin(), base.end());
  }
};

InformationModel::InformationModel(const RobotModel& model, const ParameterSet& set,
                                   const InformationOptions& options)
    : impl_(std::make_unique<Impl>(model, set, options)) {}
InformationModel::~InformationModel() = default;
InformationModel::InformationModel(InformationModel&&) noexcept = default;

int InformationModel::dof() const { return impl_->n; }
int InformationModel::columns() const { return static_cast<int>(impl_->kept.size()); }
const std::vector<std::string>& InformationModel::names() const { return impl_->names; }
const Eigen::VectorXd& InformationModel::units() const { return impl_->units; }
const InformationOptions& InformationModel::options() const { return impl_->options; }
const ParameterSet& InformationModel::set() const { return impl_->set; }

void InformationModel::regressor(const VectorCRef& q, const VectorCRef& dq, const VectorCRef& ddq,
                                 const Region* region, const double* hold,
                                 Eigen::Ref<Eigen::MatrixXd> Y) {
  Impl& s = *impl_;
  if (s.n_friction > 0) {
    s.full.leftCols(s.n_friction).setZero();
    for (int j = 0; j < s.n; ++j) {
      friction_regressor(FrictionModelType::kOdd, false, region[j], dq[j], hold[j], s.row);
      s.full.block(j, 5 * j, 1, 5) = s.row.transpose();
    }
  }
  s.fill_inertial(q, dq, ddq);
  for (std::size_t c = 0; c < s.kept.size(); ++c) {
    const auto cc = static_cast<Eigen::Index>(c);
    Y.col(cc) = s.full.col(s.kept[c]).cwiseQuotient(s.sigma) * s.units[cc];
  }
}

Eigen::MatrixXd InformationModel::information(const Eigen::MatrixXd& q, const Eigen::MatrixXd& dq,
                                              const Eigen::MatrixXd& ddq,
                                              const FrictionStates& states) {
  const int n = impl_->n, p = columns();
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(p, p), Y(n, p);
  for (Eigen::Index k = 0; k < q.cols(); ++k) {
    regressor(q.col(k), dq.col(k), ddq.col(k), states.region.data() + k * n,
              states.hold.data() + k * n, Y);
    F.selfadjointView<Eigen::Lower>().rankUpdate(Y.transpose());
  }
  return F.selfadjointView<Eigen::Lower>();
}

InformationReport InformationModel::report(const Eigen::MatrixXd& F) const {
  InformationReport r;
  r.names = impl_->names;
  r.log_det = log_det(F);
  const Eigen::Index p = F.rows();
  // Equilibrate before the eigen-analysis so that the rank test is about directions, not units.
  Eigen::VectorXd d = F.diagonal().cwiseMax(0.0).cwiseSqrt();
  Eigen::VectorXd dinv = d.unaryExpr([](double x) { return x > 0.0 ? 1.0 / x : 0.0; });
  const Eigen::MatrixXd G = dinv.asDiagonal() * F * dinv.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(G);
  const Eigen::VectorXd ev = es.eigenvalues();
  const double top = ev.size() ? ev.maxCoeff() : 0.0;
  const double tol = 1e-10 * std::max(top, 1e-300);
  r.rank = static_cast<int>((ev.array() > tol).count());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ef(F, Eigen::EigenvaluesOnly);
  const double lo = ef.eigenvalues().minCoeff(), hi = ef.eigenvalues().maxCoeff();
  r.condition = lo > 0.0 ? std::sqrt(hi / lo) : std::numeric_limits<double>::infinity();
  // Covariance on the identified subspace (pseudo-inverse of G); a parameter whose unit vector
  // has a component beyond 1e-6 outside that subspace is unidentified.
  r.stddev = Eigen::VectorXd::Constant(p, std::numeric_limits<double>::quiet_NaN());
  Eigen::MatrixXd Ginv = Eigen::MatrixXd::Zero(p, p);
  Eigen::MatrixXd null_proj = Eigen::MatrixXd::Zero(p, p);
  for (Eigen::Index i = 0; i < p; ++i) {
    const auto v = es.eigenvectors().col(i);
    if (ev[i] > tol)
      Ginv += v * v.transpose() / ev[i];
    else
      null_proj += v * v.transpose();
  }
  for (Eigen::Index i = 0; i < p; ++i) {
    const bool identified = d[i] > 0.0 && null_proj(i, i) < 1e-6;
    if (identified)
      r.stddev[i] = std::sqrt(Ginv(i, i)) * dinv[i] * impl_->units[i];
    else
      r.unidentified.push_back(impl_->names[static_cast<std::size_t>(i)]);
  }
  return r;
}

InformationReport InformationModel::score(const TrajectorySamples& s) {
  const FrictionStates st = friction_states(s.t, s.dq, impl_->options);
  InformationReport r = report(information(s.q, s.dq, s.ddq, st));
  if (impl_->set.friction) r.breakaways = st.breakaways;
  r.samples = s.size();
  return r;
}

InformationReport InformationModel::score(const Log& log, double smooth) {
  const Eigen::Index K = static_cast<Eigen::Index>(log.n_samples());
  TrajectorySamples s{Eigen::Map<const Eigen::VectorXd>(log.t.data(), K), log.q, log.dq,
                      Eigen::MatrixXd::Zero(log.n_joints, K)};
  for (Eigen::Index k = 0; k < K; ++k) {
    Eigen::Index a = k, b = k;
    while (a > 0 &&
           log.t[static_cast<std::size_t>(k)] - log.t[static_cast<std::size_t>(a)] < smooth)
      --a;
    while (b + 1 < K &&
           log.t[static_cast<std::size_t>(b)] - log.t[static_cast<std::size_t>(k)] < smooth)
      ++b;
    if (b > a)
      s.ddq.col(k) = (log.dq.col(b) - log.dq.col(a)) /
                     (log.t[static_cast<std::size_t>(b)] - log.t[static_cast<std::size_t>(a)]);
  }
  return score(s);
}

}  // namespace ident::excite
