// Dynamics checked against physics: closed forms, identities, conservation, finite differences.
// None of these compares the code with itself: KDL's M, g, C dq are checked against our own
// spatial recursion (p, C^T dq, energies) through identities that hold only if both are right.

#include <catch2/catch.hpp>

#include <Eigen/Eigenvalues>
#include <fstream>
#include <random>
#include <sstream>

#include "../support/alloc_counter.hpp"
#include "../support/paths.hpp"
#include "ident/model/dynamics.hpp"
#include "ident/model/robot_model.hpp"

using namespace ident;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

struct State {
  VectorXd q, dq;
};

std::vector<State> random_states(const RobotModel& model, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-3.0, 3.0), vel(-2.0, 2.0);
  std::vector<State> out;
  for (int i = 0; i < count; ++i) {
    State s{VectorXd(model.dof()), VectorXd(model.dof())};
    for (int j = 0; j < model.dof(); ++j) {
      s.q[j] = pos(rng);
      s.dq[j] = vel(rng);
    }
    out.push_back(s);
  }
  return out;
}

double kinetic_of(const RobotModel& model, DynamicsWorkspace& ws, const VectorXd& q,
                  const VectorXd& dq) {
  compute_momentum_terms(model, ws, q, dq);
  return ws.kinetic;
}
double potential_of(const RobotModel& model, DynamicsWorkspace& ws, const VectorXd& q) {
  compute_momentum_terms(model, ws, q, VectorXd::Zero(q.size()));
  return ws.potential;
}

}  // namespace

TEST_CASE("planar2 matches the closed-form two-link dynamics", "[model][dynamics]") {
  const RobotModel model = RobotModel::load(test::source_path("models/planar2/robot.yaml"));
  REQUIRE(model.dof() == 2);
  DynamicsWorkspace ws(model);
  // Parameters of models/planar2 (README there): rods l1 = 1, m1 = 2, l2 = 0.8, m2 = 1.5, CoMs at
  // mid-length, I about the CoM m l^2/12 (as written in the URDF), armature 0.05 on joint 1.
  const double l1 = 1.0, m1 = 2.0, m2 = 1.5, lc1 = 0.5, lc2 = 0.4, I1 = 0.166666666666667,
               I2 = 0.08, a1 = 0.05, g0 = 9.81;
  for (const auto& s : random_states(model, 50, 7)) {
    const double c1 = std::cos(s.q[0]), c2 = std::cos(s.q[1]), s2 = std::sin(s.q[1]),
                 c12 = std::cos(s.q[0] + s.q[1]);
    const double s1 = std::sin(s.q[0]), s12 = std::sin(s.q[0] + s.q[1]);
    const double d1 = s.dq[0], d2 = s.dq[1], h = m2 * l1 * lc2;
    MatrixXd M(2, 2);
    M(0, 0) = I1 + m1 * lc1 * lc1 + I2 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2) + a1;
    M(0, 1) = M(1, 0) = I2 + m2 * (lc2 * lc2 + l1 * lc2 * c2);
    M(1, 1) = I2 + m2 * lc2 * lc2;
    const VectorXd c =
        (VectorXd(2) << -h * s2 * (2 * d1 * d2 + d2 * d2), h * s2 * d1 * d1).finished();
    // Positive q turns the arm down (rotation about +y): U = -g0 [m1 lc1 s1 + m2 (l1 s1 + lc2
    // s12)].
    const VectorXd g =
        (VectorXd(2) << -g0 * ((m1 * lc1 + m2 * l1) * c1 + m2 * lc2 * c12), -g0 * m2 * lc2 * c12)
            .finished();
    const VectorXd ct = (VectorXd(2) << 0.0, -h * s2 * d1 * (d1 + d2)).finished();
    const double U = -g0 * (m1 * lc1 * s1 + m2 * (l1 * s1 + lc2 * s12));

    compute_dynamics(model, ws, s.q, s.dq);
    // Both sides are a few dozen double operations on O(1) numbers: agreement to ~1e-15 relative;
    // 1e-12 leaves room for the URDF's 15-digit inertia and the KDL frame products.
    CHECK((ws.M - M).norm() <= 1e-12 * M.norm());
    CHECK((ws.c - c).norm() <= 1e-12 * (1.0 + c.norm()));
    CHECK((ws.g - g).norm() <= 1e-12 * g.norm());
    CHECK((ws.ct - ct).norm() <= 1e-12 * (1.0 + ct.norm()));
    CHECK((ws.p - M * s.dq).norm() <= 1e-12 * (1.0 + (M * s.dq).norm()));
    CHECK(ws.kinetic == Approx(0.5 * s.dq.dot(M * s.dq)).epsilon(1e-12));
    CHECK(ws.potential == Approx(U).margin(1e-12));
  }
}

TEST_CASE("identities on every model: M SPD, p = M dq, T = 1/2 dq'M dq, M' dq = C dq + C^T dq",
          "[model][dynamics]") {
  for (const auto& path : test::all_robot_yamls()) {
    INFO(path);
    const RobotModel model = RobotModel::load(path);
    DynamicsWorkspace ws(model);
    for (const auto& s : random_states(model, 25, 11)) {
      compute_dynamics(model, ws, s.q, s.dq);
      const MatrixXd M = ws.M;
      const VectorXd c = ws.c, ct = ws.ct, p = ws.p;
      // Symmetric to rounding, positive definite.
      CHECK((M - M.transpose()).norm() <= 1e-14 * M.norm());
      const Eigen::SelfAdjointEigenSolver<MatrixXd> es(M);
      CHECK(es.eigenvalues().minCoeff() > 0.0);
      // p from our recursion vs KDL's M: independent computations of the same quantity.
      CHECK((p - M * s.dq).norm() <= 1e-12 * (M * s.dq).norm());
      CHECK(ws.kinetic == Approx(0.5 * s.dq.dot(M * s.dq)).epsilon(1e-12));

      // M'(q; dq) by a central difference along dq, step h with |h dq|_inf = 1e-6 rad:
      // truncation ~ (1e-6)^2 relative, rounding ~ 1e-16 / 1e-6 = 1e-10 relative of |M| |dq|^2.
      const double h = 1e-6 / s.dq.cwiseAbs().maxCoeff();
      compute_mass_matrix(model, ws, s.q + h * s.dq);
      const MatrixXd Mp = ws.M;
      compute_mass_matrix(model, ws, s.q - h * s.dq);
      const VectorXd mdot_dq = (Mp - ws.M) / (2 * h) * s.dq;
      const double scale = M.norm() * s.dq.squaredNorm();
      CHECK((mdot_dq - (c + ct)).norm() <= 1e-8 * scale);
    }
  }
}

TEST_CASE("C^T dq: exact recursion, M' dq - C dq, and the gradient of the kinetic energy agree",
          "[model][dynamics]") {
  for (const auto& path : test::all_robot_yamls()) {
    INFO(path);
    const RobotModel model = RobotModel::load(path);
    DynamicsWorkspace ws(model);
    for (const auto& s : random_states(model, 25, 13)) {
      compute_dynamics(model, ws, s.q, s.dq);
      const VectorXd exact = ws.ct;
      const double scale = ws.M.norm() * s.dq.squaredNorm();
      compute_coriolis_transpose_fd(model, ws, s.q, s.dq);
      CHECK((ws.ct - exact).norm() <= 1e-7 * scale);
      // (C^T dq)_k = dT/dq_k at fixed dq (docs/theory.md): central differences, h = 1e-6.
      VectorXd grad(model.dof());
      for (int k = 0; k < model.dof(); ++k) {
        VectorXd qp = s.q, qm = s.q;
        qp[k] += 1e-6;
        qm[k] -= 1e-6;
        grad[k] = (kinetic_of(model, ws, qp, s.dq) - kinetic_of(model, ws, qm, s.dq)) / 2e-6;
      }
      CHECK((grad - exact).norm() <= 1e-7 * scale);
    }
  }
}

TEST_CASE("g(q) from KDL is the gradient of the potential energy", "[model][dynamics]") {
  for (const auto& path : test::all_robot_yamls()) {
    INFO(path);
    const RobotModel model = RobotModel::load(path);
    DynamicsWorkspace ws(model);
    const double scale = model.total_mass() * model.gravity().norm() * model.reach();  // N·m
    for (const auto& s : random_states(model, 25, 17)) {
      compute_gravity(model, ws, s.q);
      const VectorXd g = ws.g;
      VectorXd grad(model.dof());
      for (int k = 0; k < model.dof(); ++k) {
        VectorXd qp = s.q, qm = s.q;
        qp[k] += 1e-6;
        qm[k] -= 1e-6;
        grad[k] = (potential_of(model, ws, qp) - potential_of(model, ws, qm)) / 2e-6;
      }
      // Rounding of U (~1e-16 scale) over 2e-6: ~1e-10 scale.
      CHECK((grad - g).norm() <= 1e-8 * scale);
    }
  }
}

namespace {

/// Max |E(t) - E(0)| over `duration` of unactuated, frictionless motion integrated by RK4 at dt.
/// Also checks p' = C^T dq - g (the observer's identity with tau = 0, u = 0) along the way.
double energy_drift(const RobotModel& model, const State& s0, double dt, double duration,
                    double* momentum_err) {
  DynamicsWorkspace ws(model);
  const VectorXd zero = VectorXd::Zero(model.dof());
  auto accel = [&](const VectorXd& q, const VectorXd& dq) {
    compute_forward_dynamics(model, ws, q, dq, zero);
    return VectorXd(ws.qdd);
  };
  auto energy = [&](const VectorXd& q, const VectorXd& dq) {
    compute_momentum_terms(model, ws, q, dq);
    return ws.kinetic + ws.potential;
  };
  VectorXd q = s0.q, dq = s0.dq;
  const double e0 = energy(q, dq);
  double drift = 0.0;
  *momentum_err = 0.0;
  VectorXd p_prev;
  VectorXd rhs_prev;
  const int steps = static_cast<int>(std::lround(duration / dt));
  for (int i = 0; i < steps; ++i) {
    compute_dynamics(model, ws, q, dq);
    const VectorXd p_now = ws.p;
    const VectorXd rhs_now = ws.ct - ws.g;
    if (i >= 1) {
      // trapezoidal: (p_k - p_{k-1}) / dt vs the mean of p' at both ends, O(dt^2)
      *momentum_err =
          std::max(*momentum_err, ((p_now - p_prev) / dt - 0.5 * (rhs_now + rhs_prev)).norm());
    }
    p_prev = p_now;
    rhs_prev = rhs_now;
    const VectorXd k1q = dq, k1v = accel(q, dq);
    const VectorXd k2q = dq + 0.5 * dt * k1v, k2v = accel(q + 0.5 * dt * k1q, k2q);
    const VectorXd k3q = dq + 0.5 * dt * k2v, k3v = accel(q + 0.5 * dt * k2q, k3q);
    const VectorXd k4q = dq + dt * k3v, k4v = accel(q + dt * k3q, k4q);
    q += dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
    dq += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    drift = std::max(drift, std::abs(energy(q, dq) - e0));
  }
  return drift;
}

}  // namespace

TEST_CASE("energy is conserved in frictionless, unactuated motion (RK4 converges at 4th order)",
          "[model][dynamics][energy]") {
  for (const auto& path : test::all_robot_yamls()) {
    INFO(path);
    const RobotModel model = RobotModel::load(path);
    const State s0 = random_states(model, 1, 23).front();
    const double scale = model.total_mass() * model.gravity().norm() * model.reach();  // J
    double perr1 = 0, perr2 = 0;
    const double d1 = energy_drift(model, s0, 2e-3, 1.0, &perr1);
    const double d2 = energy_drift(model, s0, 1e-3, 1.0, &perr2);
    INFO("drift at 2 ms " << d1 << " J, at 1 ms " << d2 << " J, scale " << scale << " J");
    // Consistent dynamics: the drift is integration error only, O(dt^4): halving dt divides it by
    // ~16 (>= 8 allowed for the pre-asymptotic regime) unless it is already at rounding level.
    CHECK((d2 <= d1 / 8 || d2 <= 1e-11 * scale));
    CHECK(d2 <= 1e-6 * scale);
    // p' = C^T dq - g along the trajectory: the trapezoid rule's O(dt^2) error halves twice.
    INFO("momentum identity error " << perr1 << " at 2 ms, " << perr2 << " at 1 ms");
    CHECK(perr2 <= perr1 / 3);
  }
}

TEST_CASE("inverse dynamics: planar2 closed form, M ddq + C dq + g, armature ddq",
          "[model][dynamics][rnea]") {
  const RobotModel planar = RobotModel::load(test::source_path("models/planar2/robot.yaml"));
  {
    DynamicsWorkspace ws(planar);
    // The closed form of the first test case (models/planar2/README.md), with ddq.
    const double l1 = 1.0, m1 = 2.0, m2 = 1.5, lc1 = 0.5, lc2 = 0.4, I1 = 0.166666666666667;
    const double I2 = 0.08, a1 = 0.05, g0 = 9.81;
    const std::vector<State> acc = random_states(planar, 50, 41);  // .q used as ddq, rad/s²
    const std::vector<State> states = random_states(planar, 50, 7);
    for (std::size_t i = 0; i < states.size(); ++i) {
      const State& s = states[i];
      const VectorXd& ddq = acc[i].q;
      const double c1 = std::cos(s.q[0]), c2 = std::cos(s.q[1]), s2 = std::sin(s.q[1]);
      const double c12 = std::cos(s.q[0] + s.q[1]);
      const double d1 = s.dq[0], d2 = s.dq[1], h = m2 * l1 * lc2;
      const double M11 =
          I1 + m1 * lc1 * lc1 + I2 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2) + a1;
      const double M12 = I2 + m2 * (lc2 * lc2 + l1 * lc2 * c2), M22 = I2 + m2 * lc2 * lc2;
      VectorXd tau(2);
      tau[0] = M11 * ddq[0] + M12 * ddq[1] - h * s2 * (2 * d1 * d2 + d2 * d2) -
               g0 * ((m1 * lc1 + m2 * l1) * c1 + m2 * lc2 * c12);
      tau[1] = M12 * ddq[0] + M22 * ddq[1] + h * s2 * d1 * d1 - g0 * m2 * lc2 * c12;
      compute_inverse_dynamics(planar, ws, s.q, s.dq, ddq);
      // As in the closed-form test: a few dozen operations on O(10) numbers.
      CHECK((ws.tau - tau).norm() <= 1e-12 * (1.0 + tau.norm()));
    }
  }
  for (const auto& path : test::all_robot_yamls()) {
    INFO(path);
    const RobotModel model = RobotModel::load(path);
    const RobotModel bare = model.without_armature();
    DynamicsWorkspace ws(model), ws_bare(bare);
    const std::vector<State> acc = random_states(model, 25, 43);
    const std::vector<State> states = random_states(model, 25, 19);
    for (std::size_t i = 0; i < states.size(); ++i) {
      const State& s = states[i];
      const VectorXd& ddq = acc[i].q;
      // KDL's composite-body M and its RNE with ddq = 0 (C dq) and dq = ddq = 0 (g), vs one
      // RNE pass with all three: the same sum by different routes, equal to rounding.
      compute_dynamics(model, ws, s.q, s.dq);
      const VectorXd sum = ws.M * ddq + ws.c + ws.g;
      compute_inverse_dynamics(model, ws, s.q, s.dq, ddq);
      const double scale = ws.M.norm() * (ddq.norm() + s.dq.squaredNorm()) + ws.g.norm();
      CHECK((ws.tau - sum).norm() <= 1e-12 * scale);
      // The armature's share is exactly armature_j ddq_j (a rotor on its own axis).
      compute_inverse_dynamics(bare, ws_bare, s.q, s.dq, ddq);
      const VectorXd armature_share = model.armature().cwiseProduct(ddq);
      CHECK((ws.tau - ws_bare.tau - armature_share).norm() <= 1e-12 * scale);
    }
  }
}

TEST_CASE("inverse dynamics balances the momentum: d/dt(M dq) = tau + C^T dq - g along a motion",
          "[model][dynamics][rnea]") {
  // Along q(t) = q0 + a sin(w t + phi), p(t) and C^T dq come from our own recursion (neither
  // KDL's M nor its RNE) and g is KDL's (checked against dU/dq above). dp/dt by a central
  // difference over +-h: truncation ~ h^2 w^2 / 6 ~ 1e-6 relative at h = 1e-3 s, w <= 2 rad/s.
  for (const auto& path : test::all_robot_yamls()) {
    INFO(path);
    const RobotModel model = RobotModel::load(path);
    const int n = model.dof();
    DynamicsWorkspace ws(model);
    std::mt19937 rng(47);
    std::uniform_real_distribution<double> amp(0.3, 1.0), freq(0.5, 2.0), ph(0.0, 6.28);
    VectorXd q0(n), a(n), w(n), phi(n);
    for (int j = 0; j < n; ++j) {
      q0[j] = 0.4 * j - 1.0;
      a[j] = amp(rng);
      w[j] = freq(rng);
      phi[j] = ph(rng);
    }
    auto state = [&](double t, VectorXd& q, VectorXd& dq, VectorXd& ddq) {
      for (int j = 0; j < n; ++j) {
        q[j] = q0[j] + a[j] * std::sin(w[j] * t + phi[j]);
        dq[j] = a[j] * w[j] * std::cos(w[j] * t + phi[j]);
        ddq[j] = -a[j] * w[j] * w[j] * std::sin(w[j] * t + phi[j]);
      }
    };
    const double h = 1e-3;
    double worst = 0.0, scale = 0.0;
    VectorXd q(n), dq(n), ddq(n);
    for (int k = 1; k <= 20; ++k) {
      const double t = 0.25 * k;
      state(t + h, q, dq, ddq);
      compute_momentum_terms(model, ws, q, dq);
      const VectorXd p_plus = ws.p;
      state(t - h, q, dq, ddq);
      compute_momentum_terms(model, ws, q, dq);
      const VectorXd pdot = (p_plus - ws.p) / (2 * h);
      state(t, q, dq, ddq);
      compute_momentum_terms(model, ws, q, dq);
      compute_gravity(model, ws, q);
      compute_inverse_dynamics(model, ws, q, dq, ddq);
      worst = std::max(worst, (pdot - (ws.tau + ws.ct - ws.g)).norm());
      scale = std::max(scale, ws.tau.norm());
    }
    INFO("max |dp/dt - (tau + C^T dq - g)| = " << worst << " N·m, max |tau| = " << scale << " N·m");
    CHECK(worst <= 1e-5 * scale);
  }
}

TEST_CASE("point Jacobian equals finite differences of the point's pose", "[model][dynamics]") {
  for (const auto& path : test::all_robot_yamls()) {
    INFO(path);
    const RobotModel model = RobotModel::load(path);
    DynamicsWorkspace ws(model);
    const Eigen::Vector3d point(0.03, -0.02, 0.05);
    for (const auto& s : random_states(model, 5, 29)) {
      for (int body = 1; body <= model.dof(); ++body) {
        compute_point_jacobian(model, ws, s.q, body, point);
        const MatrixXd J = ws.jacobian;
        MatrixXd fd = MatrixXd::Zero(6, model.dof());
        for (int k = 0; k < model.dof(); ++k) {
          VectorXd qp = s.q, qm = s.q;
          qp[k] += 1e-6;
          qm[k] -= 1e-6;
          const Eigen::Isometry3d tp = body_pose(model, ws, qp, body),
                                  tm = body_pose(model, ws, qm, body);
          fd.col(k).head<3>() = (tp * point - tm * point) / 2e-6;
          const Eigen::AngleAxisd rot(tp.linear() * tm.linear().transpose());
          fd.col(k).tail<3>() = rot.angle() * rot.axis() / 2e-6;
        }
        CHECK((J - fd).norm() <= 1e-7 * (1.0 + J.norm()));
      }
    }
  }
}

TEST_CASE("per-sample dynamics performs no heap allocation", "[model][dynamics][alloc]") {
  for (const auto& path : test::all_robot_yamls()) {
    INFO(path);
    const RobotModel model = RobotModel::load(path);
    DynamicsWorkspace ws(model);
    const auto states = random_states(model, 10, 31);
    const VectorXd tau = VectorXd::Constant(model.dof(), 0.5);
    compute_dynamics(model, ws, states[0].q, states[0].dq);  // warm-up outside the counted scope
    test::AllocationCounter counter;
    for (const auto& s : states) {
      compute_dynamics(model, ws, s.q, s.dq);
      compute_coriolis_transpose_fd(model, ws, s.q, s.dq);
      compute_forward_dynamics(model, ws, s.q, s.dq, tau);
      compute_inverse_dynamics(model, ws, s.q, s.dq, tau);
      compute_point_jacobian(model, ws, s.q, model.dof(), Eigen::Vector3d(0.0, 0.0, 0.1));
      (void)body_pose(model, ws, s.q, model.dof());
    }
    CHECK(counter.count() == 0);
  }
}

TEST_CASE("the allocation counter counts (a test of the test)", "[model][alloc]") {
  static volatile double sink = 0.0;
  test::AllocationCounter counter;
  VectorXd v(100);  // Eigen: aligned malloc
  v.setConstant(2.0);
  std::vector<double> w(100, 1.0);  // operator new
  sink = v.sum() + w[7];
  CHECK(sink > 0.0);
  CHECK(counter.count() == 2);
}

TEST_CASE("wrong vector sizes are API misuse with expected/got", "[model][dynamics]") {
  const RobotModel model = RobotModel::load(test::source_path("models/planar2/robot.yaml"));
  DynamicsWorkspace ws(model);
  CHECK_THROWS_WITH(compute_dynamics(model, ws, VectorXd::Zero(3), VectorXd::Zero(2)),
                    "q: expected 2, got 3");
  CHECK_THROWS_WITH(compute_coriolis(model, ws, VectorXd::Zero(2), VectorXd::Zero(1)),
                    "dq: expected 2, got 1");
  CHECK_THROWS_WITH(
      compute_inverse_dynamics(model, ws, VectorXd::Zero(2), VectorXd::Zero(2), VectorXd::Zero(3)),
      "ddq: expected 2, got 3");
}

namespace {

/// models/planar2 with joint 2 made prismatic along its rod (the fuzz seed's variant has a
/// horizontal axis, on which gravity does no work), written into a scratch folder.
std::string prismatic_robot_yaml() {
  const auto dir = test::scratch_dir("observer-terms-prismatic");
  std::ifstream in(test::source_path("tests/fuzz/seeds/urdf/planar2_prismatic.urdf"));
  std::stringstream text;
  text << in.rdbuf();
  std::string urdf = text.str();
  const std::string axis = "<axis xyz=\"0 1 0\"/>";
  const std::size_t joint2 = urdf.find("type=\"prismatic\"");
  REQUIRE(joint2 != std::string::npos);
  urdf.replace(urdf.find(axis, joint2), axis.size(), "<axis xyz=\"1 0 0\"/>");
  std::ofstream(dir / "p.urdf") << urdf;
  std::ofstream(dir / "robot.yaml")
      << "format: ident-robot/1\nurdf: p.urdf\nbase_link: base_link\ntip_link: tip\n"
         "gravity: [0, 0, -9.81]\njoints:\n"
         "  - {name: joint1, drive_gain: 10, armature: 0.05, torque_limit: 60}\n"
         "  - {name: joint2, drive_gain: 8, armature: 0.0, torque_limit: 20}\n";
  return (dir / "robot.yaml").string();
}

}  // namespace

TEST_CASE(
    "compute_observer_terms: g(q) of the momentum recursion equals KDL's, p and C^T dq "
    "unchanged",
    "[model][dynamics]") {
  std::vector<std::string> paths = test::all_robot_yamls();
  paths.push_back(prismatic_robot_yaml());
  for (const std::string& path : paths) {
    const RobotModel model = RobotModel::load(path);
    DynamicsWorkspace a(model), b(model);
    double largest = 0.0;
    for (const auto& s : random_states(model, 40, 31)) {
      compute_gravity(model, a, s.q);  // KDL's recursive Newton-Euler route
      compute_momentum_terms(model, a, s.q, s.dq);
      compute_observer_terms(model, b, s.q, s.dq);
      INFO(path);
      const double scale = 1.0 + a.g.cwiseAbs().maxCoeff();
      largest = std::max(largest, a.g.cwiseAbs().maxCoeff());
      CHECK((b.g - a.g).cwiseAbs().maxCoeff() < 1e-12 * scale);
      CHECK(b.p == a.p);
      CHECK(b.ct == a.ct);
      CHECK(b.potential == a.potential);
    }
    CHECK(largest > 1.0);  // gravity did work on these states: the comparison means something
    const VectorXd q = VectorXd::Constant(model.dof(), 0.3);
    const VectorXd dq = VectorXd::Constant(model.dof(), 0.2);
    compute_observer_terms(model, b, q, dq);
    test::AllocationCounter counter;
    compute_observer_terms(model, b, q, dq);
    CHECK(counter.count() == 0);
  }
}
