// friction.yaml writer and strict reader (header: the format).

#include "ident/observe/friction_yaml.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <stdexcept>

#include "ident/core/atomic_file.hpp"
#include "ident/core/error.hpp"
#include "yaml/strict_yaml.hpp"

namespace ident {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------------------------------------
// Writing (numbers and strings: yaml/strict_yaml.hpp)

using yaml::number;
using yaml::quoted;
using yaml::str;

/// A parameter: NaN (not identifiable) is written `null`.
std::string param(double x) { return yaml::number_or_null(x); }

/// One side's keys "coulomb: .., static: .., viscous: [..]" and, with terms, "stribeck: {velocity,
/// exponent}", "temperature: {coulomb, static, viscous}" and "load: .." (flow style, no braces).
std::string side_body(const FrictionSide& s, const FrictionTerms& terms) {
  std::string y = fmt::format("coulomb: {}, static: {}, viscous: [{}, {}, {}]", param(s.coulomb),
                              param(s.static_friction), param(s.viscous[0]), param(s.viscous[1]),
                              param(s.viscous[2]));
  if (terms.stribeck) {
    y += fmt::format(", stribeck: {{velocity: {}, exponent: {}}}", param(s.stribeck_velocity),
                     param(s.stribeck_exponent));
  }
  if (terms.temperature) {
    const FrictionCoefficients& c = s.temperature;
    y += fmt::format(", temperature: {{coulomb: {}, static: {}, viscous: [{}, {}, {}]}}",
                     param(c.coulomb), param(c.static_friction), param(c.viscous[0]),
                     param(c.viscous[1]), param(c.viscous[2]));
  }
  if (terms.load) y += ", load: " + param(s.load);
  return y;
}

std::string side_flow(const FrictionSide& s, const FrictionTerms& terms) {
  return "{" + side_body(s, terms) + "}";
}

/// A list of counts "[a, b, c]".
std::string counts(const std::vector<std::size_t>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "]";
}

/// The joint's `envelope:` block (rest is null when no sample was at rest).
std::string envelope_block(const ResidualEnvelope& e) {
  const std::size_t m = static_cast<std::size_t>(e.speed.size());
  if (static_cast<std::size_t>(e.moving.size()) != m)
    throw_size_mismatch("ResidualEnvelope::moving", m, static_cast<std::size_t>(e.moving.size()));
  if (e.moving_samples.size() != m)
    throw_size_mismatch("ResidualEnvelope::moving_samples", m, e.moving_samples.size());
  std::string y = "    envelope:\n";
  y += "      quantile: " + number(e.quantile) + "\n";
  y += "      rest: " + yaml::number_or_null(e.rest) + "\n";
  y += "      rest_samples: " + std::to_string(e.rest_samples) + "\n";
  y += "      speed: " + yaml::list(e.speed) + "\n";
  y += "      moving: " + yaml::list(e.moving) + "\n";
  y += "      moving_samples: " + counts(e.moving_samples) + "\n";
  return y;
}

}  // namespace

std::string format_friction_yaml(const FrictionFile& f) {
  const std::size_t n = f.joints.size();
  if (static_cast<std::size_t>(f.velocity_deadband.size()) != n)
    throw_size_mismatch("FrictionFile::velocity_deadband", n,
                        static_cast<std::size_t>(f.velocity_deadband.size()));
  if (static_cast<std::size_t>(f.observer_gain.size()) != n)
    throw_size_mismatch("FrictionFile::observer_gain", n,
                        static_cast<std::size_t>(f.observer_gain.size()));
  const bool asym = f.model == FrictionModelType::kAsymmetric;
  std::string y;
  y += "format: ident-friction/1\n";
  y += "robot: " + str(f.robot) + "\n";
  y += std::string("model: ") + to_string(f.model) + "\n";
  const FrictionTerms& terms = f.terms;
  if (terms.any()) y += "terms: " + yaml::list(friction_term_names(terms)) + "\n";
  y += "velocity_deadband: " + yaml::list(f.velocity_deadband) + "\n";
  y += "observer_gain: " + yaml::list(f.observer_gain) + "\n";
  if (f.regressor) y += std::string("regressor: ") + to_string(*f.regressor) + "\n";
  if (f.discretization) y += std::string("discretization: ") + to_string(*f.discretization) + "\n";
  if (f.source) y += std::string("source: ") + to_string(*f.source) + "\n";
  if (f.torque_timing) y += std::string("torque_timing: ") + to_string(*f.torque_timing) + "\n";
  if (f.observer_velocity)
    y += std::string("observer_velocity: ") + to_string(*f.observer_velocity) + "\n";
  if (f.regressor_velocity)
    y += std::string("regressor_velocity: ") + to_string(*f.regressor_velocity) + "\n";
  if (f.velocity_window > 0.0) y += "velocity_window: " + number(f.velocity_window) + "\n";
  if (!f.logs.empty()) y += "logs: " + yaml::list(f.logs) + "\n";
  if (f.read) {
    y += "read: {";
    if (!f.read->columns.empty()) y += "columns: " + yaml::str(f.read->columns) + ", ";
    y += fmt::format("skip_rows: {}, allow_nan: {}, drop_invalid_rows: {}}}\n", f.read->skip_rows,
                     f.read->allow_nan ? "true" : "false",
                     f.read->drop_invalid_rows ? "true" : "false");
  }
  y += "joints:\n";
  for (const JointFriction& j : f.joints) {
    y += "  - name: " + str(j.name) + "\n";
    const FrictionSide& p = j.params.positive;
    if (asym) {
      y += "    positive: " + side_flow(j.params.positive, terms) + "\n";
      y += "    negative: " + side_flow(j.params.negative, terms) + "\n";
    } else {
      y += "    coulomb: " + param(p.coulomb) + "\n";
      y += "    static: " + param(p.static_friction) + "\n";
      y += fmt::format("    viscous: [{}, {}, {}]\n", param(p.viscous[0]), param(p.viscous[1]),
                       param(p.viscous[2]));
      if (terms.stribeck) {
        y += fmt::format("    stribeck: {{velocity: {}, exponent: {}}}\n",
                         param(p.stribeck_velocity), param(p.stribeck_exponent));
      }
    }
    if (terms.temperature) {
      y += "    reference_temperature: " + number(j.params.reference_temperature) + "\n";
    }
    if (!asym && terms.temperature) {
      const FrictionCoefficients& c = p.temperature;
      y += fmt::format("    temperature: {{coulomb: {}, static: {}, viscous: [{}, {}, {}]}}\n",
                       param(c.coulomb), param(c.static_friction), param(c.viscous[0]),
                       param(c.viscous[1]), param(c.viscous[2]));
    }
    if (!asym && terms.load) y += "    load: " + param(p.load) + "\n";
    if (j.has_offset) y += "    offset: " + param(j.params.offset) + "\n";
    if (j.standard_error) {
      const JointFrictionParameters& se = *j.standard_error;
      std::string body;
      if (asym) {
        body = "positive: " + side_flow(se.positive, terms) +
               ", negative: " + side_flow(se.negative, terms);
      } else {
        body = side_body(se.positive, terms);
      }
      if (j.has_offset) body += ", offset: " + param(se.offset);
      y += "    stderr: {" + body + "}\n";
    }
    if (j.has_fit) {
      const FrictionFitInfo& fi = j.fit;
      y += fmt::format(
          "    fit: {{method: {}, samples: {}, rms: {}, condition: {}, identifiable: {}, rank: {}, "
          "r2: {}, breakaway_events: {}}}\n",
          to_string(fi.method), fi.samples, number(fi.rms), number(fi.condition),
          fi.identifiable ? "true" : "false", fi.rank, number(fi.r2), fi.breakaway_events);
    }
    if (!j.not_identifiable.empty()) {
      y += "    not_identifiable: {";
      bool first = true;
      for (const auto& [k, reason] : j.not_identifiable) {
        y += (first ? "" : ", ") + str(k) + ": " + quoted(reason);
        first = false;
      }
      y += "}\n";
    }
    if (j.envelope) y += envelope_block(*j.envelope);
  }
  return y;
}

void write_friction_yaml(const std::string& path, const FrictionFile& file,
                         const std::vector<std::string>& inputs) {
  write_file_atomically(path, format_friction_yaml(file), inputs);
}

// ---------------------------------------------------------------------------------------------
// Reading

namespace {

/// Parameters given as null (not identifiable), by name ("static", "positive.coulomb"), with
/// their nodes: each needs a reason in not_identifiable.
using Nulls = std::vector<std::pair<std::string, yaml::Node>>;

/// A parameter: a finite number, or null (NaN) that must be explained in not_identifiable.
double get_param(const yaml::Node& n, Nulls& nulls, const std::string& name) {
  if (n.is_null()) {
    nulls.emplace_back(name, n);
    return kNaN;
  }
  const double v = n.as_number();
  if (!std::isfinite(v)) {
    n.fail(
        "must be finite (write null, with a reason in not_identifiable, for a parameter that is "
        "not identifiable)");
  }
  return v;
}

/// Fails at the key of a term's entry (`name`: stribeck, temperature, load) when the file's
/// `terms:` does not list the term.
void check_term_listed(const yaml::Node& map, std::string_view name, bool listed) {
  if (listed) return;
  if (const auto n = map.find(name)) {
    n->fail(
        fmt::format("given, but the file's terms does not list {} (add it to terms: or "
                    "remove this key)",
                    name));
  }
}

void check_terms_listed(const yaml::Node& map, const FrictionTerms& terms) {
  check_term_listed(map, "stribeck", terms.stribeck);
  check_term_listed(map, "temperature", terms.temperature);
  check_term_listed(map, "load", terms.load);
}

/// `base` with the keys of the terms present inserted after its first `at` entries (a file
/// without terms lists the keys it always did).
std::vector<std::string> keys_with_terms(std::initializer_list<const char*> base, std::size_t at,
                                         const FrictionTerms& terms, bool reference = false) {
  std::vector<std::string> out(base.begin(), base.begin() + at);
  if (terms.stribeck) out.emplace_back("stribeck");
  if (reference && terms.temperature) out.emplace_back("reference_temperature");
  if (terms.temperature) out.emplace_back("temperature");
  if (terms.load) out.emplace_back("load");
  out.insert(out.end(), base.begin() + at, base.end());
  return out;
}

/// The Stribeck shape {velocity, exponent}: as parameters (velocity > 0, or null with a reason;
/// exponent > 0) or, when `nulls` is null, statistics (numbers or null).
void get_stribeck(const yaml::Node& n, const std::string& name_prefix, Nulls* nulls,
                  FrictionSide& s) {
  if (!n.is_map()) n.fail("expected a mapping {velocity, exponent}");
  n.check_keys({"velocity", "exponent"});
  const yaml::Node v = n.get("velocity");
  const yaml::Node d = n.get("exponent");
  if (nulls == nullptr) {
    s.stribeck_velocity = v.as_number_or_nan();
    s.stribeck_exponent = d.as_number_or_nan();
    return;
  }
  if (v.is_null()) {
    nulls->emplace_back(name_prefix + "stribeck.velocity", v);
    s.stribeck_velocity = kNaN;
  } else {
    s.stribeck_velocity = v.as_number();
    if (!(s.stribeck_velocity > 0.0) || !std::isfinite(s.stribeck_velocity)) {
      v.fail(
          "must be finite and > 0 (rad/s, the Stribeck velocity v_s; null, with a reason in "
          "not_identifiable, when it could not be found)");
    }
  }
  s.stribeck_exponent = d.as_number();
  if (!(s.stribeck_exponent > 0.0) || !std::isfinite(s.stribeck_exponent)) {
    d.fail("must be finite and > 0 (the Stribeck exponent delta)");
  }
}

/// One side {coulomb, static, viscous} and the keys of `terms` (stribeck, temperature, load), as
/// parameters (with nulls, named name_prefix + name) or, when `nulls` is null, statistics.
/// `keys`: whether the mapping is the side's own (its keys checked here) or the joint's own
/// mapping, whose keys the caller has checked (then `terms_here`: the term keys sit in it).
FrictionSide get_side(const yaml::Node& map, const std::string& name_prefix, Nulls* nulls,
                      bool own_map, const FrictionTerms& terms, bool terms_here = true) {
  if (!map.is_map()) map.fail("expected a mapping with keys coulomb, static, viscous");
  if (own_map) {
    check_terms_listed(map, terms);
    map.check_keys(keys_with_terms({"coulomb", "static", "viscous"}, 3, terms));
  }
  auto value = [&](const yaml::Node& n, const std::string& name) {
    return nulls != nullptr ? get_param(n, *nulls, name_prefix + name) : n.as_number_or_nan();
  };
  FrictionSide s;
  s.coulomb = value(map.get("coulomb"), "coulomb");
  s.static_friction = value(map.get("static"), "static");
  const yaml::Node v = map.get("viscous");
  v.require_list(3, " [b1, b2, b3]");
  for (std::size_t i = 0; i < 3; ++i) s.viscous[i] = value(v.at(i), fmt::format("b{}", i + 1));
  if (!terms_here) return s;
  check_terms_listed(map, terms);
  if (terms.stribeck) get_stribeck(map.get("stribeck"), name_prefix, nulls, s);
  if (terms.temperature) {
    const yaml::Node t = map.get("temperature");
    if (!t.is_map()) t.fail("expected a mapping {coulomb, static, viscous} (per °C)");
    t.check_keys({"coulomb", "static", "viscous"});
    FrictionCoefficients& c = s.temperature;
    c.coulomb = value(t.get("coulomb"), "temperature.coulomb");
    c.static_friction = value(t.get("static"), "temperature.static");
    const yaml::Node tv = t.get("viscous");
    tv.require_list(3, " [b1, b2, b3] (per °C)");
    for (std::size_t i = 0; i < 3; ++i) {
      c.viscous[i] = value(tv.at(i), fmt::format("temperature.b{}", i + 1));
    }
  }
  if (terms.load) s.load = value(map.get("load"), "load");
  return s;
}

void read_stderr(const yaml::Node& s, bool asym, const FrictionTerms& terms, JointFriction& j) {
  if (!s.is_map()) s.fail("expected a mapping of the parameters' 1-sigma errors");
  JointFrictionParameters& se = j.standard_error.emplace();
  if (asym) {
    s.check_keys({"positive", "negative", "offset"});
    se.positive = get_side(s.get("positive"), "", nullptr, true, terms);
    se.negative = get_side(s.get("negative"), "", nullptr, true, terms);
  } else {
    check_terms_listed(s, terms);
    s.check_keys(keys_with_terms({"coulomb", "static", "viscous", "offset"}, 3, terms));
    se.positive = get_side(s, "", nullptr, false, terms);
    se.negative = se.positive;
  }
  if (const auto o = s.find("offset")) {
    if (!j.has_offset) o->fail("given, but the joint has no offset");
    se.offset = o->as_number_or_nan();
  } else if (j.has_offset) {
    se.offset = kNaN;
  }
}

FrictionFitInfo read_fit(const yaml::Node& fn) {
  if (!fn.is_map()) fn.fail("expected a mapping {method, samples, rms, condition, identifiable}");
  fn.check_keys(
      {"method", "samples", "rms", "condition", "identifiable", "rank", "r2", "breakaway_events"});
  FrictionFitInfo fi;
  const yaml::Node method = fn.get("method");
  const std::string method_text = method.as_string();
  const std::optional<FitMethod> m = parse<FitMethod>(method_text);
  if (!m) method.fail("expected " + enum_choices<FitMethod>() + ", got '" + method_text + "'");
  fi.method = *m;
  fi.samples = fn.get("samples").as_count();
  fi.rms = fn.get("rms").as_number_or_nan();
  fi.condition = fn.get("condition").as_number_or_nan();
  fi.identifiable = fn.get("identifiable").as_bool();
  if (const auto r = fn.find("rank")) fi.rank = static_cast<int>(r->as_count());
  const auto r2 = fn.find("r2");
  fi.r2 = r2 ? r2->as_number_or_nan() : kNaN;
  if (const auto b = fn.find("breakaway_events")) fi.breakaway_events = b->as_count();
  return fi;
}

/// A non-negative finite residual bound, N·m.
double read_bound(const yaml::Node& n) {
  const double v = n.as_number();
  if (!(v >= 0.0) || !std::isfinite(v)) n.fail("must be finite and >= 0 (N·m)");
  return v;
}

ResidualEnvelope read_envelope(const yaml::Node& en) {
  if (!en.is_map())
    en.fail("expected a mapping {quantile, rest, rest_samples, speed, moving, moving_samples}");
  en.check_keys({"quantile", "rest", "rest_samples", "speed", "moving", "moving_samples"});
  ResidualEnvelope e;
  const yaml::Node q = en.get("quantile");
  e.quantile = q.as_number();
  if (!(e.quantile > 0.0 && e.quantile <= 1.0)) q.fail("expected a number in (0, 1]");
  const yaml::Node rest = en.get("rest");
  const yaml::Node rest_samples = en.get("rest_samples");
  e.rest_samples = rest_samples.as_count();
  if (rest.is_null()) {
    e.rest = kNaN;
    if (e.rest_samples != 0) rest.fail("null, but rest_samples is not 0");
  } else {
    e.rest = read_bound(rest);
    if (e.rest_samples == 0) rest.fail("given, but rest_samples is 0 (write null)");
  }
  const yaml::Node speed = en.get("speed");
  e.speed = speed.as_vector(" (rad/s)");
  const std::size_t m = static_cast<std::size_t>(e.speed.size());
  for (std::size_t i = 0; i < m; ++i) {
    const double v = e.speed[static_cast<Eigen::Index>(i)];
    if (!(v > 0.0)) speed.at(i).fail("must be > 0 (rad/s)");
    if (i > 0 && !(v > e.speed[static_cast<Eigen::Index>(i) - 1]))
      speed.at(i).fail("must be larger than the entry before (bin edges increase)");
  }
  const yaml::Node moving = en.get("moving");
  moving.require_list(m, " (N·m, one per entry of speed)");
  e.moving.resize(static_cast<Eigen::Index>(m));
  for (std::size_t i = 0; i < m; ++i)
    e.moving[static_cast<Eigen::Index>(i)] = read_bound(moving.at(i));
  const yaml::Node samples = en.get("moving_samples");
  if (!samples.is_sequence() || samples.size() != m) {
    samples.fail(fmt::format(
        "expected a list of {} counts (one per entry of speed){}", m,
        samples.is_sequence() ? fmt::format(", got {}", samples.size()) : std::string()));
  }
  for (std::size_t i = 0; i < m; ++i) e.moving_samples.push_back(samples.at(i).as_count());
  return e;
}

/// Whether a null parameter `name` has its reason: its own entry of not_identifiable or, for a
/// side's Stribeck velocity ("positive.stribeck.velocity"), the joint's "stribeck.velocity".
bool has_reason(const std::map<std::string, std::string>& reasons, const std::string& name) {
  if (reasons.count(name) != 0) return true;
  const std::string sv = "stribeck.velocity";
  return name.size() > sv.size() && name.compare(name.size() - sv.size(), sv.size(), sv) == 0 &&
         reasons.count(sv) != 0;
}

JointFriction read_joint(const yaml::Node& jn, FrictionModelType model,
                         const FrictionTerms& terms) {
  const bool asym = model == FrictionModelType::kAsymmetric;
  if (!jn.is_map()) jn.fail("expected a mapping");
  if (const auto rt = jn.find("reference_temperature"); rt && !terms.temperature) {
    rt->fail(
        "given, but the file's terms does not list temperature (add it to terms: or "
        "remove this key)");
  }
  if (!asym) check_terms_listed(jn, terms);
  jn.check_keys(keys_with_terms({"name", "coulomb", "static", "viscous", "positive", "negative",
                                 "offset", "stderr", "fit", "not_identifiable", "envelope"},
                                6, terms, true));
  JointFriction j;
  j.name = jn.get("name").as_string();
  Nulls nulls;
  if (asym) {
    for (const char* k : {"coulomb", "static", "viscous", "stribeck", "temperature", "load"}) {
      if (const auto n = jn.find(k)) {
        n->fail(
            "not used by model asymmetric (give positive: {...} and negative: {...}, each "
            "with its own coulomb, static, viscous and terms)");
      }
    }
    j.params.positive = get_side(jn.get("positive"), "positive.", &nulls, true, terms);
    j.params.negative = get_side(jn.get("negative"), "negative.", &nulls, true, terms);
  } else {
    for (const char* k : {"positive", "negative"}) {
      if (const auto n = jn.find(k)) {
        n->fail(fmt::format("only used by model asymmetric (this file says model {})",
                            to_string(model)));
      }
    }
    j.params.positive = get_side(jn, "", &nulls, false, terms);
    j.params.negative = j.params.positive;
  }
  if (const auto rt = jn.find("reference_temperature")) {
    j.params.reference_temperature = rt->as_finite();
  } else if (terms.temperature) {
    jn.fail_as(jn.key() + ".reference_temperature",
               "missing (°C, required with the temperature term)");
  }
  if (const auto o = jn.find("offset")) {
    j.has_offset = true;
    j.params.offset = get_param(*o, nulls, "offset");
  }
  j.standard_error.reset();
  if (const auto s = jn.find("stderr")) {
    read_stderr(*s, asym, terms, j);
    j.standard_error->reference_temperature = j.params.reference_temperature;
  }
  j.has_fit = false;
  if (const auto fn = jn.find("fit")) {
    j.has_fit = true;
    j.fit = read_fit(*fn);
  }
  if (const auto ni = jn.find("not_identifiable")) {
    if (!ni->is_map()) ni->fail("expected a mapping parameter: reason");
    std::vector<std::string> names = friction_parameter_names(model, terms, true);
    if (terms.stribeck) {
      names.emplace_back("stribeck.velocity");
      if (asym) {
        names.emplace_back("positive.stribeck.velocity");
        names.emplace_back("negative.stribeck.velocity");
      }
    }
    const std::vector<std::string> term_names = friction_term_names(terms);
    const std::string what = term_names.empty()
                                 ? fmt::format("not a parameter of model {}", to_string(model))
                                 : fmt::format("not a parameter of model {} with terms {}",
                                               to_string(model), yaml::list(term_names));
    ni->check_keys(
        [&](const std::string& k) {
          return std::find(names.begin(), names.end(), k) != names.end();
        },
        what);
    for (const auto& [k, v] : ni->entries()) j.not_identifiable[k.scalar()] = v.as_string();
    if (!j.not_identifiable.empty() && j.has_fit && j.fit.identifiable) {
      ni->fail("lists parameters, but fit.identifiable is true");
    }
  }
  if (const auto en = jn.find("envelope")) j.envelope = read_envelope(*en);
  for (const auto& [name, node] : nulls) {
    if (!has_reason(j.not_identifiable, name)) {
      node.fail_as(jn.key() + "." + name,
                   "null (not identifiable) needs a reason in not_identifiable");
    }
  }
  return j;
}

/// `terms: [stribeck, temperature, load]`: a list of term names, each at most once.
FrictionTerms read_terms(const yaml::Node& n) {
  if (!n.is_sequence()) n.fail("expected a list of terms (stribeck, temperature, load)");
  FrictionTerms t;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const yaml::Node e = n.at(i);
    const std::string name = e.as_one_of({"stribeck", "temperature", "load"});
    bool& flag = name == "stribeck" ? t.stribeck : (name == "temperature" ? t.temperature : t.load);
    if (flag) e.fail(fmt::format("'{}' listed twice", name));
    flag = true;
  }
  return t;
}

/// A per-joint list: n entries, each checked by `ok` (else `what`).
void check_per_joint(const yaml::Node& list, const Eigen::VectorXd& v, std::size_t n,
                     bool (*ok)(double), const char* what) {
  if (static_cast<std::size_t>(v.size()) != n) {
    list.fail(fmt::format("expected {} entries (one per joint), got {}", n, v.size()));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!ok(v[static_cast<Eigen::Index>(i)])) list.at(i).fail(what);
  }
}

/// The optional key `key` of `root` as an enum (the spelling of docs/formats.md "Enum spellings";
/// '-' reads as '_'); `out` untouched when the key is absent.
template <typename E>
void read_enum(const yaml::Node& root, const char* key, std::optional<E>& out) {
  const auto v = root.find(key);
  if (!v) return;
  const std::string text = v->as_string();
  out = parse<E>(text);
  if (out) return;
  std::string names;
  for (const auto& entry : EnumNames<E>::kNames) {
    names += (names.empty() ? "" : ", ") + std::string(entry.second);
  }
  v->fail(fmt::format("expected one of {}, got '{}'", names, text));
}

FrictionFile read_root(const yaml::Node& root) {
  if (!root.is_map()) {
    root.fail(
        "expected a mapping with keys format, robot, model, velocity_deadband, observer_gain, "
        "joints");
  }
  root.check_keys({"format", "robot", "model", "velocity_deadband", "observer_gain", "regressor",
                   "terms", "discretization", "source", "torque_timing", "observer_velocity",
                   "regressor_velocity", "velocity_window", "logs", "read", "joints"});
  FrictionFile f;
  const yaml::Node format = root.get("format");
  if (format.as_string() != "ident-friction/1") {
    format.fail("expected 'ident-friction/1', got '" + format.scalar() + "'");
  }
  f.robot = root.get("robot").as_string();
  const yaml::Node model = root.get("model");
  const std::optional<FrictionModelType> type =
      model.is_scalar() ? parse<FrictionModelType>(model.scalar()) : std::nullopt;
  if (!type) {
    model.fail(fmt::format("expected {}, got '{}'", enum_choices<FrictionModelType>(),
                           model.is_scalar() ? model.scalar() : std::string("?")));
  }
  f.model = *type;
  if (const auto t = root.find("terms")) f.terms = read_terms(*t);
  const yaml::Node deadband = root.get("velocity_deadband");
  const yaml::Node gain = root.get("observer_gain");
  f.velocity_deadband = deadband.as_vector(", one per joint");
  f.observer_gain = gain.as_vector(", one per joint");
  read_enum(root, "regressor", f.regressor);
  read_enum(root, "discretization", f.discretization);
  read_enum(root, "source", f.source);
  read_enum(root, "torque_timing", f.torque_timing);
  read_enum(root, "observer_velocity", f.observer_velocity);
  read_enum(root, "regressor_velocity", f.regressor_velocity);
  if (const auto w = root.find("velocity_window")) {
    f.velocity_window = w->as_number();
    if (!(f.velocity_window > 0.0) || !std::isfinite(f.velocity_window)) {
      w->fail("expected a number > 0 (s)");
    }
  }
  if (const auto l = root.find("logs")) f.logs = l->as_strings();
  if (const auto r = root.find("read")) {
    if (!r->is_map())
      r->fail("expected a mapping {columns, skip_rows, allow_nan, drop_invalid_rows}");
    r->check_keys({"columns", "skip_rows", "allow_nan", "drop_invalid_rows"});
    LogReadOptions ro;
    if (const auto c = r->find("columns")) ro.columns = c->as_string();
    if (const auto k = r->find("skip_rows")) ro.skip_rows = k->as_count();
    if (const auto a = r->find("allow_nan")) ro.allow_nan = a->as_bool();
    if (const auto d = r->find("drop_invalid_rows")) ro.drop_invalid_rows = d->as_bool();
    f.read = ro;
  }
  const yaml::Node joints = root.get("joints");
  if (!joints.is_sequence() || joints.size() == 0) {
    joints.fail("expected a non-empty list, one entry per joint");
  }
  for (std::size_t i = 0; i < joints.size(); ++i) {
    f.joints.push_back(read_joint(joints.at(i), f.model, f.terms));
  }
  const std::size_t n = f.joints.size();
  check_per_joint(
      deadband, f.velocity_deadband, n, [](double v) { return v >= 0.0; },
      "must be finite and >= 0 (rad/s)");
  check_per_joint(
      gain, f.observer_gain, n, [](double v) { return v > 0.0; }, "must be finite and > 0 (1/s)");
  return f;
}

}  // namespace

FrictionFile parse_friction_yaml(std::string_view text, const std::string& path) {
  return read_root(yaml::parse(text, path, "ident-friction/1"));
}

FrictionFile read_friction_yaml(const std::string& path) {
  return read_root(yaml::load_file(path, "ident-friction/1"));
}

}  // namespace ident
