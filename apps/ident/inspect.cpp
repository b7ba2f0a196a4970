// ident inspect: the robot as the toolkit sees it, and its dynamics at one state.

#include <fmt/format.h>

#include <cstdio>

#include "commands.hpp"
#include "ident/model/dynamics.hpp"
#include "ident/model/robot_model.hpp"

namespace ident::app {
namespace {

Eigen::VectorXd state_vector(const std::vector<double>& v, int n, const char* flag) {
  if (v.empty()) return Eigen::VectorXd::Zero(n);
  if (static_cast<int>(v.size()) != n) {
    throw UsageError(
        fmt::format("{}: expected {} values (one per joint), got {}", flag, n, v.size()));
  }
  return Eigen::Map<const Eigen::VectorXd>(v.data(), n);
}

std::string yaml_list(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += fmt::format("{}{}", i ? ", " : "", v[i]);
  return s + "]";
}

std::string text_row(const Eigen::VectorXd& v) {
  std::string s;
  for (Eigen::Index i = 0; i < v.size(); ++i) s += fmt::format(" {:>11.5g}", v[i]);
  return s;
}

void print_yaml(const RobotModel& model, const DynamicsWorkspace& ws, const Eigen::VectorXd& q,
                const Eigen::VectorXd& dq) {
  std::string out = "format: ident-inspect/1\n";
  out += fmt::format("robot: {}\ndof: {}\njoints: [", model.robot_yaml_path(), model.dof());
  for (int j = 0; j < model.dof(); ++j)
    out += fmt::format("{}{}", j ? ", " : "", model.drives()[static_cast<std::size_t>(j)].name);
  out += "]\n";
  out += fmt::format("total_mass: {}\n", model.total_mass());
  out += "q: " + yaml_list(q) + "\n";
  out += "dq: " + yaml_list(dq) + "\n";
  out += "M:\n";
  for (Eigen::Index i = 0; i < ws.M.rows(); ++i)
    out += "  - " + yaml_list(ws.M.row(i).transpose()) + "\n";
  out += "g: " + yaml_list(ws.g) + "\n";
  out += "c: " + yaml_list(ws.c) + "\n";
  out += "ct: " + yaml_list(ws.ct) + "\n";
  out += "p: " + yaml_list(ws.p) + "\n";
  out += fmt::format("kinetic_energy: {}\npotential_energy: {}\n", ws.kinetic, ws.potential);
  std::fputs(out.c_str(), stdout);
}

void print_text(const RobotModel& model, const DynamicsWorkspace& ws, const Eigen::VectorXd& q,
                const Eigen::VectorXd& dq) {
  std::string out;
  out += fmt::format("robot   {}\nurdf    {}\n", model.robot_yaml_path(), model.urdf_path());
  out += fmt::format("chain   {} -> {}: {} joints, moving mass {:.3f} kg, reach <= {:.3f} m\n\n",
                     model.base_link(), model.tip_link(), model.dof(), model.total_mass(),
                     model.reach());
  out += fmt::format("  {:>2}  {:<22} {:<9} {:<18} {:>9}  {:<26} {:>9} {:>10} {:>9}\n", "j",
                     "joint", "type", "link", "mass kg", "com (body frame) m", "armature",
                     "gain N·m/A", "limit N·m");
  for (int j = 0; j < model.dof(); ++j) {
    const BodyInfo& b = model.bodies()[static_cast<std::size_t>(j)];
    const JointDrive& d = model.drives()[static_cast<std::size_t>(j)];
    const auto gain = d.current_gain();
    out += fmt::format(
        "  {:>2}  {:<22} {:<9} {:<18} {:>9.4f}  [{:>7.4f} {:>7.4f} {:>7.4f}] {:>9.4g} {:>10} "
        "{:>9}\n",
        j + 1, b.joint, b.type == JointType::kRevolute ? "revolute" : "prismatic", b.link, b.mass,
        b.com.x(), b.com.y(), b.com.z(), d.armature, gain ? fmt::format("{:.4g}", *gain) : "-",
        d.torque_limit ? fmt::format("{:.4g}", *d.torque_limit) : "-");
    if (!b.folded_links.empty()) {
      std::string links;
      for (const auto& l : b.folded_links) links += (links.empty() ? "" : ", ") + l;
      out += fmt::format("      folded into {}: {}\n", b.link, links);
    }
  }
  for (const auto& note : model.notes()) out += "  note: " + note + "\n";
  out += fmt::format("\nstate\n  q  [rad]  {}\n  dq [rad/s]{}\n", text_row(q), text_row(dq));
  out += "\nM(q) [kg·m²]\n";
  for (Eigen::Index i = 0; i < ws.M.rows(); ++i)
    out += " " + text_row(ws.M.row(i).transpose()) + "\n";
  out += "\n  g(q)          [N·m]  " + text_row(ws.g) + "\n";
  out += "  C(q,dq) dq    [N·m]  " + text_row(ws.c) + "\n";
  out += "  C^T(q,dq) dq  [N·m]  " + text_row(ws.ct) + "\n";
  out += "  p = M dq    [N·m·s]  " + text_row(ws.p) + "\n";
  out += fmt::format(
      "\n  kinetic energy {:.6g} J, potential energy {:.6g} J (zero at the base origin)\n",
      ws.kinetic, ws.potential);
  std::fputs(out.c_str(), stdout);
}

}  // namespace

int run_inspect(const InspectOptions& opt) {
  const RobotModel model = RobotModel::load(opt.robot);
  const Eigen::VectorXd q = state_vector(opt.q, model.dof(), "--q");
  const Eigen::VectorXd dq = state_vector(opt.dq, model.dof(), "--dq");
  if (!q.allFinite() || !dq.allFinite()) throw UsageError("--q/--dq: values must be finite");
  DynamicsWorkspace ws(model);
  compute_dynamics(model, ws, q, dq);
  if (opt.format == "yaml") {
    print_yaml(model, ws, q, dq);
  } else {
    print_text(model, ws, q, dq);
  }
  return 0;
}

}  // namespace ident::app
