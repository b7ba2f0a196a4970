#include "ident/sim/friction_truth.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>

#include "ident/core/error.hpp"
#include "ident/observe/friction_yaml.hpp"
#include "yaml/strict_yaml.hpp"

namespace ident::sim {

FrictionBranch JointFriction::at_temperature(int dir, double temperature) const {
  FrictionBranch b = dir > 0 ? positive : negative;
  const double dT = std::isfinite(temperature) ? temperature - reference_temperature : 0.0;
  // dT == 0 leaves every parameter bit-identical (a log without a temperature model).
  if (dT != 0.0) {
    const FrictionCoefficients& c = b.temperature;
    b.coulomb += c.coulomb * dT;
    b.static_friction += c.static_friction * dT;
    for (std::size_t i = 0; i < 3; ++i) b.viscous[i] += c.viscous[i] * dT;
  }
  return b;
}

double JointFriction::slip(double dq, double temperature, double load_torque) const {
  if (dq == 0.0) return 0.0;
  const FrictionBranch b = at_temperature(dq > 0.0 ? 1 : -1, temperature);
  const double s = dq > 0.0 ? 1.0 : -1.0;
  double tc = b.coulomb;
  if (b.load != 0.0) tc += b.load * std::abs(load_torque);
  double level = tc;
  if (b.stribeck_velocity > 0.0) {
    const double x = dq / b.stribeck_velocity;
    // delta = 2 as x * x: the same bits as before the exponent was an option.
    const double w =
        b.stribeck_exponent == 2.0 ? x * x : std::pow(std::abs(x), b.stribeck_exponent);
    level += (b.static_friction - tc) * std::exp(-w);
  }
  const double even = form == FrictionForm::kPaper ? dq * dq : dq * std::abs(dq);
  return s * level + b.viscous[0] * dq * dq * dq + b.viscous[1] * even + b.viscous[2] * dq;
}

double JointFriction::breakaway(int dir, double temperature) const {
  return at_temperature(dir, temperature).static_friction;
}

FrictionTerms JointFriction::terms() const {
  FrictionTerms t;
  for (const FrictionBranch* b : {&positive, &negative}) {
    const FrictionCoefficients& c = b->temperature;
    t.stribeck = t.stribeck || b->stribeck_velocity > 0.0;
    t.temperature = t.temperature || c.coulomb != 0.0 || c.static_friction != 0.0 ||
                    c.viscous[0] != 0.0 || c.viscous[1] != 0.0 || c.viscous[2] != 0.0;
    t.load = t.load || b->load != 0.0;
  }
  return t;
}

const char* form_name(FrictionForm f) { return enum_name(f); }

namespace {

/// `terms: [stribeck, temperature, load]` of a truth.yaml's friction block (any subset, no
/// repeats).
FrictionTerms read_terms(const yaml::Node& node) {
  if (!node.is_sequence()) node.fail("expected a list of terms: stribeck, temperature, load");
  FrictionTerms t;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const yaml::Node e = node.at(i);
    const std::string name = e.as_one_of({"stribeck", "temperature", "load"});
    bool& flag = name == "stribeck" ? t.stribeck : name == "temperature" ? t.temperature : t.load;
    if (flag) e.fail("'" + name + "' is listed twice");
    flag = true;
  }
  return t;
}

/// One branch {coulomb, static, viscous, and stribeck_velocity without terms, or the keys of
/// the terms listed} of a truth.yaml joint (whole_joint: the joint's own mapping, with its name
/// and reference_temperature).
FrictionBranch read_branch(const yaml::Node& b, bool whole_joint, bool with_terms,
                           const FrictionTerms& terms) {
  if (!b.is_map()) b.fail("expected a mapping with keys coulomb, static, viscous");
  std::vector<std::string> keys{"coulomb", "static", "viscous"};
  if (whole_joint) keys.insert(keys.begin(), "name");
  if (!with_terms) keys.emplace_back("stribeck_velocity");
  const std::vector<std::pair<const char*, bool>> term_keys{
      {"stribeck", terms.stribeck}, {"temperature", terms.temperature}, {"load", terms.load}};
  for (const auto& [key, on] : term_keys) {
    if (on) keys.emplace_back(key);
  }
  if (whole_joint && terms.temperature) keys.emplace_back("reference_temperature");
  // A term's key without the term listed is a mistake in the file, not an unknown key.
  for (const auto& [key, on] : term_keys) {
    if (on) continue;
    if (const auto k = b.find(key)) {
      k->fail(fmt::format("the '{}' term is not in friction.terms{}", key,
                          with_terms ? "" : " (no terms: list)"));
    }
  }
  b.check_keys(keys);
  FrictionBranch r;
  r.coulomb = b.get("coulomb").as_finite();
  r.static_friction = b.get("static").as_finite();
  const Eigen::VectorXd v = b.get("viscous").as_vector(3, " [b1, b2, b3]");
  r.viscous = {v[0], v[1], v[2]};
  if (const auto vs = b.find("stribeck_velocity")) r.stribeck_velocity = vs->as_finite();
  if (terms.stribeck) {
    const yaml::Node st = b.get("stribeck");
    if (!st.is_map()) st.fail("expected {velocity: v_s, exponent: delta}");
    st.check_keys({"velocity", "exponent"});
    r.stribeck_velocity = st.get("velocity").as_finite();
    r.stribeck_exponent = st.get("exponent").as_finite();
    if (!(r.stribeck_velocity > 0.0)) st.get("velocity").fail("must be > 0");
    if (!(r.stribeck_exponent > 0.0)) st.get("exponent").fail("must be > 0");
  }
  if (terms.temperature) {
    const yaml::Node tn = b.get("temperature");
    if (!tn.is_map()) tn.fail("expected {coulomb, static, viscous: [b1, b2, b3]} per °C");
    tn.check_keys({"coulomb", "static", "viscous"});
    r.temperature.coulomb = tn.get("coulomb").as_finite();
    r.temperature.static_friction = tn.get("static").as_finite();
    const Eigen::VectorXd tv = tn.get("viscous").as_vector(3, " [b1, b2, b3] per °C");
    r.temperature.viscous = {tv[0], tv[1], tv[2]};
  }
  if (terms.load) {
    r.load = b.get("load").as_finite();
    if (r.load < 0.0) b.get("load").fail("must be >= 0");
  }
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
        // The terms the fit had (friction.yaml's keys of the same names).
        if (ff.terms.stribeck) {
          b.stribeck_velocity = s.stribeck_velocity;
          b.stribeck_exponent = s.stribeck_exponent;
        }
        if (ff.terms.temperature) b.temperature = s.temperature;
        if (ff.terms.load) b.load = s.load;
        const FrictionCoefficients& c = b.temperature;
        if (!std::isfinite(b.stribeck_velocity) || !std::isfinite(b.stribeck_exponent) ||
            !std::isfinite(c.coulomb) || !std::isfinite(c.static_friction) ||
            !std::isfinite(c.viscous[0]) || !std::isfinite(c.viscous[1]) ||
            !std::isfinite(c.viscous[2]) || !std::isfinite(b.load)) {
          throw InputError(fmt::format(
              "{}: joint '{}': a term's parameter is null (not identified): cannot simulate it",
              path, j.name));
        }
        return b;
      };
      f.positive = side(j.params.positive);
      f.negative = f.form == FrictionForm::kAsymmetric ? side(j.params.negative) : f.positive;
      if (ff.terms.temperature) {
        f.reference_temperature = j.params.reference_temperature;
        if (!std::isfinite(f.reference_temperature)) {
          throw InputError(
              fmt::format("{}: joint '{}': reference_temperature is not finite", path, j.name));
        }
      }
      by_name[f.name] = f;
    }
  } else {
    const yaml::Node fr = root.get("friction");
    if (!fr.is_map()) fr.fail("expected the friction block (keys of friction.yaml)");
    fr.check_keys({"format", "model", "terms", "joints"});
    const auto terms_node = fr.find("terms");
    const FrictionTerms terms = terms_node ? read_terms(*terms_node) : FrictionTerms{};
    const bool with_terms = terms_node.has_value();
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
        if (terms.temperature) {
          jn.check_keys({"name", "reference_temperature", "positive", "negative"});
        } else {
          jn.check_keys({"name", "positive", "negative"});
        }
        f.positive = read_branch(jn.get("positive"), false, with_terms, terms);
        f.negative = read_branch(jn.get("negative"), false, with_terms, terms);
      } else {
        f.positive = f.negative = read_branch(jn, true, with_terms, terms);
      }
      if (terms.temperature) f.reference_temperature = jn.get("reference_temperature").as_finite();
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
