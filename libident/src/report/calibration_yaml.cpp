#include "ident/report/calibration_yaml.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "ident/core/error.hpp"
#include "yaml/strict_yaml.hpp"

namespace ident::report {
namespace {

std::string yes_no(bool b) { return b ? "true" : "false"; }

/// `p` joined to `dir` when relative; "" stays "".
std::string in_dir(const std::string& dir, const std::string& p) {
  if (p.empty() || std::filesystem::path(p).is_absolute()) return p;
  return (std::filesystem::path(dir) / p).string();
}

}  // namespace

std::string format_calibration_yaml(const CalibrationFile& f) {
  using yaml::str;
  std::string y = "format: ident-calibration/1\n";
  y += "version: " + str(f.version) + "\ncommand: " + str(f.command) + "\n";
  y += "robot: " + str(f.robot) + "\nrobot_given: " + str(f.robot_given) + "\n";
  if (!f.columns.empty()) y += "columns: " + str(f.columns) + "\n";
  y += fmt::format(
      "read: {{skip_rows: {}, allow_nan: {}, drop_invalid_rows: {}, torque_timing: {}}}\n",
      f.skip_rows, yes_no(f.allow_nan), yes_no(f.drop_invalid_rows), str(f.torque_timing));
  y += "files:\n";
  const std::pair<const char*, const std::string*> files[] = {{"friction", &f.friction},
                                                              {"detector", &f.detector},
                                                              {"payload", &f.payload},
                                                              {"report", &f.report}};
  for (const auto& [key, value] : files)
    if (!value->empty()) y += fmt::format("  {}: {}\n", key, str(*value));
  y += "stages: " + yaml::list(f.stages) + "\n";
  y += "inputs:\n";
  for (const CalibrationInput& in : f.inputs) {
    y += fmt::format("  - {{role: {}, path: {}, bytes: {}, fnv1a64: {}}}\n", str(in.role),
                     str(in.path), in.bytes, str(in.fnv1a64));
  }
  return y;
}

CalibrationFile read_calibration_dir(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / "calibration.yaml").string();
  if (!std::filesystem::is_regular_file(path)) {
    throw InputError(dir +
                     ": not a calibration folder (no calibration.yaml; `ident calibrate "
                     "--out DIR` writes one)");
  }
  const yaml::Node root = yaml::load_file(path);
  if (!root.is_map()) root.fail("expected a mapping (format: ident-calibration/1)");
  root.check_keys({"format", "version", "command", "robot", "robot_given", "columns", "read",
                   "files", "stages", "inputs"});
  const yaml::Node format = root.get("format");
  if (format.as_string() != "ident-calibration/1")
    format.fail("expected 'ident-calibration/1', got '" + format.scalar() + "'");
  CalibrationFile f;
  if (const auto v = root.find("version")) f.version = v->as_string();
  if (const auto c = root.find("command")) f.command = c->as_string();
  f.robot = in_dir(dir, root.get("robot").as_string());
  if (const auto r = root.find("robot_given")) f.robot_given = r->as_string();
  if (const auto c = root.find("columns")) f.columns = in_dir(dir, c->as_string());
  if (const auto r = root.find("read")) {
    if (!r->is_map()) r->fail("expected a mapping {skip_rows, allow_nan, drop_invalid_rows, ...}");
    r->check_keys({"skip_rows", "allow_nan", "drop_invalid_rows", "torque_timing"});
    if (const auto s = r->find("skip_rows")) f.skip_rows = s->as_count();
    if (const auto a = r->find("allow_nan")) f.allow_nan = a->as_bool();
    if (const auto d = r->find("drop_invalid_rows")) f.drop_invalid_rows = d->as_bool();
    if (const auto t = r->find("torque_timing"))
      f.torque_timing = t->as_one_of({"sampled", "held"});
  }
  if (const auto files = root.find("files")) {
    if (!files->is_map()) files->fail("expected a mapping {friction, detector, payload, report}");
    files->check_keys({"friction", "detector", "payload", "report"});
    const std::pair<const char*, std::string*> keys[] = {{"friction", &f.friction},
                                                         {"detector", &f.detector},
                                                         {"payload", &f.payload},
                                                         {"report", &f.report}};
    for (const auto& [key, value] : keys)
      if (const auto n = files->find(key)) *value = in_dir(dir, n->as_string());
  }
  if (const auto s = root.find("stages")) f.stages = s->as_strings();
  if (const auto ins = root.find("inputs")) {
    if (!ins->is_sequence()) ins->fail("expected a list of {role, path, bytes, fnv1a64}");
    for (std::size_t i = 0; i < ins->size(); ++i) {
      const yaml::Node e = ins->at(i);
      if (!e.is_map()) e.fail("expected a mapping {role, path, bytes, fnv1a64}");
      e.check_keys({"role", "path", "bytes", "fnv1a64"});
      f.inputs.push_back({e.get("role").as_string(), e.get("path").as_string(),
                          e.get("bytes").as_count(), e.get("fnv1a64").as_string()});
    }
  }
  return f;
}

}  // namespace ident::report
