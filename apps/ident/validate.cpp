// `ident validate`: friction.yaml against logs -> summary, report.html, metrics.yaml. Thin.

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>

#include "commands.hpp"
#include "log_input.hpp"
#include "notes.hpp"
#include "ident/core/atomic_file.hpp"
#include "ident/core/error.hpp"
#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/friction_yaml.hpp"
#include "ident/payload/payload_yaml.hpp"
#include "ident/report/friction_report.hpp"
#include "validate_options.hpp"

namespace ident::app {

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
  for (const std::string& path : o.logs) logs.push_back(input.read(path));
  std::vector<const Log*> fit_logs, held;
  for (const Log& l : logs) {
    const bool fitted = std::find(ff.logs.begin(), ff.logs.end(), l.path) != ff.logs.end();
    (fitted ? fit_logs : held).push_back(&l);
    prov.add_input(fitted ? "log (fit)" : "log (held out)", l.path);
    inputs.push_back(l.path);
  }
  Notes notes;
  for (const Log& l : logs) notes.add_dropped_rows(l);

  const auto evaluations = report::evaluate_logs(model, ff, fit_logs, held);
  fmt::print("{}", report::format_metrics_summary(ff, evaluations));
  // All outputs checked (against the inputs and each other), then all written: a refused output
  // means no output at all.
  OutputSet outputs(inputs);
  if (!o.metrics.empty())
    outputs.add(o.metrics, report::format_metrics_yaml(ff, o.friction, evaluations));
  if (!o.report.empty()) {
    report::FrictionReportInputs ri;
    ri.model = &model;
    ri.friction = ff;
    ri.title = "Friction model validation";
    ri.fit_logs = fit_logs;
    ri.heldout_logs = held;
    ri.provenance = prov;
    outputs.add(o.report, report::format_friction_report(ri, evaluations));
  }
  outputs.commit();
  notes.print();
  return 0;
}

}  // namespace ident::app
