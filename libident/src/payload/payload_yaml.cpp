// payload.yaml writer and strict reader (header: the format).

#include "ident/payload/payload_yaml.hpp"

#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "ident/core/atomic_file.hpp"
#include "ident/core/error.hpp"
#include "yaml/strict_yaml.hpp"

namespace ident {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kComAxes[3] = {"x", "y", "z"};
constexpr const char* kInertiaNames[6] = {"xx", "yy", "zz", "xy", "xz", "yz"};

// ---------------------------------------------------------------------------------------------
// Writing (numbers and strings: yaml/strict_yaml.hpp)

using yaml::quoted;
using yaml::str;

/// NaN (not known) is written `null`.
std::string num(double x) { return yaml::number_or_null(x); }
std::string list(const Eigen::Ref<const Eigen::VectorXd>& v) {
  return yaml::list(v, /*nan_as_null=*/true);
}

std::string stderr_flow(const PayloadValues& s, bool inertia) {
  std::string out = "{mass: " + num(s.mass) + ", com: " + list(s.com);
  if (inertia) out += ", inertia: " + list(s.inertia);
  return out + "}";
}

std::string fit_flow(const PayloadFitInfo& f) {
  std::string out =
      fmt::format("{{method: {}, samples: {}, rms: {}", to_string(f.method), f.samples, num(f.rms));
  if (f.has_extensions) {
    out += fmt::format(", solver: {}, condition: {}, rank: {}, r2: {}, identifiable: {}",
                       to_string(f.solver), num(f.condition), f.rank, num(f.r2),
                       f.identifiable ? "true" : "false");
  }
  return out + "}";
}

}  // namespace

const std::vector<std::string>& payload_value_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v = {"mass"};
    for (const char* a : kComAxes) v.push_back(std::string("com.") + a);
    for (const char* a : kInertiaNames) v.push_back(std::string("inertia.") + a);
    return v;
  }();
  return names;
}

std::string format_payload_yaml(const PayloadFile& f) {
  std::string y;
  y += "format: ident-payload/1\n";
  y += "frame: " + str(f.frame) + "\n";
  y += "mass: " + num(f.value.mass) + "\n";
  y += "com: " + list(f.value.com) + "\n";
  if (f.has_inertia) y += "inertia: " + list(f.value.inertia) + "\n";
  if (f.has_stderr) y += "stderr: " + stderr_flow(f.standard_error, f.has_inertia) + "\n";
  if (f.has_fit) y += "fit: " + fit_flow(f.fit) + "\n";
  if (!f.robot.empty()) y += "robot: " + str(f.robot) + "\n";
  if (!f.friction.empty()) y += "friction: " + str(f.friction) + "\n";
  if (!f.logs.empty()) y += "logs: " + yaml::list(f.logs) + "\n";
  if (!f.not_identifiable.empty()) {
    y += "not_identifiable:\n";
    for (const std::string& name : payload_value_names()) {  // fixed order
      const auto it = f.not_identifiable.find(name);
      if (it != f.not_identifiable.end()) y += "  " + name + ": " + quoted(it->second) + "\n";
    }
  }
  if (f.has_physical) {
    y += std::string("physical: {consistent: ") + (f.physical_consistent ? "true" : "false");
    y += ", checked: " + yaml::list(f.physical_checked) + ", violations: [";
    for (std::size_t i = 0; i < f.physical_violations.size(); ++i)
      y += (i ? ", " : "") + quoted(f.physical_violations[i]);
    y += "]}\n";
  }
  if (f.cross_check) {
    const PayloadCrossCheck& c = *f.cross_check;
    y += "cross_check:\n";
    y += "  mass: " + num(c.value.mass) + "\n";
    y += "  com: " + list(c.value.com) + "\n";
    if (c.has_inertia) y += "  inertia: " + list(c.value.inertia) + "\n";
    y += "  stderr: " + stderr_flow(c.standard_error, c.has_inertia) + "\n";
    y += "  fit: " + fit_flow(c.fit) + "\n";
  }
  return y;
}

void write_payload_yaml(const std::string& path, const PayloadFile& file,
                        const std::vector<std::string>& inputs) {
  write_file_atomically(path, format_payload_yaml(file), inputs);
}

// ---------------------------------------------------------------------------------------------
// Reading

namespace {

/// Values given as null (not identifiable), by name ("com.z"), with their nodes.
using Nulls = std::vector<std::pair<std::string, yaml::Node>>;

/// A value: a finite number, or null (NaN), recorded in `nulls` when given (it then needs a
/// reason).
double get_value(const yaml::Node& n, const std::string& name, Nulls* nulls) {
  if (n.is_null()) {
    if (nulls != nullptr) nulls->emplace_back(name, n);
    return kNaN;
  }
  const double v = n.as_number();
  if (!std::isfinite(v)) {
    n.fail(
        "must be finite (write null, with a reason in not_identifiable, for a value that is not "
        "identifiable)");
  }
  return v;
}

/// A fixed-size list of values (nulls allowed, see get_value) or statistics.
template <int N>
Eigen::Matrix<double, N, 1> get_list(const yaml::Node& n, const char* what,
                                     const std::string& name_prefix, const char* const* names,
                                     Nulls* nulls, bool stat) {
  n.require_list(static_cast<std::size_t>(N), what);
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) {
    const yaml::Node e = n.at(static_cast<std::size_t>(i));
    v[i] = stat ? e.as_number_or_nan() : get_value(e, name_prefix + names[i], nulls);
  }
  return v;
}

Eigen::Vector3d get_com(const yaml::Node& n, Nulls* nulls, bool stat) {
  return get_list<3>(n, " [x, y, z] (m, tip frame)", "com.", kComAxes, nulls, stat);
}

Eigen::Matrix<double, 6, 1> get_inertia(const yaml::Node& n, Nulls* nulls, bool stat) {
  return get_list<6>(n, " [ixx, iyy, izz, ixy, ixz, iyz] (kg·m², about the com)", "inertia.",
                     kInertiaNames, nulls, stat);
}

PayloadValues get_stderr(const yaml::Node& n, bool inertia) {
  if (!n.is_map()) n.fail("expected a mapping {mass, com[, inertia]} of 1-sigma errors");
  if (inertia) {
    n.check_keys({"mass", "com", "inertia"});
  } else {
    n.check_keys({"mass", "com"});
  }
  PayloadValues s;
  s.mass = n.get("mass").as_number_or_nan();
  s.com = get_com(n.get("com"), nullptr, true);
  s.inertia.setConstant(kNaN);
  if (inertia) s.inertia = get_inertia(n.get("inertia"), nullptr, true);
  return s;
}

PayloadFitInfo get_fit(const yaml::Node& n) {
  if (!n.is_map()) n.fail("expected a mapping {method, samples, rms}");
  n.check_keys({"method", "samples", "rms", "solver", "condition", "rank", "r2", "identifiable"});
  PayloadFitInfo f;
  const yaml::Node method = n.get("method");
  const std::string method_text = method.as_string();
  const std::optional<PayloadMethod> m = parse<PayloadMethod>(method_text);
  if (!m) method.fail("expected " + enum_choices<PayloadMethod>() + ", got '" + method_text + "'");
  f.method = *m;
  f.samples = n.get("samples").as_count();
  f.rms = n.get("rms").as_number_or_nan();
  int extensions = 0;
  for (const char* k : {"solver", "condition", "rank", "r2", "identifiable"}) {
    extensions += n.find(k) ? 1 : 0;
  }
  f.has_extensions = extensions > 0;
  if (f.has_extensions && extensions < 5) {
    n.fail("give all of solver, condition, rank, r2, identifiable, or none of them");
  }
  if (f.has_extensions) {
    const yaml::Node solver = n.get("solver");
    const std::string solver_text = solver.as_string();
    const std::optional<FitMethod> s = parse<FitMethod>(solver_text);
    if (!s) solver.fail("expected " + enum_choices<FitMethod>() + ", got '" + solver_text + "'");
    f.solver = *s;
    f.condition = n.get("condition").as_number_or_nan();
    f.rank = static_cast<int>(n.get("rank").as_count());
    f.r2 = n.get("r2").as_number_or_nan();
    f.identifiable = n.get("identifiable").as_bool();
  } else {
    f.condition = kNaN;
    f.r2 = kNaN;
  }
  return f;
}

void read_not_identifiable(const yaml::Node& ni, PayloadFile& f) {
  if (!ni.is_map()) ni.fail("expected a mapping value: reason");
  ni.check_keys(payload_value_names());
  for (const auto& [k, v] : ni.entries()) {
    const std::string& key = k.scalar();
    if (key.rfind("inertia.", 0) == 0 && !f.has_inertia) k.fail("the file has no inertia");
    f.not_identifiable[key] = v.as_string();
  }
  if (!f.not_identifiable.empty() && f.has_fit && f.fit.has_extensions && f.fit.identifiable) {
    ni.fail("lists values, but fit.identifiable is true");
  }
}

void read_physical(const yaml::Node& ph, PayloadFile& f) {
  if (!ph.is_map()) ph.fail("expected a mapping {consistent, checked, violations}");
  ph.check_keys({"consistent", "checked", "violations"});
  f.has_physical = true;
  f.physical_consistent = ph.get("consistent").as_bool();
  f.physical_checked = ph.get("checked").as_strings();
  f.physical_violations = ph.get("violations").as_strings();
  if (f.physical_consistent != f.physical_violations.empty()) {
    ph.fail(f.physical_consistent ? "consistent: true, but violations are listed"
                                  : "consistent: false, but no violation is listed");
  }
}

PayloadCrossCheck read_cross_check(const yaml::Node& cc) {
  if (!cc.is_map()) cc.fail("expected a mapping {mass, com, stderr, fit}");
  cc.check_keys({"mass", "com", "inertia", "stderr", "fit"});
  PayloadCrossCheck c;
  c.value.mass = get_value(cc.get("mass"), "", nullptr);
  c.value.com = get_com(cc.get("com"), nullptr, false);
  c.value.inertia.setConstant(kNaN);
  const auto inertia = cc.find("inertia");
  c.has_inertia = inertia.has_value();
  if (inertia) c.value.inertia = get_inertia(*inertia, nullptr, false);
  c.standard_error = get_stderr(cc.get("stderr"), c.has_inertia);
  c.fit = get_fit(cc.get("fit"));
  return c;
}

PayloadFile read_root(const yaml::Node& root) {
  if (!root.is_map()) root.fail("expected a mapping with keys format, frame, mass, com");
  root.check_keys({"format", "frame", "mass", "com", "inertia", "stderr", "fit", "robot",
                   "friction", "logs", "not_identifiable", "physical", "cross_check"});
  PayloadFile f;
  const yaml::Node format = root.get("format");
  if (format.as_string() != "ident-payload/1") {
    format.fail("expected 'ident-payload/1', got '" + format.scalar() + "'");
  }
  f.frame = root.get("frame").as_string();
  Nulls nulls;
  f.value.mass = get_value(root.get("mass"), "mass", &nulls);
  f.value.com = get_com(root.get("com"), &nulls, false);
  f.value.inertia.setConstant(kNaN);
  const auto inertia = root.find("inertia");
  f.has_inertia = inertia.has_value();
  if (inertia) f.value.inertia = get_inertia(*inertia, &nulls, false);
  const auto stderr_node = root.find("stderr");
  f.has_stderr = stderr_node.has_value();
  if (stderr_node) {
    f.standard_error = get_stderr(*stderr_node, f.has_inertia);
  } else {
    f.standard_error.mass = kNaN;
    f.standard_error.com.setConstant(kNaN);
    f.standard_error.inertia.setConstant(kNaN);
  }
  const auto fit = root.find("fit");
  f.has_fit = fit.has_value();
  if (fit) f.fit = get_fit(*fit);
  if (const auto r = root.find("robot")) f.robot = r->as_string();
  if (const auto fr = root.find("friction")) f.friction = fr->as_string();
  if (const auto l = root.find("logs")) f.logs = l->as_strings();
  if (const auto ni = root.find("not_identifiable")) read_not_identifiable(*ni, f);
  for (const auto& [name, node] : nulls) {
    if (f.not_identifiable.count(name) == 0) {
      node.fail_as(name, "null (not identifiable) needs a reason in not_identifiable");
    }
  }
  if (const auto ph = root.find("physical")) read_physical(*ph, f);
  if (const auto cc = root.find("cross_check")) f.cross_check = read_cross_check(*cc);
  return f;
}

}  // namespace

PayloadFile parse_payload_yaml(std::string_view text, const std::string& path) {
  return read_root(yaml::parse(text, path, "ident-payload/1"));
}

PayloadFile read_payload_yaml(const std::string& path) {
  return read_root(yaml::load_file(path, "ident-payload/1"));
}

}  // namespace ident
