// Excitation design with NLopt (design.hpp). NLopt is used in this file only.

#include "ident/excite/design.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <random>

#include "ident/core/error.hpp"
#include "ident/model/dynamics.hpp"

namespace ident::excite {

namespace {

constexpr double kStep = 1e-6;  // forward-difference step in q (rad) and q' (rad/s)

// One period on a grid: the objective, the constraints and their gradients.
class Problem {
 public:
  Problem(const RobotModel& model, const Limits& limits, InformationModel& info,
          const FourierTrajectory& shape, int grid, double weight, Eigen::MatrixXd F_section,
          double tighten)
      : model_(model),
        L_(limits),
        info_(info),
        n_(model.dof()),
        m_(fourier_free_count(shape.harmonics())),
        K_(grid),
        w_(weight),
        F_section_(std::move(F_section)),
        ws_(model) {
    Eigen::VectorXd t(K_);
    for (int k = 0; k < K_; ++k) t[k] = k / (K_ * shape.base_frequency);
    B_ = fourier_basis(shape.base_frequency, shape.harmonics(), t);
    mid_ = 0.5 * (L_.lower + L_.upper);
    half_ = (tighten * 0.5 * (L_.upper - L_.lower)).cwiseMax((L_.start - mid_).cwiseAbs() * 1.0001);
    vel_ = tighten * L_.velocity;
    acc_ = tighten * L_.acceleration;
    tau_ = tighten * L_.torque;
    p_ = info_.columns();
    Y_.resize(n_, p_);
    Yp_.resize(n_, p_);
    region_.assign(static_cast<std::size_t>(n_), Region::kSlip);
    hold_.assign(static_cast<std::size_t>(n_), 0.0);
    q_.resize(n_, K_);
    dq_.resize(n_, K_);
    ddq_.resize(n_, K_);
  }

  [[nodiscard]] int variables() const { return n_ * m_; }
  [[nodiscard]] int samples_constraints() const { return 8 * n_ * K_; }
  [[nodiscard]] int constraints() const { return samples_constraints(); }
  int evaluations = 0;
  std::function<void(double)> on_evaluation;

  void states(const double* x) {
    const Eigen::Map<const Eigen::MatrixXd> X(x, m_, n_);  // column j = joint j's coefficients
    q_ = (B_.Q * X).transpose();
    q_.colwise() += L_.start;
    dq_ = (B_.D * X).transpose();
    ddq_ = (B_.A * X).transpose();
  }

  void regions_at(Eigen::Index k) {
    for (int j = 0; j < n_; ++j) {
      const bool slip = std::abs(dq_(j, k)) >= info_.options().deadband;
      region_[static_cast<std::size_t>(j)] = slip ? Region::kSlip : Region::kStick;
    }
  }

  // log det(w F_grid + F_section) and its gradient.
  double objective(const double* x, double* grad) {
    ++evaluations;
    states(x);
    Ys_.resize(K_);
    Eigen::MatrixXd F = F_section_;
    for (int k = 0; k < K_; ++k) {
      regions_at(k);
      info_.regressor(q_.col(k), dq_.col(k), ddq_.col(k), region_.data(), hold_.data(), Y_);
      Ys_[static_cast<std::size_t>(k)] = Y_;
      F.noalias() += w_ * Y_.transpose() * Y_;
    }
    F.diagonal().array() += 1e-9 * F.trace() / p_ + 1e-300;
    Eigen::LLT<Eigen::MatrixXd> llt(F);
    if (llt.info() != Eigen::Success) {
      if (grad) std::fill(grad, grad + variables(), 0.0);
      return -1e6;
    }
    const Eigen::MatrixXd Fl = llt.matrixL();
    const double value = 2.0 * Fl.diagonal().array().log().sum();
    if (on_evaluation) on_evaluation(value);
    if (!grad) return value;
    std::fill(grad, grad + variables(), 0.0);
    const Eigen::MatrixXd Finv = llt.solve(Eigen::MatrixXd::Identity(p_, p_));
    Eigen::VectorXd q(n_), dq(n_), ddq(n_);
    for (int k = 0; k < K_; ++k) {
      regions_at(k);
      const Eigen::MatrixXd& Y0 = Ys_[static_cast<std::size_t>(k)];
      const Eigen::MatrixXd G = 2.0 * w_ * Y0 * Finv;
      q = q_.col(k);
      dq = dq_.col(k);
      ddq = ddq_.col(k);
      for (int j = 0; j < n_; ++j) {
        q[j] += kStep;
        info_.regressor(q, dq, ddq, region_.data(), hold_.data(), Yp_);
        q[j] = q_(j, k);
        const double sq = ((Yp_ - Y0).array() * G.array()).sum() / kStep;
        dq[j] += kStep;
        info_.regressor(q, dq, ddq, region_.data(), hold_.data(), Yp_);
        dq[j] = dq_(j, k);
        const double sd = ((Yp_ - Y0).array() * G.array()).sum() / kStep;
        ddq[j] += 1.0;  // Ybar is linear in q'': exact
        info_.regressor(q, dq, ddq, region_.data(), hold_.data(), Yp_);
        ddq[j] = ddq_(j, k);
        const double sa = ((Yp_ - Y0).array() * G.array()).sum();
        for (int i = 0; i < m_; ++i)
          grad[j * m_ + i] += sq * B_.Q(k, i) + sd * B_.D(k, i) + sa * B_.A(k, i);
      }
    }
    return value;
  }

  Eigen::VectorXd torque(const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                         const Eigen::VectorXd& ddq) {
    compute_mass_matrix(model_, ws_, q);
    compute_gravity(model_, ws_, q);
    compute_coriolis(model_, ws_, q, dq);
    return ws_.M * ddq + ws_.c + ws_.g;
  }

  // Constraint c = 8 (k n + j) + 2 kind + side, kind {0 position, 1 velocity, 2 acceleration,
  // 3 torque}, side 0: value/limit - 1 <= 0, side 1: -value/limit - 1 <= 0. Both sides are
  // linear in the coefficients (the torque nearly so), so that SLSQP's linearization is exact:
  // a squared ratio's underestimates far from the limit, and an aggregate (KS) of the samples
  // follows only the largest one; both let the first steps go far outside.
  void constraint_values(const double* x, double* c, double* grad) {
    sample_constraints(x, c, grad);
  }

  void sample_constraints(const double* x, double* c, double* grad) {
    states(x);
    const int nx = variables();
    if (grad) std::fill(grad, grad + static_cast<std::size_t>(samples_constraints()) * nx, 0.0);
    Eigen::VectorXd q(n_), dq(n_), ddq(n_);
    Eigen::MatrixXd Tq(n_, n_), Td(n_, n_);
    for (int k = 0; k < K_; ++k) {
      q = q_.col(k);
      dq = dq_.col(k);
      ddq = ddq_.col(k);
      const Eigen::VectorXd tau0 = torque(q, dq, ddq);
      const Eigen::MatrixXd M = ws_.M;
      if (grad) {
        for (int j = 0; j < n_; ++j) {
          q[j] += kStep;
          Tq.col(j) = (torque(q, dq, ddq) - tau0) / kStep;
          q[j] = q_(j, k);
          dq[j] += kStep;
          Td.col(j) = (torque(q, dq, ddq) - tau0) / kStep;
          dq[j] = dq_(j, k);
        }
      }
      for (int j = 0; j < n_; ++j) {
        const int base = 8 * (k * n_ + j);
        const double rp = (q_(j, k) - mid_[j]) / half_[j], rv = dq_(j, k) / vel_[j];
        const double ra = ddq_(j, k) / acc_[j];
        const bool has_tau = std::isfinite(tau_[j]);
        const double rt = has_tau ? tau0[j] / tau_[j] : 0.0;
        const double r[4] = {rp, rv, ra, rt};
        for (int kind = 0; kind < 4; ++kind) {
          c[base + 2 * kind] = r[kind] - 1.0;
          c[base + 2 * kind + 1] = -r[kind] - 1.0;
        }
        if (!grad) continue;
        double* g0 = grad + static_cast<std::size_t>(base) * nx;
        for (int i = 0; i < m_; ++i) {
          g0[j * m_ + i] = B_.Q(k, i) / half_[j];
          g0[2 * nx + j * m_ + i] = B_.D(k, i) / vel_[j];
          g0[4 * nx + j * m_ + i] = B_.A(k, i) / acc_[j];
        }
        if (has_tau) {
          double* gt = g0 + 6 * nx;
          const double f = 1.0 / tau_[j];
          for (int jj = 0; jj < n_; ++jj)
            for (int i = 0; i < m_; ++i)
              gt[jj * m_ + i] =
                  f * (Tq(j, jj) * B_.Q(k, i) + Td(j, jj) * B_.D(k, i) + M(j, jj) * B_.A(k, i));
        }
        for (int kind = 0; kind < 4; ++kind)  // the lower side: the negated gradient
          for (int i = 0; i < nx; ++i) g0[(2 * kind + 1) * nx + i] = -g0[2 * kind * nx + i];
      }
    }
  }

  // Largest sample constraint value (<= 0: feasible on the grid).
  double violation(const std::vector<double>& x) {
    std::vector<double> c(static_cast<std::size_t>(samples_constraints()));
    sample_constraints(x.data(), c.data(), nullptr);
    return *std::max_element(c.begin(), c.end());
  }

  // Largest ratio of the LINEAR limits (position about mid, velocity, acceleration) at x.
  double linear_ratio(const std::vector<double>& x) {
    states(x.data());
    double r = 0.0;
    for (int k = 0; k < K_; ++k)
      for (int j = 0; j < n_; ++j)
        r = std::max({r, std::abs(q_(j, k) - mid_[j]) / half_[j], std::abs(dq_(j, k)) / vel_[j],
                      std::abs(ddq_(j, k)) / acc_[j]});
    return r;
  }

 private:
  const RobotModel& model_;
  const Limits& L_;
  InformationModel& info_;
  int n_, m_, K_, p_ = 0;
  double w_;
  Eigen::MatrixXd F_section_;
  DynamicsWorkspace ws_;
  FourierBasis B_;
  Eigen::VectorXd mid_, half_, vel_, acc_, tau_;
  Eigen::MatrixXd q_, dq_, ddq_, Y_, Yp_;
  std::vector<Eigen::MatrixXd> Ys_;
  std::vector<Region> region_;
  std::vector<double> hold_;
};

double objective_cb(unsigned, const double* x, double* grad, void* data) {
  return static_cast<Problem*>(data)->objective(x, grad);
}
void constraints_cb(unsigned, double* c, unsigned, const double* x, double* grad, void* data) {
  static_cast<Problem*>(data)->constraint_values(x, c, grad);
}

// The information of the samples from `first` on.
Eigen::MatrixXd information_from(InformationModel& info, const TrajectorySamples& s,
                                 Eigen::Index first) {
  const FrictionStates st = friction_states(s.t, s.dq, info.options());
  const Eigen::Index K = s.size() - first, n = s.q.rows();
  FrictionStates tail;
  tail.region.assign(st.region.begin() + first * n, st.region.end());
  tail.hold = st.hold.rightCols(K);
  return info.information(s.q.rightCols(K), s.dq.rightCols(K), s.ddq.rightCols(K), tail);
}

Excitation make_excitation(const Limits& L, int harmonics, double f, int periods,
                           const std::vector<RestToMotionMove>& moves, double duration) {
  Excitation e;
  e.fourier.base_frequency = f;
  e.fourier.start = L.start;
  e.fourier.a = Eigen::MatrixXd::Zero(L.start.size(), harmonics);
  e.fourier.b = e.fourier.a;
  e.periods = periods;
  e.moves = moves;
  e.duration = duration;
  return e;
}

// The steps of design_excitation, in the order it calls them.

/// The rest-to-motion section of friction: its length (s) and the scale of its moves.
struct Section {
  double seconds = 0.0;
  double scale = 1.0;
};

/// Step 1: shrinks the rest-to-motion moves until they fit in 40 % of the duration and, followed
/// by a still Fourier part, within the limits. @throws InputError when 40 shrinks do not suffice.
Section plan_section(const RobotModel& model, const Limits& L, const DesignOptions& o,
                     std::vector<std::string>& notes) {
  Section sec;
  for (int it = 0; it < 40; ++it) {
    double end = 0.0;
    static_cast<void>(plan_rest_to_motion(L.start, L.lower, L.upper, L.velocity, L.acceleration,
                                          0.0, o.rest, o.rest_pairs, sec.scale, &end));
    sec.seconds = end;
    const double fourier_time = o.duration - sec.seconds;
    bool ok = sec.seconds <= 0.4 * o.duration;
    if (ok) {
      const Excitation e =
          make_excitation(L, o.harmonics, 1.0 / fourier_time, 1,
                          plan_rest_to_motion(L.start, L.lower, L.upper, L.velocity, L.acceleration,
                                              fourier_time, o.rest, o.rest_pairs, sec.scale, &end),
                          o.duration);
      ok = check_limits(model, L, sample(e, o.rate)).ok();
    }
    if (ok) break;
    sec.scale *= 0.85;
    if (it == 39)
      throw InputError(
          fmt::format("--duration: {:g} s cannot hold the rest-to-motion section of friction "
                      "({:g} s) within the limits",
                      o.duration, sec.seconds));
  }
  if (sec.scale < 1.0)
    notes.push_back(fmt::format("rest-to-motion moves scaled to {:.2f} of their plan", sec.scale));
  return sec;
}

/// The design's frame: the section's moves, then whole Fourier periods (coefficients zero).
struct Shape {
  Excitation excitation;
  int periods = 1;
  double frequency = 0.0;     ///< Hz, the Fourier base frequency
  Eigen::MatrixXd F_section;  ///< information of the section's samples (zero without one)
};

/// Step 2: whole Fourier periods in the time the section leaves, and the section's information.
Shape fourier_shape(const Limits& L, InformationModel& info, const DesignOptions& o, bool friction,
                    const Section& sec) {
  Shape sh;
  const double fourier_time = o.duration - sec.seconds;
  sh.periods = std::max(1, static_cast<int>(std::lround(fourier_time * o.base_frequency)));
  sh.frequency = sh.periods / fourier_time;
  std::vector<RestToMotionMove> moves;
  if (friction) {
    double end = 0.0;
    moves = plan_rest_to_motion(L.start, L.lower, L.upper, L.velocity, L.acceleration, fourier_time,
                                o.rest, o.rest_pairs, sec.scale, &end);
  }
  sh.excitation = make_excitation(L, o.harmonics, sh.frequency, sh.periods, moves, o.duration);
  sh.F_section = Eigen::MatrixXd::Zero(info.columns(), info.columns());
  if (friction) {
    const TrajectorySamples s = sample(sh.excitation, o.rate);
    Eigen::Index first = 0;
    while (first < s.size() && s.t[first] < fourier_time) ++first;
    sh.F_section = information_from(info, s, first);
  }
  return sh;
}

/// Step 3a: a random start (harmonic l's coefficients ~ N(0, 1/l^2)) scaled to 90 % of the
/// linear limits, then shrunk into the grid constraints; empty when it cannot be.
std::vector<double> random_start(Problem& prob, std::mt19937_64& rng,
                                 std::normal_distribution<double>& normal, int n, int harmonics) {
  const int nx = prob.variables(), m = fourier_free_count(harmonics);
  std::vector<double> x(static_cast<std::size_t>(nx));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < m; ++i) {
      const int l = i < harmonics - 1 ? i + 1 : i - harmonics + 3;  // harmonic of x_i
      x[static_cast<std::size_t>(j * m + i)] = normal(rng) / l;
    }
  const double r = prob.linear_ratio(x);
  double alpha = r > 0.0 ? 0.9 / r : 0.0;
  for (double& v : x) v *= alpha;
  for (int it = 0; it < 40 && prob.violation(x) > 0.0; ++it)
    for (double& v : x) v *= 0.85;
  if (prob.violation(x) > 0.0) return {};
  return x;
}

/// Step 3b: SLSQP from start x (start number s, 0-based); returns the end point, or x when the
/// end point is infeasible, and notes the start's outcome. `best` is the best value so far.
std::vector<double> optimize_start(Problem& prob, const std::vector<double>& x, double start_value,
                                   int s, double best, const DesignOptions& o,
                                   std::vector<std::string>& notes, double& value) {
  const int nx = prob.variables();
  nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(nx));
  opt.set_max_objective(objective_cb, &prob);
  opt.add_inequality_mconstraint(
      constraints_cb, &prob,
      std::vector<double>(static_cast<std::size_t>(prob.constraints()), 1e-4));
  opt.set_maxeval(o.max_evaluations);
  opt.set_ftol_rel(1e-6);
  opt.set_xtol_rel(1e-6);
  int evals = 0;
  prob.on_evaluation = [&](double v) {
    ++evals;
    if (o.progress)
      o.progress(fmt::format("excite: start {}/{}, evaluation {}/{}: log det {:.2f} (best {:.2f})",
                             s + 1, o.starts, evals, o.max_evaluations, v,
                             std::max(best, start_value)));
  };
  std::vector<double> x_opt = x;
  value = start_value;
  std::string outcome = "ok";
  try {
    opt.optimize(x_opt, value);
  } catch (const nlopt::roundoff_limited&) {
    outcome = "roundoff-limited";
  } catch (const nlopt::forced_stop&) {
    outcome = "stopped";
  } catch (const std::runtime_error& e) {
    outcome = e.what();
  }
  prob.on_evaluation = nullptr;
  const double violation = prob.violation(x_opt);
  if (violation > 1e-3) x_opt = x;  // infeasible end point: keep the start
  value = prob.objective(x_opt.data(), nullptr);
  notes.push_back(
      fmt::format("start {}: log det {:.2f} -> {:.2f} ({} evaluations, {}, "
                  "largest constraint {:.2g})",
                  s + 1, start_value, value, evals, outcome, violation));
  return x_opt;
}

/// The best optimized design and the best random start (the baseline it is compared with).
struct Starts {
  std::vector<double> best_x, best_random_x;
};

/// Step 3: multi-start SLSQP; fills the start and optimized criteria and the notes of res.
/// @throws InputError when no random start fits the limits.
Starts multi_start(Problem& prob, int n, const DesignOptions& o, DesignResult& res) {
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  nlopt::srand(o.seed);
  Starts st;
  double best = -std::numeric_limits<double>::infinity(), best_random = best;
  for (int s = 0; s < o.starts; ++s) {
    const std::vector<double> x = random_start(prob, rng, normal, n, o.harmonics);
    if (x.empty()) continue;
    const double start_value = prob.objective(x.data(), nullptr);
    res.start_criteria.push_back(start_value);
    if (start_value > best_random) {
      best_random = start_value;
      st.best_random_x = x;
    }
    double value = start_value;
    std::vector<double> x_opt = optimize_start(prob, x, start_value, s, best, o, res.notes, value);
    res.optimized_criteria.push_back(value);
    if (value > best) {
      best = value;
      st.best_x = std::move(x_opt);
    }
  }
  res.evaluations = prob.evaluations;
  if (st.best_x.empty())
    throw InputError("the limits admit no motion: no random start could be scaled into them");
  return st;
}

/// Step 4: the design with free coefficients x, sampled at the output rate and scaled down
/// (by 0.98 a step) until every row respects every limit; returns the number of steps.
int within_limits(const RobotModel& model, const Limits& L, const Excitation& shape,
                  const std::vector<double>& x, double rate, Excitation& e, LimitUse& use) {
  e = shape;
  Eigen::VectorXd xv =
      Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
  for (int it = 0; it < 200; ++it) {
    fourier_from_free(xv, e.fourier);
    use = check_limits(model, L, sample(e, rate));
    if (use.ok()) return it;
    xv *= 0.98;
  }
  throw InputError("the design could not be brought within the limits: " + use.first_violation());
}

}  // namespace

ProblemEvaluation evaluate_design_problem(const RobotModel& model, const Limits& limits,
                                          InformationModel& info, const FourierTrajectory& shape,
                                          int grid, double tighten, const Eigen::VectorXd& x) {
  const int p = info.columns();
  Problem prob(model, limits, info, shape, grid, 1.0, Eigen::MatrixXd::Zero(p, p), tighten);
  if (x.size() != prob.variables())
    throw_size_mismatch("evaluate_design_problem x", static_cast<std::size_t>(prob.variables()),
                        static_cast<std::size_t>(x.size()));
  ProblemEvaluation e;
  e.gradient.resize(x.size());
  e.value = prob.objective(x.data(), e.gradient.data());
  e.constraints.resize(prob.constraints());
  // NLopt's layout: row i (constraint) contiguous, i.e. a row-major m×nx matrix.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> J(prob.constraints(),
                                                                           x.size());
  prob.constraint_values(x.data(), e.constraints.data(), J.data());
  e.jacobian = J;
  return e;
}

DesignResult design_excitation(const RobotModel& model, const Limits& L, InformationModel& info,
                               const DesignOptions& o) {
  const auto t_begin = std::chrono::steady_clock::now();
  DesignResult res;
  const int n = model.dof();
  if (o.harmonics < 2)
    throw InputError(fmt::format("--harmonics: at least 2, got {}", o.harmonics));
  if (!(o.duration > 0.0) || !(o.base_frequency > 0.0) || !(o.rate > 0.0))
    throw InputError("--duration, --base-frequency and --rate must be > 0");

  // 1. The rest-to-motion section (friction), shrunk into the limits and 40 % of the duration.
  const bool friction = info.set().friction;
  const Section section = friction ? plan_section(model, L, o, res.notes) : Section{};

  // 2. Whole Fourier periods in the rest of the time.
  const Shape shape = fourier_shape(L, info, o, friction, section);

  // 3. Multi-start SLSQP.
  const double weight = shape.periods * o.rate / (shape.frequency * o.grid);
  Problem prob(model, L, info, shape.excitation.fourier, o.grid, weight, shape.F_section,
               o.tighten);
  const Starts starts = multi_start(prob, n, o, res);

  // 4. Sample at the output rate; scale down until every row respects every limit.
  const int shrink =
      within_limits(model, L, shape.excitation, starts.best_x, o.rate, res.trajectory, res.use);
  if (shrink > 0)
    res.notes.push_back(
        fmt::format("coefficients scaled by {:.3f} so that every row respects every limit",
                    std::pow(0.98, shrink)));
  LimitUse random_use;
  within_limits(model, L, shape.excitation, starts.best_random_x, o.rate, res.random, random_use);
  res.report = info.score(sample(res.trajectory, o.rate));
  res.random_report = info.score(sample(res.random, o.rate));
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
  return res;
}

}  // namespace ident::excite
