// Strict YAML reading and writing (header: the rules).

#include "yaml/strict_yaml.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "ident/core/error.hpp"

namespace ident::yaml {

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Reading

Node::Node(std::shared_ptr<const std::string> file, std::shared_ptr<const YAML::Node> node,
           std::string key)
    : file_(std::move(file)), node_(std::move(node)), key_(std::move(key)) {}

// yaml-cpp's marks are 0-based and -1 when unknown (an empty document); ours 1-based, 0 unknown.
// The root of an empty document is placed at 1:1, where its content would start.
std::size_t Node::line() const {
  const YAML::Mark m = node_->Mark();
  if (m.line < 0) return key_.empty() ? 1 : 0;
  return static_cast<std::size_t>(m.line) + 1;
}

std::size_t Node::column() const {
  const YAML::Mark m = node_->Mark();
  if (m.line < 0) return key_.empty() ? 1 : 0;
  return static_cast<std::size_t>(m.column) + 1;
}

void Node::fail_at(std::string_view key, std::string_view what) const {
  const std::string msg = key.empty() ? std::string(what) : fmt::format("key '{}': {}", key, what);
  throw_input_error(*file_, line(), column(), msg);
}

void Node::fail(std::string_view what) const { fail_at(key_, what); }
void Node::fail_as(std::string_view key, std::string_view what) const { fail_at(key, what); }

bool Node::is_map() const { return node_->IsMap(); }
bool Node::is_sequence() const { return node_->IsSequence(); }
bool Node::is_scalar() const { return node_->IsScalar(); }
bool Node::is_null() const { return node_->IsNull(); }
bool Node::is_plain() const { return node_->IsScalar() && node_->Tag() == "?"; }
std::size_t Node::size() const { return node_->IsScalar() ? 0 : node_->size(); }

const std::string& Node::scalar() const {
  static const std::string kEmpty;
  return node_->IsScalar() ? node_->Scalar() : kEmpty;
}

std::string Node::child_key(std::string_view name) const {
  return key_.empty() ? std::string(name) : key_ + "." + std::string(name);
}

void Node::check_keys(const std::function<bool(const std::string&)>& allowed,
                      std::string_view unknown_message) const {
  std::set<std::string> seen;
  for (const auto& [k, v] : entries()) {
    const std::string& name = k.scalar();
    if (!seen.insert(name).second) k.fail("duplicate key");
    if (!allowed(name)) k.fail(unknown_message);
  }
}

void Node::check_keys(const std::vector<std::string>& allowed) const {
  check_keys(
      [&](const std::string& k) {
        for (const auto& a : allowed) {
          if (a == k) return true;
        }
        return false;
      },
      "unknown key (allowed: " + joined(allowed) + ")");
}

void Node::check_keys(std::initializer_list<std::string_view> allowed) const {
  check_keys(std::vector<std::string>(allowed.begin(), allowed.end()));
}

std::vector<std::pair<Node, Node>> Node::entries() const {
  std::vector<std::pair<Node, Node>> out;
  if (!node_->IsMap()) return out;
  for (const auto& kv : *node_) {
    const std::string key = child_key(kv.first.IsScalar() ? kv.first.Scalar() : std::string());
    out.emplace_back(Node(file_, std::make_shared<const YAML::Node>(kv.first), key),
                     Node(file_, std::make_shared<const YAML::Node>(kv.second), key));
  }
  return out;
}

std::optional<Node> Node::find(std::string_view key) const {
  if (!node_->IsMap()) return std::nullopt;
  for (const auto& kv : *node_) {
    if (kv.first.IsScalar() && kv.first.Scalar() == key) {
      return Node(file_, std::make_shared<const YAML::Node>(kv.second), child_key(key));
    }
  }
  return std::nullopt;
}

Node Node::get(std::string_view key) const {
  std::optional<Node> n = find(key);
  if (!n) fail_at(child_key(key), "missing");
  return *n;
}

Node Node::at(std::size_t i) const {
  return Node(file_, std::make_shared<const YAML::Node>((*node_)[i]),
              fmt::format("{}[{}]", key_, i));
}

std::string Node::as_string() const {
  if (!is_scalar() || scalar().empty()) fail("expected a non-empty string");
  return scalar();
}

std::string Node::as_one_of(std::initializer_list<std::string_view> allowed) const {
  const std::string s = as_string();
  std::string names;
  for (std::string_view a : allowed) {
    if (s == a) return s;
    names += (names.empty() ? "" : ", ") + std::string(a);
  }
  fail(fmt::format("expected one of {}, got '{}'", names, s));
}

double Node::as_number() const {
  if (!is_scalar()) fail("expected a number");
  try {
    return node_->as<double>();
  } catch (const YAML::Exception&) {
    fail(fmt::format("expected a number, got '{}'", scalar()));
  }
}

double Node::as_number_or_nan() const {
  return is_null() ? std::numeric_limits<double>::quiet_NaN() : as_number();
}

double Node::as_finite() const {
  const double v = as_number();
  if (!std::isfinite(v)) fail("must be finite");
  return v;
}

long long Node::as_integer() const {
  if (!is_scalar()) fail("expected an integer");
  try {
    return node_->as<long long>();
  } catch (const YAML::Exception&) {
    fail(fmt::format("expected an integer, got '{}'", scalar()));
  }
}

std::size_t Node::as_count() const {
  if (!is_scalar()) fail("expected a non-negative integer");
  long long v = 0;
  try {
    v = node_->as<long long>();
  } catch (const YAML::Exception&) {
    fail(fmt::format("expected a non-negative integer, got '{}'", scalar()));
  }
  if (v < 0) fail(fmt::format("expected a non-negative integer, got {}", v));
  return static_cast<std::size_t>(v);
}

bool Node::as_bool() const {
  if (!is_scalar()) fail("expected true or false");
  try {
    return node_->as<bool>();
  } catch (const YAML::Exception&) {
    fail(fmt::format("expected true or false, got '{}'", scalar()));
  }
}

std::vector<std::string> Node::as_strings() const {
  if (!is_sequence()) fail("expected a list of strings");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < size(); ++i) out.push_back(at(i).as_string());
  return out;
}

Eigen::VectorXd Node::as_vector(std::string_view what) const {
  if (!is_sequence()) fail(fmt::format("expected a list of numbers{}", what));
  Eigen::VectorXd v(static_cast<Eigen::Index>(size()));
  for (std::size_t i = 0; i < size(); ++i) v[static_cast<Eigen::Index>(i)] = at(i).as_finite();
  return v;
}

void Node::require_list(std::size_t n, std::string_view what) const {
  if (!is_sequence()) fail(fmt::format("expected a list of {} numbers{}", n, what));
  if (size() != n) fail(fmt::format("expected a list of {} numbers{}, got {}", n, what, size()));
}

Eigen::VectorXd Node::as_vector(std::size_t n, std::string_view what) const {
  require_list(n, what);
  return as_vector(what);
}

namespace {

struct FileKind {
  std::string_view format, name, made_by;
};

constexpr FileKind kKinds[] = {
    {"ident-robot/1", "robot.yaml", "the robot description, docs/formats.md"},
    {"ident-friction/1", "friction.yaml", "written by 'ident friction'"},
    {"ident-payload/1", "payload.yaml", "written by 'ident payload'"},
    {"ident-detector/1", "detector.yaml", "written by 'ident detect'"},
    {"ident-columns/1", "column map", "docs/formats.md"},
    {"ident-truth/1", "truth.yaml", "written by 'ident simulate'"},
    {"ident-excite/1", "traj.yaml", "written by 'ident excite'"},
    {"ident-metrics/1", "metrics.yaml", "written by --metrics"},
    {"ident-dynamics-metrics/1", "metrics.yaml", "written by 'ident dynamics --metrics'"},
    {"ident-base-parameters/1", "base parameters file", "written by 'ident dynamics'"},
};

const FileKind* find_kind(std::string_view format) {
  for (const FileKind& k : kKinds)
    if (k.format == format) return &k;
  return nullptr;
}

/// "a friction.yaml ('ident-friction/1')", or "YAML" for no expected format.
std::string expected_kind(std::string_view format) {
  if (format.empty()) return "YAML";
  const FileKind* k = find_kind(format);
  return k ? fmt::format("a {} ('{}')", k->name, format) : fmt::format("'{}'", format);
}

/// An XML document where YAML was expected: a URDF (its <robot name="..."> quoted) or other XML.
void reject_xml(std::string_view text, const std::string& path, std::string_view format) {
  std::size_t at = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;  // a UTF-8 byte order mark
  while (at < text.size() && std::isspace(static_cast<unsigned char>(text[at]))) ++at;
  if (at >= text.size() || text[at] != '<') return;
  const std::size_t line =
      1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + at, '\n'));
  const std::size_t line_start =
      text.rfind('\n', at) == std::string_view::npos ? 0 : text.rfind('\n', at) + 1;
  const std::size_t column = at - line_start + 1;
  const std::size_t robot = text.find("<robot", at);
  if (robot == std::string_view::npos) {
    throw_input_error(
        path, line, column,
        fmt::format("this is an XML file, not YAML: expected {}", expected_kind(format)));
  }
  const std::size_t close = text.find('>', robot);
  std::string element(text.substr(robot, close == std::string_view::npos ? 40 : close - robot + 1));
  if (element.size() > 60) element = element.substr(0, 57) + "...";
  for (char& c : element)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  const std::string what = fmt::format("this is a URDF (XML, {}), not YAML", element);
  if (format == "ident-robot/1") {
    throw_input_error(path, line, column,
                      what +
                          ": a robot.yaml names its URDF (format: ident-robot/1, urdf: <this "
                          "file>, base_link, tip_link, joints with their drives; "
                          "docs/formats.md)");
  }
  throw_input_error(
      path, line, column,
      fmt::format("{}: expected {}{}", what, expected_kind(format),
                  format.empty() ? "" : "; a URDF is named by robot.yaml's urdf: key"));
}

}  // namespace

std::string describe_format(std::string_view format) {
  if (const FileKind* k = find_kind(format))
    return fmt::format("a {} ('{}', {})", k->name, format, k->made_by);
  return fmt::format("a file of format '{}'", format);
}

Node parse(std::string_view text, const std::string& path, std::string_view format) {
  reject_xml(text, path, format);
  Node root = parse(text, path);
  if (!root.is_map()) return root;
  const std::optional<Node> f = root.find("format");
  if (!f || !f->is_scalar() || f->scalar() == format) return root;
  if (!find_kind(f->scalar())) {  // another version or no ident format: the reader's message
    f->fail(fmt::format("expected '{}', got '{}'", format, f->scalar()));
  }
  f->fail(fmt::format("this is {}, not {}", describe_format(f->scalar()), expected_kind(format)));
}

Node parse(std::string_view text, const std::string& path) {
  reject_xml(text, path, "");
  auto root = std::make_shared<YAML::Node>();
  try {
    *root = YAML::Load(std::string(text));
  } catch (const YAML::ParserException& e) {
    throw_input_error(path, static_cast<std::size_t>(e.mark.line) + 1,
                      static_cast<std::size_t>(e.mark.column) + 1, "YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw_input_error(path, 0, 0, std::string("cannot read: ") + e.what());
  }
  return Node(std::make_shared<const std::string>(path), std::move(root), "");
}

namespace {
std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::error_code ec;
    throw_input_error(path, 0, 0,
                      std::filesystem::exists(path, ec) ? "cannot open" : "no such file");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw_input_error(path, 0, 0, "cannot read");
  return ss.str();
}
}  // namespace

Node load_file(const std::string& path) { return parse(read_text(path), path); }

Node load_file(const std::string& path, std::string_view format) {
  return parse(read_text(path), path, format);
}

// ---------------------------------------------------------------------------------------------
// Writing

std::string number(double x) {
  if (std::isnan(x)) return ".nan";
  if (std::isinf(x)) return x > 0 ? ".inf" : "-.inf";
  if (x == 0.0) return "0";  // also -0
  return fmt::format("{}", x);
}

std::string number_or_null(double x) { return std::isnan(x) ? "null" : number(x); }

std::string list(const Eigen::Ref<const Eigen::VectorXd>& v, bool nan_as_null) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    out += (i ? ", " : "") + (nan_as_null ? number_or_null(v[i]) : number(v[i]));
  }
  return out + "]";
}

namespace {

// Plain only for text YAML 1.1/1.2 reads back as this string: starts with a letter, '_', '/' or
// '.' (not ".nan"-like), then letters, digits and _ . / - only, and is not a boolean or null.
bool plain_safe(std::string_view s) {
  if (s.empty()) return false;
  static const std::set<std::string> reserved = {"true", "false", "null", "yes", "no",
                                                 "on",   "off",   "y",    "n",   "~"};
  std::string lower;
  for (char c : s) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (reserved.count(lower) != 0) return false;
  const unsigned char c0 = static_cast<unsigned char>(s[0]);
  if (!(std::isalpha(c0) != 0 || s[0] == '_' || s[0] == '/' || s[0] == '.')) return false;
  if (s[0] == '.' && s.size() > 1 && std::isalpha(static_cast<unsigned char>(s[1])) != 0) {
    return false;  // .nan, .inf
  }
  for (char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (!(std::isalnum(u) != 0 || c == '_' || c == '.' || c == '/' || c == '-')) return false;
  }
  return true;
}

}  // namespace

std::string quoted(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += fmt::format("\\x{:02x}", static_cast<unsigned>(static_cast<unsigned char>(c)));
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string str(std::string_view s) { return plain_safe(s) ? std::string(s) : quoted(s); }

std::string list(const std::vector<std::string>& strings) {
  std::string out = "[";
  for (std::size_t i = 0; i < strings.size(); ++i) out += (i ? ", " : "") + str(strings[i]);
  return out + "]";
}

}  // namespace ident::yaml
