// check_summaries (information.hpp): the --check score in one line per log.

#include <fmt/format.h>

#include <cmath>

#include "ident/excite/information.hpp"

namespace ident::excite {

std::vector<std::string> check_summaries(const RobotModel& model, const std::vector<Log>& logs,
                                         const ParameterSet& set) {
  InformationOptions io;
  io.velocity_limit = Eigen::VectorXd::Ones(model.dof());
  for (int j = 0; j < model.dof(); ++j) {
    const auto& v = model.bodies()[static_cast<std::size_t>(j)].velocity_limit;
    if (v && *v > 0.0) io.velocity_limit[j] = *v;
  }
  InformationModel info(model, set, io);
  std::vector<std::string> out;
  for (const Log& log : logs) {
    const InformationReport r = info.score(log);
    const double per_sample =
        r.log_det - static_cast<double>(r.names.size()) * std::log(static_cast<double>(r.samples));
    std::string line =
        fmt::format("log det F {:.1f} ({:.1f} per sample), condition {:.4g}, rank {}/{}", r.log_det,
                    per_sample, r.condition, r.rank, r.names.size());
    if (!r.unidentified.empty()) line += fmt::format(", {} unidentified", r.unidentified.size());
    out.push_back(line);
  }
  return out;
}

}  // namespace ident::excite
