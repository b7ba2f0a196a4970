// friction.yaml writer and strict reader (header: the format).

#include "ident/observe/friction_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include "ident/core/atomic_file.hpp"
#include "ident/core/error.hpp"

namespace ident {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------------------------------------
// Writing

/// Shortest text that reads back to the same double; `.nan`/`.inf` per YAML, or `null` for NaN
/// when `nan_as_null` (unidentified parameters).
std::string num(double x, bool nan_as_null = false) {
  if (std::isnan(x)) return nan_as_null ? "null" : ".nan";
  if (std::isinf(x)) return x > 0 ? ".inf" : "-.inf";
  if (x == 0.0) return "0";  // also -0
  return fmt::format("{}", x);
}

std::string param(double x) { return num(x, true); }

bool plain_safe(const std::string& s) {
  if (s.empty()) return false;
  static const std::set<std::string> reserved = {"true", "false", "null", "yes", "no", "on", "off", "y", "n", "~"};
  std::string lower;
  for (char c : s) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (reserved.count(lower) != 0) return false;
  const unsigned char c0 = static_cast<unsigned char>(s[0]);
  if (!(std::isalpha(c0) != 0 || s[0] == '_' || s[0] == '/' || s[0] == '.')) return false;
  if (s[0] == '.' && s.size() > 1 && std::isalpha(static_cast<unsigned char>(s[1])) != 0) return false;  // .nan, .inf
  for (char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (!(std::isalnum(u) != 0 || c == '_' || c == '.' || c == '/' || c == '-')) return false;
  }
  return true;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) out += fmt::format("\\x{:02x}", static_cast<unsigned>(static_cast<unsigned char>(c)));
        else out += c;
    }
  }
  return out + "\"";
}

std::string str(const std::string& s) { return plain_safe(s) ? s : quoted(s); }

std::string list(const Eigen::VectorXd& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? ", " : "") + num(v[i]);
  return out + "]";
}

std::string side_flow(const FrictionSide& s) {
  return fmt::format("{{coulomb: {}, static: {}, viscous: [{}, {}, {}]}}", param(s.coulomb), param(s.static_friction),
                     param(s.viscous[0]), param(s.viscous[1]), param(s.viscous[2]));
}

}  // namespace

std::string format_friction_yaml(const FrictionFile& f) {
  const std::size_t n = f.joints.size();
  if (static_cast<std::size_t>(f.velocity_deadband.size()) != n) throw_size_mismatch("FrictionFile::velocity_deadband", n, static_cast<std::size_t>(f.velocity_deadband.size()));
  if (static_cast<std::size_t>(f.observer_gain.size()) != n) throw_size_mismatch("FrictionFile::observer_gain", n, static_cast<std::size_t>(f.observer_gain.size()));
  const bool asym = f.model == FrictionModelType::kAsymmetric;
  std::string y;
  y += "format: ident-friction/1\n";
  y += "robot: " + str(f.robot) + "\n";
  y += std::string("model: ") + to_string(f.model) + "\n";
  y += "velocity_deadband: " + list(f.velocity_deadband) + "\n";
  y += "observer_gain: " + list(f.observer_gain) + "\n";
  if (!f.regressor.empty()) y += "regressor: " + str(f.regressor) + "\n";
  if (!f.discretization.empty()) y += "discretization: " + str(f.discretization) + "\n";
  if (!f.source.empty()) y += "source: " + str(f.source) + "\n";
  if (!f.torque_timing.empty()) y += "torque_timing: " + str(f.torque_timing) + "\n";
  if (!f.observer_velocity.empty()) y += "observer_velocity: " + str(f.observer_velocity) + "\n";
  if (!f.regressor_velocity.empty()) y += "regressor_velocity: " + str(f.regressor_velocity) + "\n";
  if (f.velocity_window > 0.0) y += "velocity_window: " + num(f.velocity_window) + "\n";
  if (!f.logs.empty()) {
    y += "logs: [";
    for (std::size_t i = 0; i < f.logs.size(); ++i) y += (i ? ", " : "") + str(f.logs[i]);
    y += "]\n";
  }
  y += "joints:\n";
  for (const JointFriction& j : f.joints) {
    y += "  - name: " + str(j.name) + "\n";
    const FrictionSide& p = j.params.positive;
    if (asym) {
      y += "    positive: " + side_flow(j.params.positive) + "\n";
      y += "    negative: " + side_flow(j.params.negative) + "\n";
    } else {
      y += "    coulomb: " + param(p.coulomb) + "\n";
      y += "    static: " + param(p.static_friction) + "\n";
      y += fmt::format("    viscous: [{}, {}, {}]\n", param(p.viscous[0]), param(p.viscous[1]), param(p.viscous[2]));
    }
    if (j.has_offset) y += "    offset: " + param(j.params.offset) + "\n";
    if (j.has_stderr) {
      const FrictionSide& s = j.stderr_.positive;
      std::string body;
      if (asym) {
        body = "positive: " + side_flow(j.stderr_.positive) + ", negative: " + side_flow(j.stderr_.negative);
      } else {
        body = fmt::format("coulomb: {}, static: {}, viscous: [{}, {}, {}]", param(s.coulomb), param(s.static_friction),
                           param(s.viscous[0]), param(s.viscous[1]), param(s.viscous[2]));
      }
      if (j.has_offset) body += ", offset: " + param(j.stderr_.offset);
      y += "    stderr: {" + body + "}\n";
    }
    if (j.has_fit) {
      const FrictionFitInfo& fi = j.fit;
      y += fmt::format("    fit: {{method: {}, samples: {}, rms: {}, condition: {}, identifiable: {}, rank: {}, r2: {}, "
                       "breakaway_events: {}}}\n",
                       str(fi.method), fi.samples, num(fi.rms), num(fi.condition), fi.identifiable ? "true" : "false",
                       fi.rank, num(fi.r2), fi.breakaway_events);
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
  }
  return y;
}

void write_friction_yaml(const std::string& path, const FrictionFile& file, const std::vector<std::string>& inputs) {
  write_file_atomically(path, format_friction_yaml(file), inputs);
}

// ---------------------------------------------------------------------------------------------
// Reading

namespace {

struct Place {
  const std::string& path;
  [[noreturn]] void fail(const YAML::Node& node, const std::string& key, const std::string& what) const {
    const YAML::Mark m = node.Mark();
    const std::string msg = key.empty() ? what : fmt::format("key '{}': {}", key, what);
    if (m.line < 0) throw_input_error(path, 0, 0, msg);
    throw_input_error(path, static_cast<std::size_t>(m.line) + 1, static_cast<std::size_t>(m.column) + 1, msg);
  }
};

void check_keys(const Place& at, const YAML::Node& map, const std::string& prefix, std::initializer_list<const char*> allowed) {
  std::set<std::string> seen;
  for (const auto& kv : map) {
    const std::string key = kv.first.Scalar();
    if (!seen.insert(key).second) at.fail(kv.first, prefix + key, "duplicate key");
    bool ok = false;
    for (const char* a : allowed) ok = ok || key == a;
    if (!ok) {
      std::string names;
      for (const char* a : allowed) names += (names.empty() ? "" : ", ") + std::string(a);
      at.fail(kv.first, prefix + key, "unknown key (allowed: " + names + ")");
    }
  }
}

YAML::Node require(const Place& at, const YAML::Node& map, const char* key, const std::string& full) {
  const YAML::Node n = map[key];
  if (!n) at.fail(map, full, "missing");
  return n;
}

std::string get_string(const Place& at, const YAML::Node& n, const std::string& full) {
  if (!n.IsScalar() || n.Scalar().empty()) at.fail(n, full, "expected a non-empty string");
  return n.Scalar();
}

double get_number(const Place& at, const YAML::Node& n, const std::string& full) {
  if (!n.IsScalar()) at.fail(n, full, "expected a number");
  try {
    return n.as<double>();
  } catch (const YAML::Exception&) {
    at.fail(n, full, fmt::format("expected a number, got '{}'", n.Scalar()));
  }
}

/// A parameter: a finite number, or null (NaN) that must be explained in not_identifiable.
double get_param(const Place& at, const YAML::Node& n, const std::string& full, std::vector<std::pair<std::string, YAML::Node>>& nulls,
                 const std::string& name) {
  if (n.IsNull()) {
    nulls.emplace_back(name, n);
    return kNaN;
  }
  const double v = get_number(at, n, full);
  if (!std::isfinite(v)) at.fail(n, full, "must be finite (write null, with a reason in not_identifiable, for a parameter that is not identifiable)");
  return v;
}

/// A statistic (stderr entry, rms, ...): any number including .nan/.inf, or null (NaN).
double get_stat(const Place& at, const YAML::Node& n, const std::string& full) {
  if (n.IsNull()) return kNaN;
  return get_number(at, n, full);
}

std::size_t get_count(const Place& at, const YAML::Node& n, const std::string& full) {
  if (!n.IsScalar()) at.fail(n, full, "expected a non-negative integer");
  long long v = 0;
  try {
    v = n.as<long long>();
  } catch (const YAML::Exception&) {
    at.fail(n, full, fmt::format("expected a non-negative integer, got '{}'", n.Scalar()));
  }
  if (v < 0) at.fail(n, full, fmt::format("expected a non-negative integer, got {}", v));
  return static_cast<std::size_t>(v);
}

bool get_bool(const Place& at, const YAML::Node& n, const std::string& full) {
  if (!n.IsScalar()) at.fail(n, full, "expected true or false");
  try {
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    at.fail(n, full, fmt::format("expected true or false, got '{}'", n.Scalar()));
  }
}

Eigen::VectorXd get_vector(const Place& at, const YAML::Node& n, const std::string& full) {
  if (!n.IsSequence()) at.fail(n, full, "expected a list of numbers, one per joint");
  Eigen::VectorXd v(static_cast<Eigen::Index>(n.size()));
  for (std::size_t i = 0; i < n.size(); ++i) v[static_cast<Eigen::Index>(i)] = get_number(at, n[i], fmt::format("{}[{}]", full, i));
  return v;
}

/// One side {coulomb, static, viscous}, as parameters (with nulls) or statistics.
FrictionSide get_side(const Place& at, const YAML::Node& map, const std::string& prefix, const std::string& name_prefix,
                      std::vector<std::pair<std::string, YAML::Node>>* nulls, bool allow_offset, bool in_joint = false) {
  if (!map.IsMap()) at.fail(map, prefix.substr(0, prefix.size() - 1), "expected a mapping with keys coulomb, static, viscous");
  // in_joint: the keys sit in the joint's own mapping, whose keys the caller has checked.
  if (!in_joint) {
    if (allow_offset) check_keys(at, map, prefix, {"coulomb", "static", "viscous", "offset"});
    else check_keys(at, map, prefix, {"coulomb", "static", "viscous"});
  }
  auto value = [&](const YAML::Node& n, const std::string& key, const std::string& pname) {
    return nulls != nullptr ? get_param(at, n, prefix + key, *nulls, name_prefix + pname) : get_stat(at, n, prefix + key);
  };
  FrictionSide s;
  s.coulomb = value(require(at, map, "coulomb", prefix + "coulomb"), "coulomb", "coulomb");
  s.static_friction = value(require(at, map, "static", prefix + "static"), "static", "static");
  const YAML::Node v = require(at, map, "viscous", prefix + "viscous");
  if (!v.IsSequence() || v.size() != 3) at.fail(v, prefix + "viscous", "expected a list of 3 numbers [b1, b2, b3]");
  for (std::size_t i = 0; i < 3; ++i) {
    s.viscous[i] = value(v[i], fmt::format("viscous[{}]", i), fmt::format("b{}", i + 1));
  }
  return s;
}

}  // namespace

FrictionFile parse_friction_yaml(std::string_view text, const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::ParserException& e) {
    throw_input_error(path, static_cast<std::size_t>(e.mark.line) + 1, static_cast<std::size_t>(e.mark.column) + 1, "YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw_input_error(path, 0, 0, std::string("cannot read: ") + e.what());
  }
  const Place at{path};
  if (!root.IsMap()) at.fail(root, "", "expected a mapping with keys format, robot, model, velocity_deadband, observer_gain, joints");
  check_keys(at, root, "", {"format", "robot", "model", "velocity_deadband", "observer_gain", "regressor", "discretization", "source",
                              "torque_timing", "observer_velocity", "regressor_velocity", "velocity_window", "logs", "joints"});
  FrictionFile f;
  const std::string format = get_string(at, require(at, root, "format", "format"), "format");
  if (format != "ident-friction/1") at.fail(root["format"], "format", "expected 'ident-friction/1', got '" + format + "'");
  f.robot = get_string(at, require(at, root, "robot", "robot"), "robot");
  const YAML::Node model = require(at, root, "model", "model");
  if (!model.IsScalar() || !parse_friction_model_type(model.Scalar(), f.model)) {
    at.fail(model, "model", fmt::format("expected paper, odd or asymmetric, got '{}'", model.IsScalar() ? model.Scalar() : std::string("?")));
  }
  f.velocity_deadband = get_vector(at, require(at, root, "velocity_deadband", "velocity_deadband"), "velocity_deadband");
  f.observer_gain = get_vector(at, require(at, root, "observer_gain", "observer_gain"), "observer_gain");
  if (const YAML::Node r = root["regressor"]) {
    f.regressor = get_string(at, r, "regressor");
    if (f.regressor != "filtered" && f.regressor != "plain") at.fail(r, "regressor", "expected filtered or plain, got '" + f.regressor + "'");
  }
  if (const YAML::Node d = root["discretization"]) {
    f.discretization = get_string(at, d, "discretization");
    if (f.discretization != "exact" && f.discretization != "euler") at.fail(d, "discretization", "expected exact or euler, got '" + f.discretization + "'");
  }
  if (const YAML::Node src = root["source"]) {
    f.source = get_string(at, src, "source");
    if (f.source != "sensorless" && f.source != "torque_sensor") at.fail(src, "source", "expected sensorless or torque_sensor, got '" + f.source + "'");
  }
  auto one_of = [&](const char* key, std::string& out, std::initializer_list<const char*> allowed) {
    const YAML::Node v = root[key];
    if (!v) return;
    out = get_string(at, v, key);
    std::string list;
    for (const char* a : allowed) {
      if (out == a) return;
      list += (list.empty() ? "" : ", ") + std::string(a);
    }
    at.fail(v, key, "expected one of " + list + ", got '" + out + "'");
  };
  one_of("torque_timing", f.torque_timing, {"sampled", "held"});
  one_of("observer_velocity", f.observer_velocity, {"logged", "from_positions", "lag_corrected"});
  one_of("regressor_velocity", f.regressor_velocity, {"logged", "from_positions"});
  if (const YAML::Node w = root["velocity_window"]) {
    f.velocity_window = get_number(at, w, "velocity_window");
    if (!(f.velocity_window > 0.0) || !std::isfinite(f.velocity_window)) at.fail(w, "velocity_window", "expected a number > 0 (s)");
  }
  if (const YAML::Node l = root["logs"]) {
    if (!l.IsSequence()) at.fail(l, "logs", "expected a list of file names");
    for (std::size_t i = 0; i < l.size(); ++i) f.logs.push_back(get_string(at, l[i], fmt::format("logs[{}]", i)));
  }
  const YAML::Node joints = require(at, root, "joints", "joints");
  if (!joints.IsSequence() || joints.size() == 0) at.fail(joints, "joints", "expected a non-empty list, one entry per joint");
  const bool asym = f.model == FrictionModelType::kAsymmetric;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const YAML::Node jn = joints[i];
    const std::string pre = fmt::format("joints[{}].", i);
    if (!jn.IsMap()) at.fail(jn, fmt::format("joints[{}]", i), "expected a mapping");
    check_keys(at, jn, pre, {"name", "coulomb", "static", "viscous", "positive", "negative", "offset", "stderr", "fit", "not_identifiable"});
    JointFriction j;
    j.name = get_string(at, require(at, jn, "name", pre + "name"), pre + "name");
    std::vector<std::pair<std::string, YAML::Node>> nulls;
    if (asym) {
      for (const char* k : {"coulomb", "static", "viscous"}) {
        if (jn[k]) at.fail(jn[k], pre + k, "not used by model asymmetric (give positive: {...} and negative: {...})");
      }
      j.params.positive = get_side(at, require(at, jn, "positive", pre + "positive"), pre + "positive.", "positive.", &nulls, false);
      j.params.negative = get_side(at, require(at, jn, "negative", pre + "negative"), pre + "negative.", "negative.", &nulls, false);
    } else {
      for (const char* k : {"positive", "negative"}) {
        if (jn[k]) at.fail(jn[k], pre + k, fmt::format("only used by model asymmetric (this file says model {})", to_string(f.model)));
      }
      j.params.positive = get_side(at, jn, pre, "", &nulls, false, /*in_joint=*/true);
      j.params.negative = j.params.positive;
    }
    if (const YAML::Node o = jn["offset"]) {
      j.has_offset = true;
      j.params.offset = get_param(at, o, pre + "offset", nulls, "offset");
    }
    j.has_stderr = false;
    if (const YAML::Node s = jn["stderr"]) {
      j.has_stderr = true;
      const std::string sp = pre + "stderr.";
      if (!s.IsMap()) at.fail(s, pre + "stderr", "expected a mapping of the parameters' 1-sigma errors");
      if (asym) {
        check_keys(at, s, sp, {"positive", "negative", "offset"});
        j.stderr_.positive = get_side(at, require(at, s, "positive", sp + "positive"), sp + "positive.", "", nullptr, false);
        j.stderr_.negative = get_side(at, require(at, s, "negative", sp + "negative"), sp + "negative.", "", nullptr, false);
      } else {
        j.stderr_.positive = get_side(at, s, sp, "", nullptr, true);
        j.stderr_.negative = j.stderr_.positive;
      }
      if (const YAML::Node o = s["offset"]) {
        if (!j.has_offset) at.fail(o, sp + "offset", "given, but the joint has no offset");
        j.stderr_.offset = get_stat(at, o, sp + "offset");
      } else if (j.has_offset) {
        j.stderr_.offset = kNaN;
      }
    }
    j.has_fit = false;
    if (const YAML::Node fn = jn["fit"]) {
      j.has_fit = true;
      const std::string fp = pre + "fit.";
      if (!fn.IsMap()) at.fail(fn, pre + "fit", "expected a mapping {method, samples, rms, condition, identifiable}");
      check_keys(at, fn, fp, {"method", "samples", "rms", "condition", "identifiable", "rank", "r2", "breakaway_events"});
      FrictionFitInfo& fi = j.fit;
      fi.method = get_string(at, require(at, fn, "method", fp + "method"), fp + "method");
      if (fi.method != "ls" && fi.method != "huber" && fi.method != "cauchy") {
        at.fail(fn["method"], fp + "method", "expected ls, huber or cauchy, got '" + fi.method + "'");
      }
      fi.samples = get_count(at, require(at, fn, "samples", fp + "samples"), fp + "samples");
      fi.rms = get_stat(at, require(at, fn, "rms", fp + "rms"), fp + "rms");
      fi.condition = get_stat(at, require(at, fn, "condition", fp + "condition"), fp + "condition");
      fi.identifiable = get_bool(at, require(at, fn, "identifiable", fp + "identifiable"), fp + "identifiable");
      if (const YAML::Node r = fn["rank"]) fi.rank = static_cast<int>(get_count(at, r, fp + "rank"));
      fi.r2 = fn["r2"] ? get_stat(at, fn["r2"], fp + "r2") : kNaN;
      if (const YAML::Node b = fn["breakaway_events"]) fi.breakaway_events = get_count(at, b, fp + "breakaway_events");
    }
    if (const YAML::Node ni = jn["not_identifiable"]) {
      if (!ni.IsMap()) at.fail(ni, pre + "not_identifiable", "expected a mapping parameter: reason");
      const std::vector<std::string> names = friction_parameter_names(f.model, true);
      for (const auto& kv : ni) {
        const std::string key = kv.first.Scalar();
        bool ok = false;
        for (const auto& nm : names) ok = ok || nm == key;
        if (!ok) at.fail(kv.first, pre + "not_identifiable." + key, fmt::format("not a parameter of model {}", to_string(f.model)));
        if (j.not_identifiable.count(key) != 0) at.fail(kv.first, pre + "not_identifiable." + key, "duplicate key");
        j.not_identifiable[key] = get_string(at, kv.second, pre + "not_identifiable." + key);
      }
      if (!j.not_identifiable.empty() && j.has_fit && j.fit.identifiable) {
        at.fail(ni, pre + "not_identifiable", "lists parameters, but fit.identifiable is true");
      }
    }
    for (const auto& [name, node] : nulls) {
      if (j.not_identifiable.count(name) == 0) {
        at.fail(node, pre + name, "null (not identifiable) needs a reason in not_identifiable");
      }
    }
    f.joints.push_back(std::move(j));
  }
  const std::size_t n = f.joints.size();
  if (static_cast<std::size_t>(f.velocity_deadband.size()) != n) {
    at.fail(root["velocity_deadband"], "velocity_deadband", fmt::format("expected {} entries (one per joint), got {}", n, f.velocity_deadband.size()));
  }
  if (static_cast<std::size_t>(f.observer_gain.size()) != n) {
    at.fail(root["observer_gain"], "observer_gain", fmt::format("expected {} entries (one per joint), got {}", n, f.observer_gain.size()));
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Index e = static_cast<Eigen::Index>(i);
    if (!(f.velocity_deadband[e] >= 0.0) || !std::isfinite(f.velocity_deadband[e])) {
      at.fail(root["velocity_deadband"][i], fmt::format("velocity_deadband[{}]", i), "must be finite and >= 0 (rad/s)");
    }
    if (!(f.observer_gain[e] > 0.0) || !std::isfinite(f.observer_gain[e])) {
      at.fail(root["observer_gain"][i], fmt::format("observer_gain[{}]", i), "must be finite and > 0 (1/s)");
    }
  }
  return f;
}

FrictionFile read_friction_yaml(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_input_error(path, 0, 0, "cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_friction_yaml(ss.str(), path);
}

}  // namespace ident
