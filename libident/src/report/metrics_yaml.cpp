// The metrics of each log (evaluate_logs) and metrics.yaml for CI gating (metrics.hpp).

#include "ident/report/metrics.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iterator>
#include <stdexcept>

#include "html_common.hpp"
#include "ident/core/atomic_file.hpp"
#include "yaml/strict_yaml.hpp"

namespace ident::report {

std::vector<LogEvaluation> evaluate_logs(const RobotModel& model, const FrictionFile& friction,
                                         const std::vector<const Log*>& fit_logs,
                                         const std::vector<const Log*>& heldout_logs,
                                         const EvaluateOptions& options) {
  std::vector<LogEvaluation> out;
  for (int pass = 0; pass < 2; ++pass) {
    for (const Log* log : pass == 0 ? fit_logs : heldout_logs) {
      if (log == nullptr) throw std::invalid_argument("evaluate_logs: null log");
      out.push_back({log->path,
                     pass == 0,
                     evaluate_friction(model, friction, *log, options),
                     speeds_seen({log}),
                     {}});
    }
  }
  // The fit logs' speeds, for the held-out logs' extrapolation check only (one fit log: its own).
  Eigen::VectorXd fit_speed;
  if (!fit_logs.empty() && !heldout_logs.empty())
    fit_speed = fit_logs.size() == 1 ? out.front().speed : speeds_seen(fit_logs);
  for (LogEvaluation& e : out)
    e.trust = assess_metrics(e.evaluation, e.speed, e.fitted ? Eigen::VectorXd() : fit_speed);
  return out;
}

namespace detail {

void append_residual_metrics(std::string& o, const char* indent, const char* name,
                             const ResidualMetrics& m) {
  fmt::format_to(std::back_inserter(o),
                 "{}{}: {{samples: {}, rms: {}, nrmse: {}, r2: {}, max_error: {}}}\n", indent, name,
                 m.samples, yaml::number(m.rms), yaml::number(m.nrmse), yaml::number(m.r2),
                 yaml::number(m.max_error));
}

void append_flags(std::string& o, const char* indent, const JointTrust& t) {
  auto out = std::back_inserter(o);
  if (t.flags.empty()) {
    fmt::format_to(out, "{}flags: []\n", indent);
    return;
  }
  fmt::format_to(out, "{}flags:\n", indent);
  for (const TrustFlag& f : t.flags) {
    fmt::format_to(out, "{}  - {{check: {}, parameter: {}, message: {}}}\n", indent,
                   to_string(f.check), yaml::str(f.parameter), yaml::str(f.message));
  }
}

void append_joint_metrics(std::string& o, const std::string& name, const JointMetrics& m) {
  fmt::format_to(std::back_inserter(o),
                 "      - name: {}\n        samples: {}\n        rms: {}\n        nrmse: {}\n  "
                 "      r2: {}\n        max_error: {}\n",
                 yaml::str(name), m.all.samples, yaml::number(m.all.rms), yaml::number(m.all.nrmse),
                 yaml::number(m.all.r2), yaml::number(m.all.max_error));
  append_residual_metrics(o, "        ", "moving", m.moving);
  append_residual_metrics(o, "        ", "rest", m.rest);
}

}  // namespace detail

std::string format_metrics_yaml(const FrictionFile& friction, const std::string& friction_path,
                                const std::vector<LogEvaluation>& evaluations,
                                const std::vector<JointTrust>& trust) {
  std::string o = "format: ident-metrics/1\n";
  auto out = std::back_inserter(o);
  if (!friction_path.empty()) fmt::format_to(out, "friction: {}\n", yaml::str(friction_path));
  fmt::format_to(out, "model: {}\n", to_string(friction.model));
  if (!trust.empty()) o += "trust:\n";
  for (std::size_t j = 0; j < trust.size(); ++j) {
    const std::string name =
        j < friction.joints.size() ? friction.joints[j].name : fmt::format("joint{}", j + 1);
    fmt::format_to(out, "  - name: {}\n    trusted: {}\n", yaml::str(name),
                   trust[j].trusted() ? "true" : "false");
    detail::append_flags(o, "    ", trust[j]);
  }
  o += evaluations.empty() ? "logs: []\n" : "logs:\n";
  for (const auto& e : evaluations) {
    fmt::format_to(out, "  - path: {}\n    fitted: {}\n    joints:\n", yaml::str(e.path),
                   e.fitted ? "true" : "false");
    for (std::size_t j = 0; j < e.evaluation.joints.size(); ++j) {
      const std::string name =
          j < friction.joints.size() ? friction.joints[j].name : fmt::format("joint{}", j + 1);
      detail::append_joint_metrics(o, name, e.evaluation.joints[j]);
      detail::append_flags(o, "        ", j < e.trust.size() ? e.trust[j] : JointTrust{});
    }
  }
  return o;
}

void write_metrics_yaml(const std::string& path, const FrictionFile& friction,
                        const std::string& friction_path,
                        const std::vector<LogEvaluation>& evaluations,
                        const std::vector<std::string>& inputs,
                        const std::vector<JointTrust>& trust) {
  write_file_atomically(path, format_metrics_yaml(friction, friction_path, evaluations, trust),
                        inputs);
}

}  // namespace ident::report
