// Dynamics of the reduced chain. M, g, C dq from KDL's ChainDynParam; p, C^T dq and the energies
// from our own O(n) spatial recursion (docs/theory.md, "C^T dq without KDL").
//
// Spatial vectors are 6-vectors in the base frame, referred to the base origin:
// motion [w; v_O], force/momentum [n_O; f]. A joint's spatial axis is S = [a; o x a] (revolute,
// axis a through point o) or [0; a] (prismatic). Body k's velocity V_k = V_{k-1} + S_k dq_k and
// momentum h_k = [I_c w + c x P; P], P = m (v_O + w x c). With H_k = sum_{i>=k} h_i:
//   p_k = S_k . H_k,   (C^T dq)_k = dT/dq_k = (V_{k-1} x S_k) . H_k.

#include "ident/model/dynamics.hpp"
#include "ident/model/payload_regressor.hpp"

#include <kdl/chaindynparam.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>

#include <Eigen/Geometry>
#include <vector>

#include "ident/core/error.hpp"
#include "robot_model_impl.hpp"

namespace ident {

using Vector6d = Eigen::Matrix<double, 6, 1>;

struct DynamicsWorkspace::Impl {
  explicit Impl(const RobotModel& model)
      : n(model.dof()),
        chain(model.impl().chain),
        dyn(chain, KDL::Vector(model.gravity().x(), model.gravity().y(), model.gravity().z())),
        rne(chain, KDL::Vector(model.gravity().x(), model.gravity().y(), model.gravity().z())),
        q(static_cast<unsigned>(n)),
        dq(static_cast<unsigned>(n)),
        ddq(static_cast<unsigned>(n)),
        out(static_cast<unsigned>(n)),
        f_ext(static_cast<std::size_t>(n), KDL::Wrench::Zero()),
        H(static_cast<unsigned>(n)),
        pose(static_cast<std::size_t>(n) + 1, Eigen::Isometry3d::Identity()),
        S(6, n),
        V(6, n + 1),
        h(6, n),
        wg(6, n),
        M_plus(n, n),
        M_minus(n, n),
        q_tmp(n),
        rhs(n),
        llt(n) {}

  int n;
  // The workspace's own copy: KDL's solvers keep a reference to the chain, and KDL::Joint caches
  // its last pose in mutable members, so workspaces sharing the model's chain would race when
  // used on different threads (the parallel observer, ident/core/parallel.hpp).
  KDL::Chain chain;
  KDL::ChainDynParam dyn;
  KDL::ChainIdSolver_RNE rne;
  KDL::JntArray q, dq, ddq, out;
  KDL::Wrenches f_ext;  // external wrenches on the segments: always zero
  KDL::JntSpaceInertiaMatrix H;
  std::vector<Eigen::Isometry3d> pose;                   // pose[k]: body k in base frame (0 = base)
  Eigen::Matrix<double, 6, Eigen::Dynamic> S, V, h, wg;  // wg: each body's weight (spatial)
  Eigen::MatrixXd M_plus, M_minus;
  Eigen::VectorXd q_tmp, rhs;
  Eigen::LLT<Eigen::MatrixXd> llt;
};

DynamicsWorkspace::DynamicsWorkspace(const RobotModel& model)
    : M(Eigen::MatrixXd::Zero(model.dof(), model.dof())),
      g(Eigen::VectorXd::Zero(model.dof())),
      c(Eigen::VectorXd::Zero(model.dof())),
      ct(Eigen::VectorXd::Zero(model.dof())),
      p(Eigen::VectorXd::Zero(model.dof())),
      qdd(Eigen::VectorXd::Zero(model.dof())),
      tau(Eigen::VectorXd::Zero(model.dof())),
      jacobian(Eigen::MatrixXd::Zero(6, model.dof())),
      impl_(std::make_unique<Impl>(model)) {}
DynamicsWorkspace::~DynamicsWorkspace() = default;
DynamicsWorkspace::DynamicsWorkspace(DynamicsWorkspace&&) noexcept = default;
DynamicsWorkspace& DynamicsWorkspace::operator=(DynamicsWorkspace&&) noexcept = default;

namespace {

void check_size(const char* what, const RobotModel& model, const VectorCRef& v) {
  if (v.size() != model.dof())
    throw_size_mismatch(what, static_cast<std::size_t>(model.dof()),
                        static_cast<std::size_t>(v.size()));
}

void check_workspace(const RobotModel& model, DynamicsWorkspace& ws) {
  if (ws.impl().n != model.dof())
    throw_size_mismatch("DynamicsWorkspace built for another model: dof",
                        static_cast<std::size_t>(model.dof()),
                        static_cast<std::size_t>(ws.impl().n));
}

Eigen::Vector3d top(const Vector6d& x) { return x.head<3>(); }
Eigen::Vector3d bottom(const Vector6d& x) { return x.tail<3>(); }

/// Poses of every body and the spatial axes S_k at q (no allocation).
void forward_kinematics(const RobotModel& model, DynamicsWorkspace::Impl& w, const VectorCRef& q) {
  const auto& bodies = model.bodies();
  for (int k = 0; k < w.n; ++k) {
    const BodyInfo& b = bodies[static_cast<std::size_t>(k)];
    const Eigen::Isometry3d joint =
        w.pose[static_cast<std::size_t>(k)] * b.parent_to_joint;  // joint frame at q_k = 0
    const Eigen::Vector3d a = w.pose[static_cast<std::size_t>(k)].linear() * b.axis_in_parent;
    const Eigen::Vector3d o = joint.translation();
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d a_local = b.parent_to_joint.linear().transpose() * b.axis_in_parent;
    if (b.type == JointType::kRevolute) {
      motion.linear() = Eigen::AngleAxisd(q[k], a_local).toRotationMatrix();
      w.S.col(k) << a, o.cross(a);
    } else {
      motion.translation() = q[k] * a_local;
      w.S.col(k) << Eigen::Vector3d::Zero(), a;
    }
    w.pose[static_cast<std::size_t>(k) + 1] = joint * motion;
  }
}

}  // namespace

void compute_mass_matrix(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q) {
  check_workspace(model, ws);
  check_size("q", model, q);
  auto& w = ws.impl();
  w.q.data = q;
  w.dyn.JntToMass(w.q, w.H);
  ws.M = w.H.data;
}

void compute_gravity(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q) {
  check_workspace(model, ws);
  check_size("q", model, q);
  auto& w = ws.impl();
  w.q.data = q;
  w.dyn.JntToGravity(w.q, w.out);
  ws.g = w.out.data;
}

void compute_coriolis(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q,
                      const VectorCRef& dq) {
  check_workspace(model, ws);
  check_size("q", model, q);
  check_size("dq", model, dq);
  auto& w = ws.impl();
  w.q.data = q;
  w.dq.data = dq;
  w.dyn.JntToCoriolis(w.q, w.dq, w.out);
  ws.c = w.out.data;
}

namespace {

/// compute_momentum_terms' recursion; with `gravity`, also g(q) into ws.g: body i's weight is the
/// spatial force [c_i x m_i grav; m_i grav] (about the base origin), G_k the sum over the subtree
/// of joint k, and g_k = -S_k . G_k (the generalized force of gravity, moved to the left side).
void momentum_recursion(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q,
                        const VectorCRef& dq, bool gravity) {
  check_workspace(model, ws);
  check_size("q", model, q);
  check_size("dq", model, dq);
  auto& w = ws.impl();
  forward_kinematics(model, w, q);
  const auto& bodies = model.bodies();
  const auto& drives = model.drives();
  const Eigen::Vector3d& grav = model.gravity();
  double kinetic = 0.0;
  double potential = 0.0;
  w.V.col(0).setZero();
  for (int k = 0; k < w.n; ++k) {
    const BodyInfo& b = bodies[static_cast<std::size_t>(k)];
    w.V.col(k + 1) = w.V.col(k) + w.S.col(k) * dq[k];
    const Eigen::Isometry3d& t = w.pose[static_cast<std::size_t>(k) + 1];
    const Eigen::Vector3d c = t * b.com;
    const Eigen::Matrix3d ic = t.linear() * b.inertia_com * t.linear().transpose();
    const Vector6d vk = w.V.col(k + 1);
    const Eigen::Vector3d omega = top(vk);
    const Eigen::Vector3d v_o = bottom(vk);
    const Eigen::Vector3d P = b.mass * (v_o + omega.cross(c));
    const Eigen::Vector3d L = ic * omega + c.cross(P);
    w.h.col(k) << L, P;
    const double arm = drives[static_cast<std::size_t>(k)].armature;
    kinetic += 0.5 * (omega.dot(L) + v_o.dot(P)) + 0.5 * arm * dq[k] * dq[k];
    potential -= b.mass * grav.dot(c);
    if (gravity) {
      const Eigen::Vector3d weight = b.mass * grav;
      w.wg.col(k) << c.cross(weight), weight;
    }
  }
  Vector6d H = Vector6d::Zero();
  Vector6d G = Vector6d::Zero();
  for (int k = w.n - 1; k >= 0; --k) {
    H += w.h.col(k);
    if (gravity) {
      G += w.wg.col(k);
      ws.g[k] = -w.S.col(k).dot(G);
    }
    const Vector6d s = w.S.col(k);
    const Vector6d vp = w.V.col(k);  // velocity of the body carrying joint k's axis
    // dS/dt = V_{k-1} x S_k  (spatial motion cross product)
    const Eigen::Vector3d ds_top = top(vp).cross(top(s));
    const Eigen::Vector3d ds_bot = top(vp).cross(bottom(s)) + bottom(vp).cross(top(s));
    ws.p[k] = top(s).dot(top(H)) + bottom(s).dot(bottom(H)) +
              drives[static_cast<std::size_t>(k)].armature * dq[k];
    ws.ct[k] = ds_top.dot(top(H)) + ds_bot.dot(bottom(H));
  }
  ws.kinetic = kinetic;
  ws.potential = potential;
}

}  // namespace

void compute_momentum_terms(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q,
                            const VectorCRef& dq) {
  momentum_recursion(model, ws, q, dq, false);
}

void compute_observer_terms(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q,
                            const VectorCRef& dq) {
  momentum_recursion(model, ws, q, dq, true);
}

void compute_dynamics(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q,
                      const VectorCRef& dq) {
  compute_mass_matrix(model, ws, q);
  compute_gravity(model, ws, q);
  compute_coriolis(model, ws, q, dq);
  compute_momentum_terms(model, ws, q, dq);
}

void compute_coriolis_transpose_fd(const RobotModel& model, DynamicsWorkspace& ws,
                                   const VectorCRef& q, const VectorCRef& dq) {
  check_size("q", model, q);
  check_size("dq", model, dq);
  auto& w = ws.impl();
  compute_coriolis(model, ws, q, dq);
  const double speed = dq.cwiseAbs().maxCoeff();
  if (speed == 0.0) {
    ws.ct.setZero();
    return;
  }
  // Central difference of M along dq: M' = (M(q + h dq) - M(q - h dq)) / 2h, with |h dq|_inf = 1e-5
  // rad: truncation ~1e-10 relative, rounding ~1e-11 relative.
  const double step = 1e-5 / speed;
  w.q_tmp = q + step * dq;
  w.q.data = w.q_tmp;
  w.dyn.JntToMass(w.q, w.H);
  w.M_plus = w.H.data;
  w.q_tmp = q - step * dq;
  w.q.data = w.q_tmp;
  w.dyn.JntToMass(w.q, w.H);
  w.M_minus = w.H.data;
  w.M_plus -= w.M_minus;
  ws.ct.noalias() = w.M_plus * dq;
  ws.ct /= 2.0 * step;
  ws.ct -= ws.c;
}

void compute_forward_dynamics(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q,
                              const VectorCRef& dq, const VectorCRef& tau) {
  check_size("tau", model, tau);
  compute_mass_matrix(model, ws, q);
  compute_gravity(model, ws, q);
  compute_coriolis(model, ws, q, dq);
  auto& w = ws.impl();
  w.rhs = tau - ws.c - ws.g;
  w.llt.compute(ws.M);
  ws.qdd = w.rhs;
  w.llt.solveInPlace(ws.qdd);
}

void compute_inverse_dynamics(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q,
                              const VectorCRef& dq, const VectorCRef& ddq) {
  check_workspace(model, ws);
  check_size("q", model, q);
  check_size("dq", model, dq);
  check_size("ddq", model, ddq);
  auto& w = ws.impl();
  w.q.data = q;
  w.dq.data = dq;
  w.ddq.data = ddq;
  // KDL's RNE: base acceleration -gravity, so gravity enters as g(q); the joint inertia (our
  // armature) adds armature_j ddq_j, as ChainDynParam adds it to M's diagonal.
  if (w.rne.CartToJnt(w.q, w.dq, w.ddq, w.f_ext, w.out) < 0) {
    throw std::logic_error("compute_inverse_dynamics: KDL ChainIdSolver_RNE failed");
  }
  ws.tau = w.out.data;
}

void compute_point_jacobian(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q,
                            int body, const Eigen::Vector3d& point) {
  check_workspace(model, ws);
  check_size("q", model, q);
  if (body < 0 || body > model.dof())
    throw std::invalid_argument("compute_point_jacobian: body out of range 0..dof");
  auto& w = ws.impl();
  forward_kinematics(model, w, q);
  ws.jacobian.setZero();
  const Eigen::Vector3d p = w.pose[static_cast<std::size_t>(body)] * point;
  for (int k = 0; k < body; ++k) {
    const Eigen::Vector3d a = w.S.col(k).head<3>();
    if (model.bodies()[static_cast<std::size_t>(k)].type == JointType::kRevolute) {
      // linear velocity at p of a rotation about the axis: v_O + w x p with v_O = o x a
      ws.jacobian.col(k).head<3>() = w.S.col(k).tail<3>() + a.cross(p);
      ws.jacobian.col(k).tail<3>() = a;
    } else {
      ws.jacobian.col(k).head<3>() = w.S.col(k).tail<3>();
    }
  }
}

Eigen::Isometry3d body_pose(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q,
                            int body) {
  check_workspace(model, ws);
  check_size("q", model, q);
  if (body < 0 || body > model.dof())
    throw std::invalid_argument("body_pose: body out of range 0..dof");
  forward_kinematics(model, ws.impl(), q);
  return ws.impl().pose[static_cast<std::size_t>(body)];
}

namespace {

/// Pose of the tip frame in the base frame, after forward_kinematics.
Eigen::Isometry3d tip_pose(const RobotModel& model, const DynamicsWorkspace::Impl& w) {
  return w.pose[static_cast<std::size_t>(w.n)] * model.tip_offset();
}

/// The 6×4 map from [m, m c] (c in tip frame) to the gravity wrench at the base origin,
/// [sum c_w x m g; m g] with m c_w = m p + R (m c).
Eigen::Matrix<double, 6, 4> gravity_wrench_map(const Eigen::Isometry3d& tip,
                                               const Eigen::Vector3d& grav) {
  Eigen::Matrix<double, 6, 4> W;
  const Eigen::Vector3d p = tip.translation();
  W.col(0) << p.cross(grav), grav;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d r = tip.linear().col(i);  // R e_i: moment arm of m c_i
    W.col(1 + i) << r.cross(grav), Eigen::Vector3d::Zero();
  }
  return W;
}

}  // namespace

void compute_payload_gravity_regressor(const RobotModel& model, DynamicsWorkspace& ws,
                                       const VectorCRef& q, PayloadRegressor& out) {
  check_workspace(model, ws);
  check_size("q", model, q);
  if (out.Yg.rows() != model.dof())
    throw_size_mismatch("PayloadRegressor rows", static_cast<std::size_t>(model.dof()),
                        static_cast<std::size_t>(out.Yg.rows()));
  auto& w = ws.impl();
  forward_kinematics(model, w, q);
  const Eigen::Matrix<double, 6, 4> W = gravity_wrench_map(tip_pose(model, w), model.gravity());
  // g_k = -S_k . W (every joint carries the payload): the generalized gravity force is +S.W.
  out.Yg.noalias() = -w.S.transpose() * W;
}

void compute_payload_regressor(const RobotModel& model, DynamicsWorkspace& ws, const VectorCRef& q,
                               const VectorCRef& dq, PayloadRegressor& out) {
  compute_payload_gravity_regressor(model, ws, q, out);
  check_size("dq", model, dq);
  auto& w = ws.impl();
  const Eigen::Isometry3d tip = tip_pose(model, w);
  const Eigen::Matrix3d& R = tip.linear();
  const Eigen::Vector3d p = tip.translation();
  // Tip body velocity at the base origin, then at the tip origin.
  w.V.col(0).setZero();
  for (int k = 0; k < w.n; ++k) w.V.col(k + 1) = w.V.col(k) + w.S.col(k) * dq[k];
  const Vector6d vn = w.V.col(w.n);
  const Eigen::Vector3d omega = top(vn);
  const Eigen::Vector3d v_p = bottom(vn) + omega.cross(p);
  const Eigen::Vector3d omega_t = R.transpose() * omega;  // in tip axes
  // Momentum at the base origin, h = [L_O; P], for each basis parameter:
  //   P   = m v_p + omega x (R mc)
  //   L_p = R I_tip R^T omega + (R mc) x v_p,   L_O = L_p + p x P
  Eigen::Matrix<double, 6, 10> Hm = Eigen::Matrix<double, 6, 10>::Zero();
  auto set = [&](int col, const Eigen::Vector3d& L_p, const Eigen::Vector3d& P) {
    Hm.col(col) << L_p + p.cross(P), P;
  };
  set(0, Eigen::Vector3d::Zero(), v_p);
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d r = R.col(i);
    set(1 + i, r.cross(v_p), omega.cross(r));
  }
  // I_tip = [xx, yy, zz, xy, xz, yz]: L_p = R (I_tip omega_t).
  const Eigen::Vector3d ex = R * Eigen::Vector3d(omega_t.x(), 0, 0),
                        ey = R * Eigen::Vector3d(0, omega_t.y(), 0),
                        ez = R * Eigen::Vector3d(0, 0, omega_t.z());
  set(4, ex, Eigen::Vector3d::Zero());
  set(5, ey, Eigen::Vector3d::Zero());
  set(6, ez, Eigen::Vector3d::Zero());
  set(7, R * Eigen::Vector3d(omega_t.y(), omega_t.x(), 0), Eigen::Vector3d::Zero());
  set(8, R * Eigen::Vector3d(omega_t.z(), 0, omega_t.x()), Eigen::Vector3d::Zero());
  set(9, R * Eigen::Vector3d(0, omega_t.z(), omega_t.y()), Eigen::Vector3d::Zero());
  for (int k = 0; k < w.n; ++k) {
    const Vector6d s = w.S.col(k);
    const Vector6d vp = w.V.col(k);
    Vector6d ds;
    ds << top(vp).cross(top(s)), top(vp).cross(bottom(s)) + bottom(vp).cross(top(s));
    out.P.row(k).noalias() = s.transpose() * Hm;
    out.Ct.row(k).noalias() = ds.transpose() * Hm;
  }
}

Eigen::Matrix<double, 10, 1> payload_parameters(double mass, const Eigen::Vector3d& com,
                                                const Eigen::Matrix3d& inertia_com) {
  const Eigen::Matrix3d io = inertia_com + mass * (com.squaredNorm() * Eigen::Matrix3d::Identity() -
                                                   com * com.transpose());
  Eigen::Matrix<double, 10, 1> pi;
  pi << mass, mass * com, io(0, 0), io(1, 1), io(2, 2), io(0, 1), io(0, 2), io(1, 2);
  return pi;
}

Eigen::Matrix3d payload_inertia_about_com(const Eigen::Matrix<double, 10, 1>& pi) {
  if (!(pi[0] > 0.0))
    throw std::invalid_argument("payload_inertia_about_com: mass must be positive");
  const Eigen::Vector3d c = pi.segment<3>(1) / pi[0];
  Eigen::Matrix3d io;
  io << pi[4], pi[7], pi[8], pi[7], pi[5], pi[9], pi[8], pi[9], pi[6];
  return io - pi[0] * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
}

}  // namespace ident
