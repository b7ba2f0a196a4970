// The payload report and its metrics: content, numbers carried exactly, what the estimate explains,
// unobserved combinations named with their poses, determinism, size.

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <catch2/catch.hpp>

#include "common.hpp"
#include "ident/report/svg.hpp"

using namespace ident;
using namespace ident::test;

namespace {

// The log repeated back to back (time continued) until it has at least `samples` samples.
Log tile_to(const Log& in, std::size_t samples) {
  const int reps = static_cast<int>(samples / in.n_samples()) + 1;
  Log out;
  out.path = "tiled.csv";
  out.n_joints = in.n_joints;
  const auto N = static_cast<Eigen::Index>(in.n_samples());
  const double period = in.t.back() - in.t.front() + in.dt_median;
  out.q.resize(in.n_joints, N * reps);
  out.dq.resize(in.n_joints, N * reps);
  out.tau.resize(in.n_joints, N * reps);
  for (int r = 0; r < reps; ++r) {
    for (double t : in.t) out.t.push_back(t + r * period);
    out.q.middleCols(r * N, N) = in.q;
    out.dq.middleCols(r * N, N) = in.dq;
    out.tau.middleCols(r * N, N) = in.tau;
  }
  update_time_steps(out);
  return out;
}

}  // namespace

TEST_CASE("payload report: sections, numbers, plots, provenance, deterministic",
          "[report][payload]") {
  const auto& f = ur10e_fixture();
  const auto& p = payload_fixture();
  const int n = f.model.dof();
  REQUIRE(p.dynamic.identifiable);
  const auto ev = report::evaluate_payload_logs(f.model, f.fit.file, p.dynamic, {&p.log});
  REQUIRE(ev.size() == 1);
  REQUIRE(ev[0].has_with);
  const auto in = payload_report_inputs(f, p, p.dynamic, {&p.log});
  const std::string html = report::format_payload_report(in, ev);
  // One residual-vs-prediction plot per joint and log.
  CHECK(count(html, "<svg") == static_cast<std::size_t>(n));
  CHECK(count(html, "</svg>") == static_cast<std::size_t>(n));
  CHECK(html.rfind("<!DOCTYPE html>", 0) == 0);
  CHECK(html.find("<script") == std::string::npos);
  CHECK(html.find("https://") == std::string::npos);
  for (const char* section : {"id=\"estimate\"", "id=\"identifiability\"", "id=\"physical\"",
                              "id=\"fit\"", "id=\"provenance\""}) {
    CHECK(html.find(section) != std::string::npos);
  }
  // The estimate and its 1-sigma, as the table formats them; the cross-check's mass too.
  CHECK(html.find("<td>" + report::format_number(p.dynamic.value.mass, 5) + "</td><td>" +
                  report::format_number(p.dynamic.standard_error.mass, 3) + "</td>") !=
        std::string::npos);
  CHECK(html.find("<td>" + report::format_number(p.statics.value.mass, 5) + "</td>") !=
        std::string::npos);
  CHECK(html.find("Every parameter is identifiable") != std::string::npos);
  CHECK(html.find("identified, physically consistent") != std::string::npos);
  CHECK(html.find(in.provenance.inputs[0].file.fnv1a64) != std::string::npos);
  CHECK(html.find(report::xml_escape(in.provenance.command)) != std::string::npos);
  CHECK(html == report::format_payload_report(in, ev));

  auto bad = in;
  bad.logs.clear();
  CHECK_THROWS_AS(report::format_payload_report(bad, ev), std::invalid_argument);
  bad = in;
  bad.result = nullptr;
  CHECK_THROWS_AS(report::format_payload_report(bad, ev), std::invalid_argument);
}

TEST_CASE(
    "payload fit quality: modelling the estimate removes the payload's torque from the residual",
    "[report][payload]") {
  const auto& f = ur10e_fixture();
  const auto& p = payload_fixture();
  const auto ev = report::evaluate_payload_logs(f.model, f.fit.file, p.dynamic, {&p.log});
  REQUIRE(ev[0].has_with);
  const auto& without = ev[0].without.joints;
  const auto& with = ev[0].with.joints;
  // Same friction prediction both ways; only r changes.
  CHECK(ev[0].with.predicted.isApprox(ev[0].without.predicted));
  // 2.5 kg at ~0.6-1.2 m from the shoulder and elbow axes is 15-30 N·m of gravity torque, far above
  // the friction model's error (~1 N·m, the fixture's fit rms): without the payload the moving rms
  // there is dominated by it; with the estimate it must fall to the friction-model level.
  for (int j : {1, 2}) {
    INFO("joint " << j + 1 << ": moving rms without " << without[j].moving.rms << ", with "
                  << with[j].moving.rms);
    CHECK(without[j].moving.rms > 5.0);
    CHECK(with[j].moving.rms < 0.2 * without[j].moving.rms);
    CHECK(with[j].moving.r2 > 0.9);
  }
  // Base joint: gravity does not act on it; the payload only adds inertia. It must not get worse
  // by more than noise.
  CHECK(with[0].moving.rms < without[0].moving.rms * 1.1 + 0.05);
  const std::string text = report::format_payload_fit_summary(f.fit.file, ev);
  CHECK(text.find(f.fit.file.joints[1].name) != std::string::npos);
  CHECK(text.find(fmt::format("{:>8.3g}", with[1].moving.rms)) != std::string::npos);
}

TEST_CASE("payload metrics.yaml carries the estimate and both evaluations exactly",
          "[report][payload][metrics]") {
  const auto& f = ur10e_fixture();
  const auto& p = payload_fixture();
  const auto ev = report::evaluate_payload_logs(f.model, f.fit.file, p.dynamic, {&p.log});
  const YAML::Node y =
      YAML::Load(report::format_payload_metrics_yaml(f.model, f.fit.file, "f.yaml", p.dynamic, ev));
  CHECK(y["format"].as<std::string>() == "ident-metrics/1");
  CHECK(y["friction"].as<std::string>() == "f.yaml");
  const YAML::Node pl = y["payload"];
  CHECK(pl["frame"].as<std::string>() == f.model.tip_link());
  CHECK(pl["mass"].as<double>() == p.dynamic.value.mass);
  for (int a = 0; a < 3; ++a) CHECK(pl["com"][a].as<double>() == p.dynamic.value.com[a]);
  CHECK(pl["stderr"]["mass"].as<double>() == p.dynamic.standard_error.mass);
  CHECK(pl["identifiable"].as<bool>());
  CHECK(pl["consistent"].as<bool>() == p.dynamic.physical.consistent);
  REQUIRE(y["logs"].size() == 1);
  CHECK(y["logs"][0]["payload_modelled"].as<bool>());
  const YAML::Node joints = y["logs"][0]["joints"];
  REQUIRE(joints.size() == static_cast<std::size_t>(f.model.dof()));
  for (std::size_t j = 0; j < joints.size(); ++j) {
    CHECK(joints[j]["name"].as<std::string>() == f.fit.file.joints[j].name);
    CHECK(joints[j]["rms"].as<double>() == ev[0].with.joints[j].all.rms);
    CHECK(joints[j]["moving"]["r2"].as<double>() == ev[0].with.joints[j].moving.r2);
    CHECK(joints[j]["without_payload"]["moving"]["rms"].as<double>() ==
          ev[0].without.joints[j].moving.rms);
  }
}

TEST_CASE(
    "payload report names an unobserved combination, its reason and the poses that would observe "
    "it",
    "[report][payload]") {
  const auto& f = ur10e_fixture();
  const auto& p = payload_fixture();
  // The fit's identifiability result, as fit_payload gives it for one flange orientation (the
  // content comes from payload_fit; this checks that the report shows all of it).
  PayloadFitResult r = p.dynamic;
  UnobservedDirections u;
  u.basis = Eigen::Vector4d(0, 0, 0, 1);
  u.singular_ratio = {1e-4};
  u.description = {"1 m c_z"};
  u.confounded = {3};
  u.gravity_axis = true;
  u.gravity_tip = Eigen::Vector3d(0.43, -0.15, -0.89);
  u.reason = "gravity pointed along (0.43, -0.15, -0.89) in the flange frame in every sample used";
  u.suggested_poses = {Eigen::VectorXd::Constant(f.model.dof(), 0.5),
                       Eigen::VectorXd::Constant(f.model.dof(), -0.25)};
  r.unobserved = {u};
  r.identifiable = false;
  r.value.com[2] = NAN;
  r.standard_error.com[2] = NAN;
  r.not_identifiable["com.z"] = u.reason;
  const auto ev = report::evaluate_payload_logs(f.model, f.fit.file, r, {&p.log});
  REQUIRE(ev[0].has_with);  // com.z taken as 0 for the "with" model
  std::string why;
  RobotModel loaded = f.model;
  CHECK(report::payload_model(f.model, r, loaded, why));
  CHECK(why.find("taken as 0") != std::string::npos);
  auto in = payload_report_inputs(f, p, r, {&p.log});
  in.note = why;
  const std::string html = report::format_payload_report(in, ev);
  CHECK(html.find("Not observed: m c_z") != std::string::npos);
  CHECK(html.find(report::xml_escape(u.reason)) != std::string::npos);
  CHECK(html.find("no: " + report::xml_escape(u.reason)) !=
        std::string::npos);  // in the estimate table
  CHECK(html.find("<td>unknown</td>") != std::string::npos);
  CHECK(html.find("<td>0.5000</td>") != std::string::npos);
  CHECK(html.find("<td>-0.2500</td>") != std::string::npos);
  CHECK(html.find("not fully identifiable") != std::string::npos);
  CHECK(html.find("1 m c_z") != std::string::npos);
  const YAML::Node y =
      YAML::Load(report::format_payload_metrics_yaml(f.model, f.fit.file, "", r, ev));
  CHECK_FALSE(y["payload"]["identifiable"].as<bool>());
  CHECK(y["payload"]["com"][2].as<std::string>() == ".nan");

  // No mass: nothing to add to the model, said so; the report still renders.
  r.value.mass = NAN;
  CHECK_FALSE(report::payload_model(f.model, r, loaded, why));
  CHECK(why.find("mass is not identifiable") != std::string::npos);
  const auto ev2 = report::evaluate_payload_logs(f.model, f.fit.file, r, {&p.log});
  CHECK_FALSE(ev2[0].has_with);
  in = payload_report_inputs(f, p, r, {&p.log});
  const std::string html2 = report::format_payload_report(in, ev2);
  CHECK(count(html2, "<svg") == static_cast<std::size_t>(f.model.dof()));
}

TEST_CASE("payload report of a 600k-sample 6-DoF log stays under 3 MB", "[report][payload][size]") {
  const auto& f = ur10e_fixture();
  const auto& p = payload_fixture();
  const Log big = tile_to(p.log, 600000);
  REQUIRE(big.n_samples() >= 600000);
  const auto ev = report::evaluate_payload_logs(f.model, f.fit.file, p.dynamic, {&big});
  const std::string html =
      report::format_payload_report(payload_report_inputs(f, p, p.dynamic, {&big}), ev);
  WARN("payload report for " << big.n_samples() << " samples: " << html.size() << " bytes");
  CHECK(html.size() < 3u * 1024u * 1024u);
}
