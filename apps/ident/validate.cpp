// `ident validate`: friction.yaml against logs -> summary, report.html, metrics.yaml. Thin.

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "log_input.hpp"
#include "notes.hpp"
#include "progress.hpp"
#include "ident/core/atomic_file.hpp"
#include "ident/core/error.hpp"
#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/friction_yaml.hpp"
#include "ident/payload/payload_yaml.hpp"
#include "ident/report/checksum.hpp"
#include "ident/report/friction_report.hpp"
#include "validate_options.hpp"

namespace ident::app {
namespace {

// Where friction.yaml's recorded paths are looked for: they were written as typed, relative to
// the fit's working directory, which the file does not record; the common cases are that the
// fit ran here, or beside the friction file.
std::vector<std::string> recorded_bases(const std::string& friction_path) {
  std::vector<std::string> bases = {""};
  const std::string dir = std::filesystem::path(friction_path).parent_path().string();
  if (!dir.empty()) bases.push_back(dir);
  return bases;
}

std::string lexical(const std::string& path) {
  return std::filesystem::path(path).lexically_normal().string();
}

// Per log: fitted when it is one of the recorded logs by file identity or content (a copy of a
// fitted log is fitted too). A recorded log that cannot be found is compared by its normalized
// path only, with a note.
std::vector<bool> find_fitted(const FrictionFile& ff, const std::string& friction_path,
                              const std::vector<Log>& logs, Notes& notes) {
  std::vector<bool> fitted(logs.size(), false);
  const std::vector<std::string> bases = recorded_bases(friction_path);
  for (const std::string& recorded : ff.logs) {
    bool found = false;
    for (std::size_t k = 0; k < logs.size(); ++k) {
      const report::RecordedFile r = report::compare_recorded_file(recorded, logs[k].path, bases);
      found = r.match != report::RecordedFile::Match::kMissing;
      if (r.match == report::RecordedFile::Match::kSame ||
          (!found && lexical(recorded) == lexical(logs[k].path)))
        fitted[k] = true;
    }
    if (!found)
      notes.add(
          fmt::format("{}: fitted log '{}' not found from here nor beside the friction "
                      "file; a log counts as fitted on it only under the same path",
                      friction_path, recorded));
  }
  return fitted;
}

// A warning when the friction file was fitted with another robot.yaml (by identity and content);
// a note when its robot cannot be found.
void check_robot(const FrictionFile& ff, const std::string& friction_path, const std::string& robot,
                 Notes& notes, std::vector<std::string>& warnings) {
  if (ff.robot.empty()) return;
  const report::RecordedFile r =
      report::compare_recorded_file(ff.robot, robot, recorded_bases(friction_path));
  if (r.match == report::RecordedFile::Match::kDifferent) {
    warnings.push_back(
        fmt::format("{}: fitted with robot '{}', which differs from --robot '{}' "
                    "(another file with other content): its parameters may not "
                    "belong to this robot",
                    friction_path, r.resolved, robot));
  } else if (r.match == report::RecordedFile::Match::kMissing) {
    notes.add(
        fmt::format("{}: its robot '{}' not found from here nor beside the friction file; "
                    "not compared with --robot",
                    friction_path, ff.robot));
  }
}

}  // namespace

int run_validate(const ValidateOptions& o) {
  if (o.logs.empty()) throw InputError("--log: at least one log is needed");
  if (!o.report.empty() && o.report == o.metrics)
    throw UsageError("--report and --metrics must be different files");
  RobotModel model = RobotModel::load(o.robot);
  std::vector<std::string> inputs = {o.robot, o.friction};
  report::Provenance prov;
  prov.command = o.command;
  prov.version = o.version;
  prov.add_input("robot", o.robot);
  prov.add_input("friction", o.friction);
  if (!o.payload.empty()) {
    const PayloadFile pf = read_payload_yaml(o.payload);
    const Eigen::Matrix<double, 6, 1>& I = pf.value.inertia;  // ixx, iyy, izz, ixy, ixz, iyz
    Eigen::Matrix3d inertia;
    inertia << I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2];
    model = model.with_payload(pf.value.mass, pf.value.com,
                               pf.has_inertia ? inertia : Eigen::Matrix3d::Zero());
    inputs.push_back(o.payload);
    prov.add_input("payload", o.payload);
  }
  const int n = model.dof();
  const FrictionFile ff = read_friction_yaml(o.friction);
  warn_read_options(ff, o.friction, {o.columns, o.skip_rows, o.allow_nan, o.drop_invalid_rows});
  if (static_cast<int>(ff.joints.size()) != n)
    throw InputError(
        fmt::format("{}: has {} joints, the robot has {}", o.friction, ff.joints.size(), n));

  const LogInput input(model, o.columns, o.allow_nan, o.skip_rows, o.drop_invalid_rows);
  if (!o.columns.empty()) {
    inputs.push_back(o.columns);
    prov.add_input("columns", o.columns);
  }
  std::vector<Log> logs;
  logs.reserve(o.logs.size());
  Progress progress;
  for (const std::string& path : o.logs) {
    progress.stage(reading(path, logs.size(), o.logs.size()));
    logs.push_back(input.read(path));
  }
  Notes notes;
  std::vector<std::string> warnings;
  check_robot(ff, o.friction, o.robot, notes, warnings);
  const std::vector<bool> fitted = find_fitted(ff, o.friction, logs, notes);
  std::vector<const Log*> fit_logs, held;
  for (std::size_t k = 0; k < logs.size(); ++k) {
    (fitted[k] ? fit_logs : held).push_back(&logs[k]);
    prov.add_input(fitted[k] ? "log (fit)" : "log (held out)", logs[k].path);
    inputs.push_back(logs[k].path);
  }
  for (const Log& l : logs) notes.add_dropped_rows(l);
  if (ff.terms.temperature) {
    for (const Log& l : logs) {
      if (!l.has_temperature)
        notes.add(
            fmt::format("{}: no temperature columns: the temperature term is evaluated at "
                        "each joint's reference temperature",
                        l.path));
    }
  }

  progress.stage("evaluating " + logs_text(logs));
  const auto evaluations = report::evaluate_logs(model, ff, fit_logs, held);
  // The parameter checks over the speeds of the logs validated here (where the model is used);
  // the fit's own speed range is not in friction.yaml, so nothing is checked beyond it.
  std::vector<const Log*> all_logs;
  for (const Log& l : logs) all_logs.push_back(&l);
  const auto trust = assess_friction(ff, speeds_seen(all_logs), Eigen::VectorXd());
  progress.clear();
  fmt::print("{}", report::format_trust_summary(ff, trust, "these logs' speeds"));
  fmt::print("{}", report::format_metrics_summary(ff, evaluations));
  // All outputs checked (against the inputs and each other), then all written: a refused output
  // means no output at all.
  OutputSet outputs(inputs);
  if (!o.metrics.empty())
    outputs.add(o.metrics, report::format_metrics_yaml(ff, o.friction, evaluations, trust));
  if (!o.report.empty()) {
    report::FrictionReportInputs ri;
    ri.model = &model;
    ri.friction = ff;
    ri.title = "Friction model validation";
    ri.fit_logs = fit_logs;
    ri.heldout_logs = held;
    ri.trust = trust;
    ri.provenance = prov;
    outputs.add(o.report, report::format_friction_report(ri, evaluations));
  }
  outputs.commit();
  notes.print();
  for (const std::string& w : warnings) fmt::print(stderr, "warning: {}\n", w);
  return 0;
}

}  // namespace ident::app
