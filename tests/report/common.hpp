#pragma once
// Shared set-up of the report tests: the shipped UR10e friction dataset, fitted once.

#include <string>
#include <vector>

#include "../support/paths.hpp"
#include "ident/fit/friction_fit.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/report/friction_report.hpp"
#include "ident/payload/payload_fit.hpp"
#include "ident/report/payload_report.hpp"

namespace ident::test {

struct Ur10eFixture {
  RobotModel model;
  Log log;
  FrictionFitResult fit;
};

inline const Ur10eFixture& ur10e_fixture() {
  static const Ur10eFixture f = [] {
    Ur10eFixture x{RobotModel::load(source_path("models/ur10e/robot.yaml")), {}, {}};
    LogOptions lo;
    lo.n_joints = x.model.dof();
    lo.current_gain = x.model.current_gains();
    x.log = read_log(source_path("datasets/ur10e_friction.csv"), lo);
    FrictionFitOptions fo;
    fo.model = FrictionModelType::kOdd;
    x.fit = fit_friction(x.model, {x.log}, fo);
    return x;
  }();
  return f;
}

// The shipped payload run (2.5 kg at (0.01, -0.02, 0.08) m, datasets/ur10e_payload.truth.yaml)
// fitted with the friction of the fixture above: dynamic method, static as the cross-check, as the
// CLI does.
struct PayloadFixture {
  Log log;
  PayloadFitResult dynamic, statics;
};

inline const PayloadFixture& payload_fixture() {
  static const PayloadFixture p = [] {
    const Ur10eFixture& f = ur10e_fixture();
    PayloadFixture x;
    LogOptions lo;
    lo.n_joints = f.model.dof();
    lo.current_gain = f.model.current_gains();
    x.log = read_log(source_path("datasets/ur10e_payload.csv"), lo);
    PayloadFitOptions po;
    x.dynamic = fit_payload(f.model, {x.log}, f.fit.file, po);
    po.method = PayloadMethod::kStatic;
    x.statics = fit_payload(f.model, {x.log}, f.fit.file, po);
    return x;
  }();
  return p;
}

inline report::PayloadReportInputs payload_report_inputs(const Ur10eFixture& f,
                                                         const PayloadFixture& p,
                                                         const PayloadFitResult& result,
                                                         const std::vector<const Log*>& logs) {
  report::PayloadReportInputs in;
  in.model = &f.model;
  in.friction = &f.fit.file;
  in.result = &result;
  in.cross_check = &p.statics;
  in.logs = logs;
  in.provenance.command =
      "ident payload --robot models/ur10e/robot.yaml --friction f.yaml --log "
      "datasets/ur10e_payload.csv --out p.yaml --report p.html";
  in.provenance.version = "test";
  in.provenance.add_input("log", source_path("datasets/ur10e_payload.csv"));
  return in;
}

inline report::FrictionReportInputs report_inputs(const Ur10eFixture& f,
                                                  const std::vector<const Log*>& fit_logs,
                                                  const std::vector<const Log*>& held) {
  report::FrictionReportInputs in;
  in.model = &f.model;
  in.friction = f.fit.file;
  in.fit_logs = fit_logs;
  in.heldout_logs = held;
  in.fit = &f.fit;
  for (const auto& j : f.fit.joints) in.covariance.push_back(j.ls.covariance);
  in.provenance.command =
      "ident friction --robot models/ur10e/robot.yaml --log datasets/ur10e_friction.csv --report "
      "r.html";
  in.provenance.version = "test";
  in.provenance.add_input("robot", source_path("models/ur10e/robot.yaml"));
  return in;
}

inline std::size_t count(const std::string& text, const std::string& what) {
  std::size_t c = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + what.size())) ++c;
  return c;
}

}  // namespace ident::test
