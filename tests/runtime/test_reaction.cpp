// The reaction reference generators against their closed forms (1-DoF plants where a law has
// dynamics), their latching and fault handling, construction errors, and no allocation per cycle.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "../support/alloc_counter.hpp"
#include "ident/runtime/reaction.hpp"

using namespace ident::runtime;
using Eigen::VectorXd;

namespace {

VectorXd v1(double x) { return VectorXd::Constant(1, x); }

std::string error_of(int n, const ReactionParams& p) {
  try {
    Reaction r(n, p);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("reaction parameters are checked at construction with messages naming mode and parameter",
          "[runtime][reaction]") {
  ReactionParams p;
  p.mode = ReactionMode::kDamper;
  CHECK(error_of(6, p) == "reaction damper: damping: required (1 or 6 values)");
  p.damping = VectorXd::Constant(3, 1.0);
  CHECK(error_of(6, p) == "reaction damper: damping: expected 1 or 6 values, got 3");
  p.damping = v1(-2.0);
  CHECK(error_of(6, p) == "reaction damper: damping[0]: must be finite and > 0, got -2");
  p.damping = VectorXd::Constant(6, 5.0);
  p.damping[4] = std::numeric_limits<double>::quiet_NaN();
  CHECK(error_of(6, p) == "reaction damper: damping[4]: must be finite and > 0, got nan");
  p.damping = v1(5.0);
  CHECK(error_of(6, p).empty());
  CHECK(error_of(0, p) == "reaction damper: the robot needs at least one joint, got 0");

  ReactionParams w;
  w.mode = ReactionMode::kWithdraw;
  w.withdraw_time = 0.0;
  CHECK(error_of(2, w) == "reaction withdraw: withdraw_time: must be finite and > 0 s, got 0");
  ReactionParams s;
  s.mode = ReactionMode::kStop;
  s.stop_gain_scale = 0.5;
  CHECK(error_of(2, s) == "reaction stop: stop_gain_scale: must be finite and >= 1, got 0.5");
  ReactionParams sd;
  sd.mode = ReactionMode::kSpringDamper;
  sd.damping = v1(0.0);  // an undamped spring is allowed (oscillation) ...
  CHECK(error_of(2, sd) == "reaction spring-damper: stiffness: required (1 or 2 values)");
  sd.stiffness = v1(10.0);
  CHECK(error_of(2, sd).empty());
  ReactionParams a;
  a.mode = ReactionMode::kAdmittance;
  a.admittance_gain = v1(0.1);
  a.max_velocity = v1(0.0);
  CHECK(error_of(2, a) == "reaction admittance: max_velocity[0]: must be finite and > 0, got 0");

  for (const char* name :
       {"none", "stop", "withdraw", "reflex", "float", "damper", "spring-damper", "admittance"}) {
    const auto m = parse_reaction_mode(name);
    REQUIRE(m);
    CHECK(std::string(reaction_mode_name(*m)) == name);
  }
  CHECK(!parse_reaction_mode("brake"));
  CHECK_THROWS_AS(default_reaction_params(ReactionMode::kDamper, VectorXd::Constant(2, 0.0)),
                  std::invalid_argument);
}

TEST_CASE("a reaction latches on the first collision and stays until reset, none never acts",
          "[runtime][reaction]") {
  ReactionParams p;
  p.mode = ReactionMode::kFloat;
  Reaction r(2, p);
  const VectorXd q(VectorXd::Constant(2, 0.3)), z(VectorXd::Zero(2)), g(VectorXd::Constant(2, 4.0));
  CHECK(r.update(0.000, false, q, z, z, g, z).kind == ReactionKind::kNone);
  const auto& o = r.update(0.001, true, q, z, z, g, z);
  CHECK(o.active);
  CHECK(o.kind == ReactionKind::kTorque);
  CHECK(o.t_trigger == 0.001);
  CHECK(o.tau == g);
  CHECK(r.update(0.002, false, q, z, z, g, z).active);
  r.reset();
  CHECK(!r.output().active);
  CHECK(r.update(0.003, false, q, z, z, g, z).kind == ReactionKind::kNone);

  Reaction none(2, ReactionParams{});
  CHECK(none.update(0.0, true, q, z, z, g, z).kind == ReactionKind::kNone);
  CHECK(!none.output().active);
}

TEST_CASE("stop holds the detection pose whatever the arm does after it",
          "[runtime][reaction][stop]") {
  ReactionParams p;
  p.mode = ReactionMode::kStop;
  p.stop_gain_scale = 2.0;
  Reaction r(3, p);
  VectorXd q(3), dq(3), res(3);
  q << 0.1, -0.2, 0.3;
  dq << 0.5, 0.5, -0.5;
  res << 10, -20, 5;
  const VectorXd g = VectorXd::Zero(3), f = VectorXd::Zero(3);
  const VectorXd q_det = q;
  r.update(1.0, true, q, dq, res, g, f);
  for (int k = 1; k <= 100; ++k) {
    q += 1e-3 * dq;
    const auto& o = r.update(1.0 + 1e-3 * k, k % 2 == 0, q, dq, res * k, g, f);
    REQUIRE(o.kind == ReactionKind::kReference);
    CHECK(o.q_ref == q_det);
    CHECK(o.dq_ref.isZero());
    CHECK(o.ddq_ref.isZero());
    CHECK(o.gain_scale == 2.0);
  }
}

TEST_CASE("admittance: a constant residual gives the constant velocity -K_a r, integrated exactly",
          "[runtime][reaction][admittance]") {
  ReactionParams p;
  p.mode = ReactionMode::kAdmittance;
  VectorXd ka(2);
  ka << 0.02, 0.5;
  p.admittance_gain = ka;
  p.max_velocity = v1(1.0);
  Reaction r(2, p);
  VectorXd q(2), res(2);
  q << 0.4, -1.0;
  res << 30.0, -5.0;  // joint 2: -K_a r = 2.5 rad/s, beyond the limit
  const VectorXd z = VectorXd::Zero(2);
  const double t0 = 2.0, h = 1e-3;
  r.update(t0, true, q, z, res, z, z);
  for (int k = 1; k <= 500; ++k) {
    const double t = t0 + h * k;
    const auto& o = r.update(t, false, q, z, res, z, z);
    REQUIRE(o.kind == ReactionKind::kReference);
    CHECK(o.dq_ref[0] == Approx(-0.02 * 30.0).epsilon(1e-14));
    CHECK(o.dq_ref[1] == 1.0);
    // q_ref(t) = q_d + dq_ref (t - t_d): exact for the forward sum of a constant, to rounding.
    CHECK(o.q_ref[0] == Approx(0.4 - 0.6 * (t - t0)).margin(1e-12));
    CHECK(o.q_ref[1] == Approx(-1.0 + 1.0 * (t - t0)).margin(1e-12));
  }
  // The reference stops where the residual vanishes (the contact is gone).
  const VectorXd q_stop = r.output().q_ref + h * r.output().dq_ref;
  r.update(t0 + 0.501, false, q, z, z, z, z);
  CHECK(r.output().dq_ref.isZero());
  CHECK(r.update(t0 + 0.502, false, q, z, z, z, z).q_ref.isApprox(q_stop, 1e-15));
}

TEST_CASE("damper on a 1-DoF mass: the velocity decays as exp(-D t / M)",
          "[runtime][reaction][damper]") {
  // Plant: M v' = tau - g_true with the command held over each step (zero-order hold), so
  // v_{k+1} = v_k + h (tau_k - g) / M exactly; with tau = g - D v: v_k = (1 - D h / M)^k v_0.
  const double M = 2.0, D = 40.0, h = 1e-3, grav = 7.5;
  ReactionParams p;
  p.mode = ReactionMode::kDamper;
  p.damping = v1(D);
  Reaction r(1, p);
  double q = 0.0, v = 1.2;
  const double v0 = v;
  const VectorXd g = v1(grav), z = v1(0.0);
  const int steps = 100;  // t = 0.1 s = 2 time constants M/D
  for (int k = 0; k <= steps; ++k) {
    const auto& o = r.update(h * k, true, v1(q), v1(v), v1(0.0), g, z);
    REQUIRE(o.kind == ReactionKind::kTorque);
    CHECK(o.tau[0] == Approx(grav - D * v).epsilon(1e-14));
    CHECK(v == Approx(v0 * std::pow(1.0 - D * h / M, k)).epsilon(1e-12));
    if (k == steps) break;
    q += h * v;
    v += h * (o.tau[0] - grav) / M;
  }
  // Against the continuous law: |ln(1 - x) + x| <= x^2 per step for x = D h / M <= 1/2.
  const double x = D * h / M;
  CHECK(std::abs(std::log(v / v0) + D * steps * h / M) <= steps * x * x);
  CHECK(v / v0 == Approx(std::exp(-D * steps * h / M)).epsilon(steps * x * x));
}

TEST_CASE(
    "spring-damper on a 1-DoF mass oscillates about the detection pose as the damped oscillator",
    "[runtime][reaction][spring-damper]") {
  // M q'' + D q' + K (q - q_d) = 0 from q = q_d, q' = v0:
  //   q(t) = q_d + v0/wd e^{-zeta wn t} sin(wd t),  wn = sqrt(K/M), zeta = D / (2 sqrt(K M)).
  // Integrated with the command held over h = 1e-5 s (semi-implicit Euler): error O(wn h) relative.
  const double M = 1.5, K = 600.0, D = 6.0, h = 1e-5, q_d = 0.7, v0 = 0.4;
  const double wn = std::sqrt(K / M), zeta = D / (2.0 * std::sqrt(K * M)),
               wd = wn * std::sqrt(1.0 - zeta * zeta);
  ReactionParams p;
  p.mode = ReactionMode::kSpringDamper;
  p.stiffness = v1(K);
  p.damping = v1(D);
  Reaction r(1, p);
  double q = q_d, v = v0, worst = 0.0;
  const VectorXd z = v1(0.0);
  const int steps = static_cast<int>(1.0 / h);  // ~3 periods
  for (int k = 0; k < steps; ++k) {
    const double t = h * k;
    const auto& o = r.update(t, true, v1(q), v1(v), z, z, z);
    const double exact = q_d + v0 / wd * std::exp(-zeta * wn * t) * std::sin(wd * t);
    worst = std::max(worst, std::abs(q - exact));
    v += h * o.tau[0] / M;
    q += h * v;
  }
  CHECK(r.output().q_detect[0] == q_d);
  CHECK(worst < 5.0 * wn * h * v0 / wn);  // amplitude v0/wn, relative error a few wn h
}

TEST_CASE("reflex, float and withdraw follow their formulas", "[runtime][reaction]") {
  VectorXd q(2), dq(2), res(2), g(2), f(2);
  q << 0.1, 0.2;
  dq << 0.3, -0.4;
  res << 12.0, -30.0;
  g << 5.0, -2.0;
  f << 1.5, -0.5;
  {
    ReactionParams p;
    p.mode = ReactionMode::kReflex;
    p.reflex_gain = v1(2.0);
    p.friction_compensation = true;
    Reaction r(2, p);
    const auto& o = r.update(0.0, true, q, dq, res, g, f);
    CHECK(o.tau.isApprox(g + f - 2.0 * res));
  }
  {
    ReactionParams p;
    p.mode = ReactionMode::kFloat;
    Reaction r(2, p);  // friction compensation off by default
    CHECK(r.update(0.0, true, q, dq, res, g, f).tau == g);
  }
  {
    ReactionParams p;
    p.mode = ReactionMode::kWithdraw;
    p.withdraw_distance = 0.2;
    p.withdraw_time = 0.4;
    Reaction r(2, p);
    r.update(1.0, true, q, dq, res, g, f);
    // Direction: against r, the largest joint moving by L: w = (-12, 30) / 30.
    const VectorXd w = -res / 30.0;
    const double h = 1e-4;
    // dq_ref is the derivative of q_ref: the trapezoid over one step agrees to h^3/12 max|q'''|,
    // with q''' = L (pi/T)^3 / 2 sin(.) w at most.
    const double tol = h * h * h / 12.0 * 0.2 * std::pow(M_PI / 0.4, 3) / 2.0 + 1e-15;
    double worst = 0.0;
    for (int k = 1; k <= 6000; ++k) {
      const double t = 1.0 + h * k;
      const VectorXd q_before = r.output().q_ref, dq_before = r.output().dq_ref;
      const auto& o = r.update(t, false, q, dq, VectorXd::Zero(2), g, f);
      const double s = t - 1.0 < 0.4 ? 0.5 * (1.0 - std::cos(M_PI * (t - 1.0) / 0.4)) : 1.0;
      CHECK(o.q_ref.isApprox(q + s * 0.2 * w, 1e-12));
      worst = std::max(
          worst, ((o.q_ref - q_before) - 0.5 * h * (o.dq_ref + dq_before)).cwiseAbs().maxCoeff());
    }
    CHECK(worst <= tol);
    CHECK(r.output().q_ref.isApprox(q + 0.2 * w, 1e-15));
    CHECK(r.output().dq_ref.isZero());
  }
}

TEST_CASE("non-finite inputs are flagged: r as zero, a bad state holds the last command",
          "[runtime][reaction][faults]") {
  ReactionParams p;
  p.mode = ReactionMode::kReflex;
  p.reflex_gain = v1(1.0);
  Reaction r(2, p);
  const VectorXd q = VectorXd::Zero(2), g = VectorXd::Constant(2, 3.0), z = VectorXd::Zero(2);
  VectorXd res(2);
  res << 10.0, std::numeric_limits<double>::quiet_NaN();
  const auto& o = r.update(0.0, true, q, z, res, g, z);
  CHECK(o.faults == kReactionFaultResidual);
  CHECK(o.tau[0] == 3.0 - 10.0);
  CHECK(o.tau[1] == 3.0);
  const VectorXd last = o.tau;
  VectorXd bad_q = q;
  bad_q[0] = std::numeric_limits<double>::infinity();
  CHECK(r.update(0.001, false, bad_q, z, z, g, z).faults == kReactionFaultState);
  CHECK(r.output().tau == last);
  CHECK(r.update(0.002, false, q, z, z, g, z).faults == kReactionFaultNone);
  CHECK(r.update(0.0015, false, q, z, z, g, z).faults == kReactionFaultState);  // time went back
  CHECK(r.update(0.003, false, VectorXd::Zero(3), z, z, g, z).faults == kReactionFaultSize);
}

TEST_CASE("Reaction::update allocates nothing and throws nothing per cycle, in every mode",
          "[runtime][reaction][alloc]") {
  const int n = 7;
  const VectorXd inertia = VectorXd::LinSpaced(n, 0.5, 3.0);
  VectorXd q = VectorXd::Constant(n, 0.1), dq = VectorXd::Constant(n, 0.2),
           res = VectorXd::LinSpaced(n, -5.0, 9.0);
  const VectorXd g = VectorXd::Constant(n, 1.0), f = VectorXd::Constant(n, 0.5);
  using CRef = Eigen::Ref<const VectorXd>;
  static_assert(
      noexcept(std::declval<Reaction&>().update(
          0.0, true, std::declval<const CRef&>(), std::declval<const CRef&>(),
          std::declval<const CRef&>(), std::declval<const CRef&>(), std::declval<const CRef&>())),
      "update must be noexcept");
  for (const char* name :
       {"none", "stop", "withdraw", "reflex", "float", "damper", "spring-damper", "admittance"}) {
    ReactionParams p = default_reaction_params(*parse_reaction_mode(name), inertia);
    p.friction_compensation = true;
    Reaction r(n, p);
    const VectorXd nan = VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
    std::size_t allocations = 0;
    {
      ident::test::AllocationCounter counter;
      for (int k = 0; k < 2000; ++k) {
        q += 1e-3 * dq;
        const auto& o = r.update(1e-3 * k, k >= 10, q, dq, res, g, f);
        (void)o;
      }
      r.update(3.0, false, q, dq, nan, g, f);  // faulty cycles too
      r.update(1.0, false, q, dq, res, g, f);
      allocations = counter.count();
    }
    INFO(name);
    CHECK(allocations == 0);
  }
}
