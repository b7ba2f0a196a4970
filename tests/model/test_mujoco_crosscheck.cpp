// Cross-check of ident's rigid-body dynamics against an independent implementation: MuJoCo 2.2.2,
// which loads the same URDF itself (its own parser, its own frame conventions, its own composite
// rigid body and recursive Newton-Euler code).
//
// For every shipped model (models/*/robot.yaml) and for the real UR10e and Panda descriptions in
// IDENT_SHARED_DATA (skipped when that folder is absent), at random states with a fixed seed:
//   - kinematics: MuJoCo's pose of the body of every joint vs ident::body_pose;
//   - M(q): ident's compute_mass_matrix vs mj_fullM (MuJoCo told the armature through
//   dof_armature);
//   - g(q) + C(q,dq) dq: compute_gravity + compute_coriolis vs qfrc_bias (mj_forward, no
//   constraint);
//   - g(q) alone: compute_gravity vs qfrc_bias with qvel = 0.
// Joints are matched by name (mj_name2id of each JointDrive name), never by position.
//
// What MuJoCo needs to load a URDF (found while writing models/, see models/README.md):
//   - every mesh a <collision> names must exist, or loading fails ("could not open STL file");
//     <visual> elements are discarded by default (compiler discardvisual = true for URDF);
//   - a link with geometry but no <inertial> gets a mass from the geometry's volume unless the
//     URDF's <mujoco><compiler inertiafromgeom="false"/></mujoco> says otherwise (the nominal UR10e
//     URDF has such a link: ee_link, a 1 cm box, 1 g);
//   - links without a joint are fused into their parent (fusestatic = true for URDF), as ident
//     folds them; the root link becomes MuJoCo's world body.
// So the test loads a temporary copy of each URDF with every <visual> and <collision> element
// removed: geometry plays no part in M, g or C dq, and the copy loads wherever the meshes are.

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "ident/model/dynamics.hpp"
#include "ident/model/robot_model.hpp"

namespace fs = std::filesystem;

namespace {

// ---- tolerances ------------------------------------------------------------------------------
// Both sides evaluate the same rigid-body model in double precision with O(n) recursions (KDL's
// composite-rigid-body and Newton-Euler passes; MuJoCo's mj_crb and mj_rne). Rounding alone is a
// few n * eps ~ 1e-15 relative (measured: <= 3e-15 on planar2 and both UR10e descriptions).
// kRel = 1e-11 leaves four orders of magnitude for other compilers, FMA and summation orders, and
// stays far below any modelling mistake (a frame, a sign, a folded link, the armature, the gravity
// direction), which shows up at >= 1e-4 relative.
//
// The one place where the two do NOT start from the same numbers is the inertia tensor: MuJoCo's
// importer diagonalises every full tensor into principal moments plus a quaternion, apparently
// with an iterative 3x3 eigen solver and a loose stopping rule. On the Panda (Gaz et al. tensors,
// with products of inertia and near-equal moments) the tensor MuJoCo then uses differs from the
// URDF's by up to 6.5e-7 relative (link 1), which reaches M at ~3e-8 relative and C dq at ~1e-9.
// (docs/theory.md ~5e-9 on the UR10e was against another Newton-Euler code; against KDL the UR10e,
// whose tensors are diagonal, agrees to ~2e-15.) A flat 1e-9 would thus fail on the Panda for a
// reason that is MuJoCo's import, not ident's dynamics. The test therefore
//   1. measures that difference per body, dI_b = I_mujoco - I_ident (about the CoM, body axes),
//      and requires it to be small in its own right (kRelTolTensor: 3x the worst seen), so that a
//      wrong tensor in ident cannot hide in the tolerance;
//   2. adds its exact worst-case effect to the tolerances of M and C dq. With k_b the number of
//      joints up to body b, S_b = sum_{i<=b} |dq_i|, and the angular Jacobian of b having k_b unit
//      (or zero) columns, |J_w,b| <= sqrt(k_b):
//        |dM|_F        <= sum_b k_b |dI_b|_F                       (dM = sum J_w^T dI J_w)
//        |d(C dq)|     <= sum_b 1.5 sqrt(k_b) |dI_b|_F S_b^2        (J_w^T (dI w' + w x dI w),
//                                                                   |w| <= S_b, |w'| <= S_b^2 / 2)
//      g depends on masses and CoMs only, which MuJoCo keeps exactly: g gets kRel alone.
// Bias scales: |g| + |C dq| floored at 1 N*m (a state where the torques nearly cancel is not
// held to 1e-20 N*m).
constexpr double kRel = 1e-11;
constexpr double kBiasFloor = 1.0;       // N*m
constexpr double kRelTolTensor = 2e-6;   // |dI_b|_F / |I_b|_F, MuJoCo's diagonalisation
constexpr double kAbsTolTensor = 1e-15;  // kg*m^2, for (near) zero tensors
// Poses: lengths ~1 m, rotations O(1): 1e-12 is ~1e4 eps, and a wrong frame is off by > 1e-3.
constexpr double kTolPose = 1e-12;
// Masses and CoMs are kept as given (up to fusing, a few flops): rounding only.
constexpr double kRelTolMass = 1e-12;
constexpr double kTolCom = 1e-12;  // m

constexpr double kPi = 3.14159265358979323846;
constexpr int kStates = 50;                 // random states per robot (>= 20 asked)
constexpr std::uint32_t kSeed = 20240611u;  // fixed: failures are reproducible

// ---- small helpers ---------------------------------------------------------------------------

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Removes every element <tag ...>...</tag> and <tag .../> from an XML text (no nesting of the
/// same tag inside itself, which holds for URDF <visual> and <collision>).
std::string strip_element(std::string text, const std::string& tag) {
  const std::string open = "<" + tag;
  const std::string close = "</" + tag + ">";
  std::size_t pos = 0;
  while ((pos = text.find(open, pos)) != std::string::npos) {
    const std::size_t after = pos + open.size();
    if (after >= text.size()) break;
    const char next = text[after];
    if (next != '>' && next != '/' && next != ' ' && next != '\t' && next != '\n' && next != '\r') {
      pos = after;  // a longer tag name that merely starts with `tag`
      continue;
    }
    const std::size_t gt = text.find('>', after);
    if (gt == std::string::npos) break;
    std::size_t end = 0;
    if (text[gt - 1] == '/') {
      end = gt + 1;  // <tag ... />
    } else {
      const std::size_t c = text.find(close, gt);
      if (c == std::string::npos) break;
      end = c + close.size();
    }
    text.erase(pos, end - pos);
  }
  return text;
}

/// A temporary directory removed on destruction.
class TempDir {
 public:
  explicit TempDir(const std::string& stem) {
    std::random_device rd;
    for (int attempt = 0; attempt < 100; ++attempt) {
      const fs::path p =
          fs::temp_directory_path() / (stem + "_" + std::to_string(rd()) + std::to_string(attempt));
      std::error_code ec;
      if (fs::create_directory(p, ec)) {
        path_ = p;
        return;
      }
    }
    throw std::runtime_error("cannot create a temporary directory");
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

/// Loads `urdf` in MuJoCo from a copy without <visual>/<collision> written to `dir`.
MjModelPtr load_in_mujoco(const fs::path& urdf, const fs::path& dir, std::string& error) {
  const std::string text = strip_element(strip_element(read_text(urdf), "visual"), "collision");
  const fs::path copy = dir / urdf.filename();
  {
    std::ofstream out(copy, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + copy.string());
  }
  char err[1024] = "";
  mjModel* m = mj_loadXML(copy.string().c_str(), nullptr, err, sizeof err);
  error = err;
  return MjModelPtr(m);
}

Eigen::Isometry3d mj_body_pose(const mjData* d, int body) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t.linear()(r, c) = d->xmat[9 * body + 3 * r + c];
    t.translation()(r) = d->xpos[3 * body + r];
  }
  return t;
}

double pose_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return std::max((a.translation() - b.translation()).cwiseAbs().maxCoeff(),
                  (a.linear() - b.linear()).cwiseAbs().maxCoeff());
}

std::vector<fs::path> shipped_models() {
  std::vector<fs::path> out;
  const fs::path root = fs::path(IDENT_SOURCE_DIR) / "models";
  if (!fs::is_directory(root)) return out;
  for (const auto& entry : fs::directory_iterator(root)) {
    const fs::path yaml = entry.path() / "robot.yaml";
    if (entry.is_directory() && fs::is_regular_file(yaml)) out.push_back(yaml);
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// Worst case over the states of err / tol, with what is needed to report it.
struct Worst {
  double ratio = -1.0;  // err / tol (pass: <= 1)
  double err = 0.0;
  double tol = 0.0;
  double scale = 1.0;  // the norm the relative error refers to
  int state = -1;
  Eigen::VectorXd q, dq;
  void update(double e, double t, double s, int k, const Eigen::VectorXd& qk,
              const Eigen::VectorXd& dqk) {
    if (e / t > ratio) {
      ratio = e / t;
      err = e;
      tol = t;
      scale = s;
      state = k;
      q = qk;
      dq = dqk;
    }
  }
};

std::string vec_str(const Eigen::VectorXd& v) {
  std::ostringstream s;
  s.precision(17);
  s << "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v(i);
  s << "]";
  return s.str();
}

/// MuJoCo's inertia tensor of a body about its CoM, in body axes.
Eigen::Matrix3d mj_body_inertia(const mjModel* m, int body) {
  const Eigen::Quaterniond iq(m->body_iquat[4 * body], m->body_iquat[4 * body + 1],
                              m->body_iquat[4 * body + 2], m->body_iquat[4 * body + 3]);
  const Eigen::Matrix3d r = iq.normalized().toRotationMatrix();
  const Eigen::Vector3d d(m->body_inertia[3 * body], m->body_inertia[3 * body + 1],
                          m->body_inertia[3 * body + 2]);
  return r * d.asDiagonal() * r.transpose();
}

// ---- the cross-check of one robot ------------------------------------------------------------

void crosscheck(const fs::path& robot_yaml) {
  const std::string label = robot_yaml.parent_path().filename().string();
  INFO("robot: " << robot_yaml.string());
  const ident::RobotModel model = ident::RobotModel::load(robot_yaml.string());
  const int n = model.dof();
  REQUIRE(n > 0);
  const auto nn = static_cast<Eigen::Index>(n);
  const auto un = static_cast<std::size_t>(n);

  TempDir tmp("ident_mujoco_crosscheck");
  std::string mj_error;
  MjModelPtr mptr = load_in_mujoco(fs::path(model.urdf_path()), tmp.path(), mj_error);
  INFO("MuJoCo " << mj_versionString() << ": " << mj_error);
  REQUIRE(mptr != nullptr);
  mjModel* m = mptr.get();
  // Contacts and limits only add qfrc_constraint, never qM or qfrc_bias; off for clarity.
  m->opt.disableflags |= mjDSBL_CONSTRAINT | mjDSBL_CONTACT | mjDSBL_LIMIT;

  // Joint order by name. A URDF with movable joints outside the chain (a gripper that ident folds)
  // would make MuJoCo's bodies differ from ident's: not covered here.
  REQUIRE(m->nv == n);
  std::vector<int> qadr(un), vadr(un), body(un);
  for (std::size_t j = 0; j < un; ++j) {
    const ident::JointDrive& drive = model.drives()[j];
    const int id = mj_name2id(m, mjOBJ_JOINT, drive.name.c_str());
    INFO("joint " << drive.name);
    REQUIRE(id >= 0);
    const bool revolute = model.bodies()[j].type == ident::JointType::kRevolute;
    REQUIRE(m->jnt_type[id] == (revolute ? mjJNT_HINGE : mjJNT_SLIDE));
    qadr[j] = m->jnt_qposadr[id];
    vadr[j] = m->jnt_dofadr[id];
    body[j] = m->jnt_bodyid[id];
  }

  // Inertial parameters body by body (MuJoCo fuses jointless links into their parent as ident
  // folds them; both express them in the body = link frame of the joint's child link).
  std::vector<double> d_inertia(un);  // |dI_b|_F, used in the tolerances below
  double mj_mass = 0.0;
  for (std::size_t j = 0; j < un; ++j) {
    const ident::BodyInfo& bi = model.bodies()[j];
    const int b = body[j];
    INFO("body of joint " << bi.joint << " (link " << bi.link << ")");
    CHECK(std::abs(m->body_mass[b] - bi.mass) <= kRelTolMass * bi.mass);
    const Eigen::Vector3d com(m->body_ipos[3 * b], m->body_ipos[3 * b + 1],
                              m->body_ipos[3 * b + 2]);
    CHECK((com - bi.com).cwiseAbs().maxCoeff() <= kTolCom);
    d_inertia[j] = (mj_body_inertia(m, b) - bi.inertia_com).norm();
    INFO("|dI| = " << d_inertia[j] << " kg*m^2, |I| = " << bi.inertia_com.norm());
    CHECK(d_inertia[j] <= kRelTolTensor * bi.inertia_com.norm() + kAbsTolTensor);
    mj_mass += m->body_mass[b];
  }
  CHECK(std::abs(mj_mass - model.total_mass()) <= kRelTolMass * model.total_mass());

  MjDataPtr dptr(mj_makeData(m));
  mjData* d = dptr.get();
  ident::DynamicsWorkspace ws(model);

  auto set_state = [&](const Eigen::VectorXd& qs, const Eigen::VectorXd& dqs) {
    for (int i = 0; i < m->nq; ++i) d->qpos[i] = m->qpos0[i];
    for (int i = 0; i < m->nv; ++i) d->qvel[i] = 0.0;
    for (std::size_t j = 0; j < un; ++j) {
      const auto ej = static_cast<Eigen::Index>(j);
      d->qpos[qadr[j]] = qs(ej);
      d->qvel[vadr[j]] = dqs(ej);
    }
    mj_forward(m, d);
  };

  // MuJoCo's world frame is the URDF root link; ident's base frame is base_link, which may sit
  // below the root through fixed joints (the nominal UR10e URDF: world -> base_link). The base
  // pose in MuJoCo's world follows from body 1 at q = 0: T_wb = T_w1(0) * T_b1(0)^-1.
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(nn);
  set_state(zero, zero);
  const Eigen::Isometry3d t_wb =
      mj_body_pose(d, body[0]) * ident::body_pose(model, ws, zero, 1).inverse();
  const Eigen::Vector3d g_world = t_wb.linear() * model.gravity();
  for (int i = 0; i < 3; ++i) m->opt.gravity[i] = g_world(i);
  // URDF has no rotor inertia; robot.yaml's armature goes on MuJoCo's dofs as on ident's M.
  const Eigen::VectorXd armature = model.armature();
  for (std::size_t j = 0; j < un; ++j)
    m->dof_armature[vadr[j]] = armature(static_cast<Eigen::Index>(j));

  // The tensor difference's worst effect on M (state independent) and on C dq (per state).
  double tol_m_tensor = 0.0;
  for (std::size_t j = 0; j < un; ++j) tol_m_tensor += static_cast<double>(j + 1) * d_inertia[j];
  auto tol_c_tensor = [&](const Eigen::VectorXd& dqs) {
    double t = 0.0, s = 0.0;
    for (std::size_t j = 0; j < un; ++j) {
      s += std::abs(dqs(static_cast<Eigen::Index>(j)));
      t += 1.5 * std::sqrt(static_cast<double>(j + 1)) * d_inertia[j] * s * s;
    }
    return t;
  };

  // Random states inside the URDF limits (or +-pi / +-2 rad/s where none are given).
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };

  std::vector<mjtNum> full(static_cast<std::size_t>(m->nv) * static_cast<std::size_t>(m->nv));
  Eigen::MatrixXd m_mj(nn, nn);
  Eigen::VectorXd bias_mj(nn), q(nn), dq(nn);
  Worst worst_pose, worst_m, worst_bias, worst_g;

  for (int k = 0; k < kStates; ++k) {
    for (std::size_t j = 0; j < un; ++j) {
      const ident::BodyInfo& bi = model.bodies()[j];
      double lo = -kPi, hi = kPi;
      if (bi.lower && bi.upper && std::isfinite(*bi.lower) && std::isfinite(*bi.upper) &&
          *bi.lower < *bi.upper) {
        lo = *bi.lower;
        hi = *bi.upper;
      }
      const double vmax =
          (bi.velocity_limit && *bi.velocity_limit > 0.0) ? *bi.velocity_limit : 2.0;
      q(static_cast<Eigen::Index>(j)) = uniform(lo, hi);
      dq(static_cast<Eigen::Index>(j)) = uniform(-vmax, vmax);
    }

    // Kinematics: the body of every joint, in MuJoCo's world.
    set_state(q, dq);
    for (std::size_t j = 0; j < un; ++j) {
      const double e = pose_error(mj_body_pose(d, body[j]),
                                  t_wb * ident::body_pose(model, ws, q, static_cast<int>(j) + 1));
      worst_pose.update(e, kTolPose, 1.0, k, q, dq);
    }

    // M(q), armature included.
    mj_fullM(m, full.data(), d->qM);
    for (std::size_t r = 0; r < un; ++r)
      for (std::size_t c = 0; c < un; ++c)
        m_mj(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) =
            full[static_cast<std::size_t>(vadr[r]) * static_cast<std::size_t>(m->nv) +
                 static_cast<std::size_t>(vadr[c])];
    ident::compute_mass_matrix(model, ws, q);
    worst_m.update((ws.M - m_mj).norm(), kRel * m_mj.norm() + tol_m_tensor, m_mj.norm(), k, q, dq);

    // g(q) + C(q,dq) dq.
    for (std::size_t j = 0; j < un; ++j)
      bias_mj(static_cast<Eigen::Index>(j)) = d->qfrc_bias[vadr[j]];
    ident::compute_gravity(model, ws, q);
    ident::compute_coriolis(model, ws, q, dq);
    const double scale_bias = std::max(ws.g.norm() + ws.c.norm(), kBiasFloor);
    worst_bias.update((ws.g + ws.c - bias_mj).norm(), kRel * scale_bias + tol_c_tensor(dq),
                      scale_bias, k, q, dq);

    // g(q) alone (qvel = 0).
    set_state(q, zero);
    for (std::size_t j = 0; j < un; ++j)
      bias_mj(static_cast<Eigen::Index>(j)) = d->qfrc_bias[vadr[j]];
    const double scale_g = std::max(ws.g.norm(), kBiasFloor);
    worst_g.update((ws.g - bias_mj).norm(), kRel * scale_g, scale_g, k, q, zero);
  }

  double max_di = 0.0;
  for (double x : d_inertia) max_di = std::max(max_di, x);
  std::printf(
      "[mujoco crosscheck] %s: n=%d, %d states; max |dI| %.1e kg*m^2; pose %.1e m; "
      "M %.1e kg*m^2 (%.1e rel, tol %.1e); g+Cdq %.1e N*m (%.1e rel, tol %.1e); "
      "g %.1e N*m (%.1e rel, tol %.1e)\n",
      label.c_str(), n, kStates, max_di, worst_pose.err, worst_m.err, worst_m.err / worst_m.scale,
      worst_m.tol, worst_bias.err, worst_bias.err / worst_bias.scale, worst_bias.tol, worst_g.err,
      worst_g.err / worst_g.scale, worst_g.tol);

  {
    INFO("worst pose at state " << worst_pose.state << ", q = " << vec_str(worst_pose.q));
    CHECK(worst_pose.err <= worst_pose.tol);
  }
  {
    INFO("worst M at state " << worst_m.state << ", q = " << vec_str(worst_m.q));
    CHECK(worst_m.err <= worst_m.tol);
  }
  {
    INFO("worst g + C dq at state " << worst_bias.state << ", q = " << vec_str(worst_bias.q)
                                    << ", dq = " << vec_str(worst_bias.dq));
    CHECK(worst_bias.err <= worst_bias.tol);
  }
  {
    INFO("worst g at state " << worst_g.state << ", q = " << vec_str(worst_g.q));
    CHECK(worst_g.err <= worst_g.tol);
  }
}

}  // namespace

TEST_CASE("ident dynamics agree with MuJoCo on every shipped model", "[model][mujoco]") {
  const std::vector<fs::path> models = shipped_models();
  REQUIRE(!models.empty());
  for (const fs::path& yaml : models) {
    DYNAMIC_SECTION(yaml.parent_path().filename().string()) { crosscheck(yaml); }
  }
}

TEST_CASE("ident dynamics agree with MuJoCo on the real robots' URDFs", "[model][mujoco]") {
  const fs::path shared(IDENT_SHARED_DATA);
  const std::vector<fs::path> robots = {shared / "ur10e" / "ur10e.robot.yaml",
                                        shared / "panda" / "panda.robot.yaml"};
  for (const fs::path& yaml : robots) {
    DYNAMIC_SECTION(yaml.parent_path().filename().string()) {
      if (!fs::is_regular_file(yaml)) {
        WARN("skipped: " << yaml.string() << " not found (real recordings are optional)");
      } else {
        crosscheck(yaml);
      }
    }
  }
}
