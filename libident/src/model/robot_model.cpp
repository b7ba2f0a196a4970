// robot.yaml + URDF -> RobotModel (docs/formats.md).
//
// The URDF is parsed by urdfdom; the KDL chain is built here (no kdl_parser): one KDL segment per
// movable joint of the path base_link -> tip_link, whose inertia is the composite of every link
// rigidly attached to that joint's child link (fixed joints folded; movable side branches folded
// at their zero position, with a note).

#include <console_bridge/console.h>
#include <kdl/chaindynparam.hpp>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <algorithm>
#include <map>
#include <set>
#include <sstream>

#include "ident/core/error.hpp"
#include "ident/model/dynamics.hpp"
#include "robot_model_impl.hpp"
#include "yaml/strict_yaml.hpp"

namespace ident {
namespace {

// ---------------------------------------------------------------------------------------------
// robot.yaml

std::optional<double> get_positive(const yaml::Node& joint, const char* key,
                                   bool allow_zero = false) {
  const std::optional<yaml::Node> n = joint.find(key);
  if (!n) return std::nullopt;
  const double v = n->as_finite();
  if (v < 0.0 || (!allow_zero && v == 0.0)) {
    n->fail(fmt::format("must be {}, got {}", allow_zero ? "non-negative" : "positive", v));
  }
  return v;
}

struct YamlRobot {
  std::string urdf;
  std::string base_link, tip_link;
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};
  std::vector<JointDrive> drives;
  std::vector<yaml::Node> joint_nodes;  // for error places
  std::optional<yaml::Node> base_node, tip_node, joints_node;
};

YamlRobot parse_robot_yaml(const std::string& path) {
  const yaml::Node root = yaml::load_file(path, "ident-robot/1");
  if (!root.is_map()) {
    root.fail("expected a mapping with keys format, urdf, base_link, tip_link, joints");
  }
  root.check_keys({"format", "urdf", "base_link", "tip_link", "gravity", "joints"});
  const yaml::Node format = root.get("format");
  if (format.as_string() != "ident-robot/1") {
    format.fail("expected 'ident-robot/1', got '" + format.scalar() + "'");
  }
  YamlRobot r;
  r.urdf = root.get("urdf").as_string();
  r.base_node = root.get("base_link");
  r.tip_node = root.get("tip_link");
  r.base_link = r.base_node->as_string();
  r.tip_link = r.tip_node->as_string();
  if (const auto g = root.find("gravity")) r.gravity = g->as_vector(3, " (m/s², base frame)");
  r.joints_node = root.get("joints");
  const yaml::Node& joints = *r.joints_node;
  if (!joints.is_sequence() || joints.size() == 0) {
    joints.fail("expected a non-empty list, one entry per movable joint");
  }
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const yaml::Node j = joints.at(i);
    if (!j.is_map()) j.fail("expected a mapping with at least 'name'");
    j.check_keys(
        {"name", "gear_ratio", "torque_constant", "drive_gain", "armature", "torque_limit"});
    JointDrive d;
    d.name = j.get("name").as_string();
    d.gear_ratio = get_positive(j, "gear_ratio");
    d.torque_constant = get_positive(j, "torque_constant");
    if (const auto g = j.find("drive_gain")) {
      d.drive_gain = g->as_finite();
      if (*d.drive_gain == 0.0) g->fail("must be non-zero (N·m/A at the joint)");
      if (d.gear_ratio || d.torque_constant) {
        g->fail("give either drive_gain or gear_ratio with torque_constant, not both");
      }
    }
    d.armature = get_positive(j, "armature", /*allow_zero=*/true).value_or(0.0);
    d.torque_limit = get_positive(j, "torque_limit");
    for (std::size_t k = 0; k < r.drives.size(); ++k) {
      if (r.drives[k].name == d.name) {
        j.get("name").fail(fmt::format("joint '{}' listed twice (also joints[{}])", d.name, k));
      }
    }
    r.drives.push_back(d);
    r.joint_nodes.push_back(j);
  }
  return r;
}

// ---------------------------------------------------------------------------------------------
// URDF

/// Collects urdfdom's console messages so a parse failure can say why, in one line.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN && first_error.empty()) first_error = text;
  }
  std::string first_error;
};

std::string one_line(std::string s) {
  for (char& ch : s) {
    if (ch == '\n' || ch == '\r') ch = ' ';
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

urdf::ModelInterfaceSharedPtr parse_urdf(const std::string& path, const std::string& yaml_path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_input_error(yaml_path, 0, 0, fmt::format("key 'urdf': cannot open '{}'", path));
  std::stringstream ss;
  ss << in.rdbuf();
  // urdfdom's XML parser (TinyXML) recurses once per nesting level: a deeply nested (hostile or
  // broken) file would overflow the stack. No URDF nests deeper than a few levels.
  {
    const std::string& text = ss.str();
    int depth = 0, max_depth = 0;
    for (std::size_t i = 0; i + 1 < text.size(); ++i) {
      if (text[i] != '<') continue;
      const char next = text[i + 1];
      if (next == '/') {
        --depth;
      } else if (next != '?' && next != '!') {
        const std::size_t close = text.find('>', i);
        if (close == std::string::npos) break;
        if (text[close - 1] != '/') max_depth = std::max(max_depth, ++depth);
        i = close;
      }
    }
    if (max_depth > 64)
      throw_input_error(
          path, 0, 0,
          fmt::format(
              "not a valid URDF: XML elements nested {} levels deep (a URDF needs fewer than 10)",
              max_depth));
  }
  CapturingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(ss.str());
  } catch (const std::exception& e) {
    handler.first_error = e.what();
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model || !handler.first_error.empty()) {  // urdfdom logs some errors (a bad number in
                                                 // <inertia>) and still returns a model
    throw_input_error(path, 0, 0,
                      "not a valid URDF: " + (handler.first_error.empty()
                                                  ? std::string("urdfdom could not parse it")
                                                  : one_line(handler.first_error)));
  }
  return model;
}

Eigen::Isometry3d to_iso(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return t;
}

bool is_movable(const urdf::Joint& j) {
  return j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS ||
         j.type == urdf::Joint::PRISMATIC;
}

const char* type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FIXED:
      return "fixed";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    default:
      return "unknown";
  }
}

/// Mass, com and inertia about the com of one link, in the link frame; validated.
struct LinkInertia {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};

/// `notes` receives non-fatal findings (an inertia that violates the triangle inequality is not a
/// rigid body's, but manufacturers' URDFs carry such values and the dynamics still work).
LinkInertia link_inertia(const urdf::Link& link, const std::string& urdf_path,
                         std::vector<std::string>& notes) {
  LinkInertia li;
  if (!link.inertial) return li;
  const urdf::Inertial& in = *link.inertial;
  if (!(in.mass > 0.0) || !std::isfinite(in.mass)) {
    throw_input_error(
        urdf_path, 0, 0,
        fmt::format(
            "link '{}': mass must be positive, got {} (omit <inertial> for a massless frame)",
            link.name, in.mass));
  }
  Eigen::Matrix3d i;
  i << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!i.allFinite())
    throw_input_error(urdf_path, 0, 0, fmt::format("link '{}': inertia is not finite", link.name));
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(i);
  const Eigen::Vector3d ev = es.eigenvalues();  // ascending
  const double tol = 1e-9 * std::max(ev.cwiseAbs().maxCoeff(), 1e-12);
  if (ev[0] < -tol) {
    throw_input_error(urdf_path, 0, 0,
                      fmt::format("link '{}': inertia is not positive semi-definite (principal "
                                  "moments {:.6g}, {:.6g}, {:.6g} kg·m²)",
                                  link.name, ev[0], ev[1], ev[2]));
  }
  if (ev[0] + ev[1] < ev[2] - tol) {
    notes.push_back(
        fmt::format("link '{}': inertia violates the triangle inequality (principal moments {:.6g} "
                    "+ {:.6g} < {:.6g} kg·m²): not a physical rigid body; used as given",
                    link.name, ev[0], ev[1], ev[2]));
  }
  const Eigen::Isometry3d t = to_iso(in.origin);
  li.mass = in.mass;
  li.com = t.translation();
  li.inertia = t.linear() * i * t.linear().transpose();
  return li;
}

/// Adds a link's inertia (given in the link frame, at pose `t` in the body frame) to a body.
void accumulate(BodyInfo& b, const LinkInertia& li, const Eigen::Isometry3d& t) {
  if (li.mass <= 0.0) return;
  const Eigen::Vector3d c = t * li.com;
  const Eigen::Matrix3d ic = t.linear() * li.inertia * t.linear().transpose();
  const double m = b.mass + li.mass;
  const Eigen::Vector3d com = (b.mass * b.com + li.mass * c) / m;
  auto shift = [](double mass, const Eigen::Vector3d& d) {  // parallel-axis term m([d]^T[d])
    return mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  };
  b.inertia_com = b.inertia_com + shift(b.mass, b.com - com) + ic + shift(li.mass, c - com);
  b.mass = m;
  b.com = com;
}

KDL::Frame to_kdl(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d& r = t.linear();
  return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0),
                                  r(2, 1), r(2, 2)),
                    KDL::Vector(t.translation().x(), t.translation().y(), t.translation().z()));
}

}  // namespace

namespace {
// KDL chain: segment k has the joint at its base (origin and axis in body k-1's frame),
// f_tip = body k-1 -> joint frame at q = 0, inertia of body k in body k's frame; also the reach.
void build_chain(RobotModel::Impl& m) {
  m.chain = KDL::Chain();
  m.reach = 0.0;
  for (std::size_t k = 0; k < m.bodies.size(); ++k) {
    const BodyInfo& b = m.bodies[k];
    const KDL::Frame f = to_kdl(b.parent_to_joint);
    const KDL::Vector axis(b.axis_in_parent.x(), b.axis_in_parent.y(), b.axis_in_parent.z());
    const KDL::Joint joint(
        b.joint, f.p, axis,
        b.type == JointType::kPrismatic ? KDL::Joint::TransAxis : KDL::Joint::RotAxis, 1.0, 0.0,
        m.drives[k].armature);
    const Eigen::Matrix3d& i = b.inertia_com;
    const KDL::RigidBodyInertia inertia(
        b.mass, KDL::Vector(b.com.x(), b.com.y(), b.com.z()),
        KDL::RotationalInertia(i(0, 0), i(1, 1), i(2, 2), i(0, 1), i(0, 2), i(1, 2)));
    m.chain.addSegment(KDL::Segment(b.link, joint, f, inertia));
    m.reach += b.parent_to_joint.translation().norm();
  }
}
}  // namespace

RobotModel RobotModel::with_payload(double mass, const Eigen::Vector3d& com,
                                    const Eigen::Matrix3d& inertia_com) const {
  if (!(mass >= 0.0) || !std::isfinite(mass))
    throw InputError(fmt::format("payload: mass must be >= 0, got {}", mass));
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 *
                                                          (inertia_com + inertia_com.transpose()));
  const Eigen::Vector3d ev = es.eigenvalues();
  const double tol = 1e-9 * std::max(ev.cwiseAbs().maxCoeff(), 1e-12);
  if (!inertia_com.allFinite() || !com.allFinite() || ev[0] < -tol || ev[0] + ev[1] < ev[2] - tol) {
    throw InputError(
        "payload: inertia is not physical (needs positive semi-definite and the triangle "
        "inequalities)");
  }
  auto impl = std::make_shared<Impl>(*impl_);
  LinkInertia li;
  li.mass = mass;
  li.com = com;
  li.inertia = inertia_com;
  accumulate(impl->bodies.back(), li, impl->tip_offset);
  build_chain(*impl);
  impl->reach += impl->tip_offset.translation().norm();
  impl->notes.push_back(
      fmt::format("payload of {} kg at [{}, {}, {}] m (tip frame) folded into '{}'", mass, com.x(),
                  com.y(), com.z(), impl->bodies.back().link));
  return RobotModel(std::move(impl));
}

RobotModel RobotModel::without_armature() const {
  auto impl = std::make_shared<Impl>(*impl_);
  for (JointDrive& d : impl->drives) d.armature = 0.0;
  build_chain(*impl);
  impl->reach += impl->tip_offset.translation().norm();
  return RobotModel(std::move(impl));
}

std::optional<double> JointDrive::current_gain() const {
  if (drive_gain) return drive_gain;
  if (gear_ratio && torque_constant) return *gear_ratio * *torque_constant;
  return std::nullopt;
}

namespace {

/// The URDF's joints on the path base_link -> tip_link, base first (of every type).
std::vector<urdf::JointConstSharedPtr> chain_path(const urdf::ModelInterface& urdf,
                                                  const YamlRobot& y, const std::string& up) {
  const auto base = urdf.getLink(y.base_link);
  if (!base) y.base_node->fail(fmt::format("no link '{}' in {}", y.base_link, up));
  const auto tip = urdf.getLink(y.tip_link);
  if (!tip) y.tip_node->fail(fmt::format("no link '{}' in {}", y.tip_link, up));
  // Path tip -> base through parent joints.
  std::vector<urdf::JointConstSharedPtr> path;
  for (urdf::LinkConstSharedPtr l = tip; l->name != y.base_link;) {
    if (!l->parent_joint) {
      y.tip_node->fail(fmt::format(
          "the chain from '{}' up the URDF reaches the root '{}' without passing base_link '{}'",
          y.tip_link, l->name, y.base_link));
    }
    path.push_back(l->parent_joint);
    l = urdf.getLink(l->parent_joint->parent_link_name);
    if (!l)
      throw_input_error(up, 0, 0,
                        fmt::format("joint '{}': parent link missing", path.back()->name));
    if (path.size() > urdf.links_.size())
      throw_input_error(up, 0, 0, "the link tree contains a loop");
  }
  std::reverse(path.begin(), path.end());
  return path;
}

/// The movable joints of `path`, checked against robot.yaml's joints: supported types, the same
/// count, the same names in the same order.
std::vector<urdf::JointConstSharedPtr> movable_joints(
    const std::vector<urdf::JointConstSharedPtr>& path, const YamlRobot& y, const std::string& up) {
  std::vector<urdf::JointConstSharedPtr> movable;
  for (const auto& j : path) {
    if (j->type == urdf::Joint::FLOATING || j->type == urdf::Joint::PLANAR ||
        j->type == urdf::Joint::UNKNOWN) {
      throw_input_error(up, 0, 0,
                        fmt::format("joint '{}' on the chain {} -> {} is {}: only revolute, "
                                    "continuous, prismatic and fixed joints are supported",
                                    j->name, y.base_link, y.tip_link, type_name(j->type)));
    }
    if (is_movable(*j)) movable.push_back(j);
  }
  if (movable.empty()) {
    y.tip_node->fail(
        fmt::format("the chain {} -> {} has no movable joint", y.base_link, y.tip_link));
  }
  if (movable.size() != y.drives.size()) {
    std::string names;
    for (const auto& j : movable) names += (names.empty() ? "" : ", ") + j->name;
    y.joints_node->fail(
        fmt::format("lists {} joints, but the chain {} -> {} has {} movable joints: {}",
                    y.drives.size(), y.base_link, y.tip_link, movable.size(), names));
  }
  for (std::size_t i = 0; i < movable.size(); ++i) {
    if (movable[i]->name != y.drives[i].name) {
      y.joint_nodes[i].get("name").fail(
          fmt::format("expected '{}' (joint {} of the chain, base to tip), got '{}'",
                      movable[i]->name, i + 1, y.drives[i].name));
    }
  }
  return movable;
}

/// Walks the rigid group of `root`: from it across fixed joints and side-branch movable joints
/// (locked at 0, with a note), never across a joint in `chain_joints`. `poses` receives each link's
/// pose in root's frame; `body`, when given, each link's inertia.
void fold_group(const urdf::ModelInterface& urdf, const std::set<std::string>& chain_joints,
                const urdf::LinkConstSharedPtr& root, const std::string& up,
                std::map<std::string, Eigen::Isometry3d>& poses, BodyInfo* body,
                std::vector<std::string>& notes) {
  std::vector<std::pair<urdf::LinkConstSharedPtr, Eigen::Isometry3d>> stack{
      {root, Eigen::Isometry3d::Identity()}};
  while (!stack.empty()) {
    auto [link, pose] = stack.back();
    stack.pop_back();
    if (!poses.emplace(link->name, pose).second)
      throw_input_error(up, 0, 0,
                        fmt::format("link '{}' is reached twice from '{}': the link tree "
                                    "contains a loop (a link with two parent joints)",
                                    link->name, root->name));
    if (body) {
      accumulate(*body, link_inertia(*link, up, notes), pose);
      if (link != root) body->folded_links.push_back(link->name);
    }
    for (const auto& cj : link->child_joints) {
      if (chain_joints.count(cj->name)) continue;
      const auto child = urdf.getLink(cj->child_link_name);
      if (!child) continue;
      if (is_movable(*cj) && body) {
        notes.push_back(fmt::format(
            "joint '{}' (off the chain) is treated as locked at 0; link '{}' is folded into '{}'",
            cj->name, child->name, root->name));
      }
      stack.emplace_back(child, pose * to_iso(cj->parent_to_joint_origin_transform));
    }
  }
}

/// The body of movable joint `j` before its links are folded in: names, type, the joint's pose
/// and axis in the previous body's frame (`parent_group`: that body's link poses), limits.
BodyInfo joint_body(const urdf::Joint& j,
                    const std::map<std::string, Eigen::Isometry3d>& parent_group,
                    const std::string& up) {
  BodyInfo b;
  b.link = j.child_link_name;
  b.joint = j.name;
  b.type = j.type == urdf::Joint::PRISMATIC ? JointType::kPrismatic : JointType::kRevolute;
  const auto parent_it = parent_group.find(j.parent_link_name);
  if (parent_it == parent_group.end())
    throw_input_error(
        up, 0, 0,
        fmt::format("joint '{}': parent link '{}' is not rigidly attached to the previous body",
                    j.name, j.parent_link_name));
  b.parent_to_joint = parent_it->second * to_iso(j.parent_to_joint_origin_transform);
  Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
  if (!(axis.norm() > 1e-9))
    throw_input_error(up, 0, 0, fmt::format("joint '{}': zero axis", j.name));
  axis.normalize();
  b.axis_in_parent = b.parent_to_joint.linear() * axis;
  if (j.limits && j.type != urdf::Joint::CONTINUOUS) {
    b.lower = j.limits->lower;
    b.upper = j.limits->upper;
  }
  if (j.limits && j.limits->velocity > 0) b.velocity_limit = j.limits->velocity;
  if (j.limits && j.limits->effort > 0) b.effort_limit = j.limits->effort;
  return b;
}

/// One body per movable joint: its joint and the composite inertia of its rigid group; the tip
/// link's pose in the last body's frame.
void fold_bodies(RobotModel::Impl& impl, const urdf::ModelInterface& urdf,
                 const std::vector<urdf::JointConstSharedPtr>& movable) {
  std::set<std::string> chain_joints;
  for (const auto& j : movable) chain_joints.insert(j->name);
  const std::size_t n = movable.size();
  std::vector<std::map<std::string, Eigen::Isometry3d>> group_pose(n + 1);
  fold_group(urdf, chain_joints, urdf.getLink(impl.base_link), impl.urdf, group_pose[0], nullptr,
             impl.notes);
  impl.bodies.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const urdf::Joint& j = *movable[k];
    impl.bodies[k] = joint_body(j, group_pose[k], impl.urdf);
    fold_group(urdf, chain_joints, urdf.getLink(j.child_link_name), impl.urdf, group_pose[k + 1],
               &impl.bodies[k], impl.notes);
  }
  impl.tip_offset = group_pose[n].at(impl.tip_link);
}

/// A chain whose M(q) is singular cannot be simulated or observed: says which joint carries
/// nothing.
void check_every_joint_moves_inertia(const RobotModel& model) {
  const Eigen::Index n = model.dof();
  DynamicsWorkspace ws(model);
  compute_mass_matrix(model, ws, Eigen::VectorXd::Zero(n));
  for (Eigen::Index k = 0; k < n; ++k) {
    if (!(ws.M(k, k) > 1e-12)) {
      throw_input_error(
          model.urdf_path(), 0, 0,
          fmt::format("joint '{}' moves no inertia (M[{}][{}] = 0 at q = 0): give the links after "
                      "it mass and inertia, or an armature in robot.yaml",
                      model.bodies()[static_cast<std::size_t>(k)].joint, k + 1, k + 1));
    }
  }
}

}  // namespace

RobotModel RobotModel::load(const std::string& robot_yaml) {
  const YamlRobot y = parse_robot_yaml(robot_yaml);
  auto impl = std::make_shared<Impl>();
  impl->robot_yaml = robot_yaml;
  std::filesystem::path urdf_path(y.urdf);
  if (urdf_path.is_relative())
    urdf_path = std::filesystem::path(robot_yaml).parent_path() / urdf_path;
  impl->urdf = urdf_path.lexically_normal().string();
  impl->base_link = y.base_link;
  impl->tip_link = y.tip_link;
  impl->gravity = y.gravity;
  impl->drives = y.drives;
  for (const yaml::Node& j : y.joint_nodes) impl->joint_places.emplace_back(j.line(), j.column());
  const auto urdf = parse_urdf(impl->urdf, robot_yaml);

  const std::vector<urdf::JointConstSharedPtr> movable =
      movable_joints(chain_path(*urdf, y, impl->urdf), y, impl->urdf);
  // Fold each movable joint's rigid group into one body. Traversal from the joint's child link
  // crosses fixed joints and side-branch movable joints, never the chain's next movable joint.
  fold_bodies(*impl, *urdf, movable);
  build_chain(*impl);
  impl->reach += impl->tip_offset.translation().norm();

  RobotModel model(std::move(impl));
  check_every_joint_moves_inertia(model);
  return model;
}

int RobotModel::dof() const { return static_cast<int>(impl_->bodies.size()); }
const std::string& RobotModel::robot_yaml_path() const { return impl_->robot_yaml; }
const std::string& RobotModel::urdf_path() const { return impl_->urdf; }
const std::string& RobotModel::base_link() const { return impl_->base_link; }
const std::string& RobotModel::tip_link() const { return impl_->tip_link; }
const Eigen::Vector3d& RobotModel::gravity() const { return impl_->gravity; }
const std::vector<JointDrive>& RobotModel::drives() const { return impl_->drives; }
const std::vector<BodyInfo>& RobotModel::bodies() const { return impl_->bodies; }
const Eigen::Isometry3d& RobotModel::tip_offset() const { return impl_->tip_offset; }
const std::vector<std::string>& RobotModel::notes() const { return impl_->notes; }
double RobotModel::reach() const { return impl_->reach; }

double RobotModel::total_mass() const {
  double m = 0.0;
  for (const auto& b : impl_->bodies) m += b.mass;
  return m;
}

Eigen::VectorXd RobotModel::current_gains() const {
  Eigen::VectorXd k(dof());
  for (int j = 0; j < dof(); ++j)
    k[j] = impl_->drives[static_cast<std::size_t>(j)].current_gain().value_or(std::nan(""));
  return k;
}

void RobotModel::require_current_gains(const std::string& needed_for) const {
  for (std::size_t j = 0; j < impl_->drives.size(); ++j) {
    const JointDrive& d = impl_->drives[j];
    if (d.current_gain()) continue;
    const auto [line, column] = j < impl_->joint_places.size()
                                    ? impl_->joint_places[j]
                                    : std::pair<std::size_t, std::size_t>{0, 0};
    throw_input_error(
        impl_->robot_yaml, line, column,
        fmt::format("key 'joints[{}]': joint '{}' has no drive gain (give gear_ratio and "
                    "torque_constant, or drive_gain, N·m/A): {}",
                    j, d.name, needed_for));
  }
}

Eigen::VectorXd RobotModel::armature() const {
  Eigen::VectorXd a(dof());
  for (int j = 0; j < dof(); ++j) a[j] = impl_->drives[static_cast<std::size_t>(j)].armature;
  return a;
}

Eigen::Matrix<double, 10, 1> body_inertial_parameters(double mass, const Eigen::Vector3d& com,
                                                      const Eigen::Matrix3d& inertia_com) {
  const Eigen::Matrix3d io = inertia_com + mass * (com.squaredNorm() * Eigen::Matrix3d::Identity() -
                                                   com * com.transpose());
  Eigen::Matrix<double, 10, 1> pi;
  pi << mass, mass * com, io(0, 0), io(0, 1), io(0, 2), io(1, 1), io(1, 2), io(2, 2);
  return pi;
}

Eigen::VectorXd RobotModel::inertial_parameters() const {
  const int n = dof();
  Eigen::VectorXd pi(11 * n);
  for (int k = 0; k < n; ++k) {
    const BodyInfo& b = impl_->bodies[static_cast<std::size_t>(k)];
    pi.segment<10>(10 * k) = body_inertial_parameters(b.mass, b.com, b.inertia_com);
    pi[10 * n + k] = impl_->drives[static_cast<std::size_t>(k)].armature;
  }
  return pi;
}

RobotModel RobotModel::with_inertial_parameters(const Eigen::VectorXd& pi) const {
  const int n = dof();
  if (pi.size() != 11 * n)
    throw_size_mismatch("with_inertial_parameters: pi size", static_cast<std::size_t>(11 * n),
                        static_cast<std::size_t>(pi.size()));
  auto impl = std::make_shared<Impl>(*impl_);
  for (int k = 0; k < n; ++k) {
    BodyInfo& b = impl->bodies[static_cast<std::size_t>(k)];
    const Eigen::Matrix<double, 10, 1> p = pi.segment<10>(10 * k);
    const double arm = pi[10 * n + k];
    if (!p.allFinite() || !std::isfinite(arm))
      throw std::invalid_argument(
          fmt::format("with_inertial_parameters: body '{}': non-finite parameter", b.link));
    if (!(p[0] > 0.0))
      throw std::invalid_argument(fmt::format(
          "with_inertial_parameters: body '{}': mass must be positive, got {}", b.link, p[0]));
    if (arm < 0.0)
      throw std::invalid_argument(fmt::format(
          "with_inertial_parameters: joint '{}': armature must be >= 0, got {}", b.joint, arm));
    const Eigen::Vector3d c = p.segment<3>(1) / p[0];
    Eigen::Matrix3d io;
    io << p[4], p[5], p[6], p[5], p[7], p[8], p[6], p[8], p[9];
    const Eigen::Matrix3d ic =
        io - p[0] * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(ic).eigenvalues();
    if (ev[0] < -1e-9 * std::max(ev.cwiseAbs().maxCoeff(), 1e-12)) {
      throw std::invalid_argument(
          fmt::format("with_inertial_parameters: body '{}': inertia about the centre of mass is "
                      "not positive semi-definite (principal moments {:.6g}, {:.6g}, {:.6g} kg·m²)",
                      b.link, ev[0], ev[1], ev[2]));
    }
    b.mass = p[0];
    b.com = c;
    b.inertia_com = ic;
    impl->drives[static_cast<std::size_t>(k)].armature = arm;
  }
  build_chain(*impl);
  impl->reach += impl->tip_offset.translation().norm();
  return RobotModel(std::move(impl));
}

}  // namespace ident
