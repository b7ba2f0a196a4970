#include "ident/sim/friction_truth.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>

#include "ident/core/error.hpp"
#include "ident/observe/friction_yaml.hpp"
#include "yaml/strict_yaml.hpp"

namespace ident::sim {

double JointFriction::slip(double dq) const {
  if (dq == 0.0) return 0.0;
  const FrictionBranch& b = dq > 0.0 ? positive : negative;
  const double s = dq > 0.0 ? 1.0 : -1.0;
  double level = b.coulomb;
  if (b.stribeck_velocity > 0.0) {
    const double x = dq / b.stribeck_velocity;
    level += (b.static_friction - b.coulomb) * std::exp(-x * x);
  }
  const double even = form == FrictionForm::kPaper ? dq * dq : dq * std::abs(dq);
  return s * level + b.viscous[0] * dq * dq * dq + b.viscous[1] * even + b.viscous[2] * dq;
}

const char* form_name(FrictionForm f) { return enum_name(f); }

namespace {

/// One branch {coulomb, static, viscous, stribeck_velocity} of a truth.yaml joint.
FrictionBranch read_branch(const yaml::Node& b, bool whole_joint) {
  if (!b.is_map()) b.fail("expected a mapping with keys coulomb, static, viscous");
  if (whole_joint) {
    b.check_keys({"name", "coulomb", "static", "viscous", "stribeck_velocity"});
  } else {
    b.check_keys({"coulomb", "static", "viscous", "stribeck_velocity"});
  }
  FrictionBranch r;
  r.coulomb = b.get("coulomb").as_finite();
  r.static_friction = b.get("static").as_finite();
  const Eigen::VectorXd v = b.get("viscous").as_vector(3, " [b1, b2, b3]");
  r.viscous = {v[0], v[1], v[2]};
  if (const auto vs = b.find("stribeck_velocity")) r.stribeck_velocity = vs->as_finite();
  if (r.coulomb < 0.0 || r.stribeck_velocity < 0.0)
    b.fail("coulomb and stribeck_velocity must be >= 0");
  if (r.static_friction < r.coulomb) b.get("static").fail("must be >= coulomb");
  return r;
}

FrictionForm form_of(FrictionModelType t) {
  return t == FrictionModelType::kPaper        ? FrictionForm::kPaper
         : t == FrictionModelType::kAsymmetric ? FrictionForm::kAsymmetric
                                               : FrictionForm::kOdd;
}

}  // namespace

std::vector<JointFriction> read_friction_truth(const std::string& path,
                                               const std::vector<std::string>& joint_names) {
  const yaml::Node root = yaml::load_file(path);
  if (!root.is_map())
    root.fail("expected a truth.yaml (ident-truth/1) or a friction.yaml (ident-friction/1)");
  const std::string format = root.get("format").as_one_of({"ident-truth/1", "ident-friction/1"});
  std::map<std::string, JointFriction> by_name;
  if (format == "ident-friction/1") {
    // A fit's friction.yaml: its own strict reader, then the parameters as a slip law.
    const FrictionFile ff = read_friction_yaml(path);
    for (const auto& j : ff.joints) {
      JointFriction f;
      f.name = j.name;
      f.form = form_of(ff.model);
      auto side = [&](const FrictionSide& s) {
        FrictionBranch b;
        b.coulomb = s.coulomb;
        b.static_friction = s.static_friction;
        b.viscous = s.viscous;
        if (!std::isfinite(b.coulomb) || !std::isfinite(b.static_friction) ||
            !std::isfinite(b.viscous[0]) || !std::isfinite(b.viscous[1]) ||
            !std::isfinite(b.viscous[2])) {
          throw InputError(fmt::format(
              "{}: joint '{}': a parameter is null (not identified): cannot simulate it", path,
              j.name));
        }
        if (b.coulomb < 0.0 || b.static_friction < b.coulomb) {
          throw InputError(fmt::format("{}: joint '{}': needs 0 <= coulomb <= static to simulate",
                                       path, j.name));
        }
        return b;
      };
      f.positive = side(j.params.positive);
      f.negative = f.form == FrictionForm::kAsymmetric ? side(j.params.negative) : f.positive;
      by_name[f.name] = f;
    }
  } else {
    const yaml::Node fr = root.get("friction");
    if (!fr.is_map()) fr.fail("expected the friction block (keys of friction.yaml)");
    fr.check_keys({"format", "model", "joints"});
    const std::string model = fr.get("model").as_one_of({"paper", "odd", "asymmetric"});
    const FrictionForm form = model == "paper"        ? FrictionForm::kPaper
                              : model == "asymmetric" ? FrictionForm::kAsymmetric
                                                      : FrictionForm::kOdd;
    const yaml::Node joints = fr.get("joints");
    if (!joints.is_sequence()) joints.fail("expected a list of joints");
    for (std::size_t i = 0; i < joints.size(); ++i) {
      const yaml::Node jn = joints.at(i);
      if (!jn.is_map()) jn.fail("expected a mapping");
      JointFriction f;
      f.name = jn.get("name").as_string();
      f.form = form;
      if (form == FrictionForm::kAsymmetric) {
        jn.check_keys({"name", "positive", "negative"});
        f.positive = read_branch(jn.get("positive"), false);
        f.negative = read_branch(jn.get("negative"), false);
      } else {
        f.positive = f.negative = read_branch(jn, true);
      }
      if (by_name.count(f.name) != 0) jn.get("name").fail("duplicate joint");
      by_name[f.name] = f;
    }
  }
  std::vector<JointFriction> out;
  for (const std::string& name : joint_names) {
    const auto it = by_name.find(name);
    if (it == by_name.end())
      throw InputError(fmt::format("{}: no friction for joint '{}'", path, name));
    out.push_back(it->second);
    by_name.erase(it);
  }
  if (!by_name.empty())
    throw InputError(
        fmt::format("{}: joint '{}' is not on the robot's chain", path, by_name.begin()->first));
  return out;
}

}  // namespace ident::sim
