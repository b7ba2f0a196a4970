#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "common.hpp"
#include "ident/core/error.hpp"
#include "ident/report/svg.hpp"
#include "ident/runtime/detector_config.hpp"

using namespace ident;
using namespace ident::test;

namespace {

// The log repeated `reps` times back to back (time continued), as one long log.
Log tile(const Log& in, int reps) {
  Log out;
  out.path = "tiled.csv";
  out.n_joints = in.n_joints;
  const auto N = static_cast<Eigen::Index>(in.n_samples());
  const double period = in.t.back() - in.t.front() + in.dt_median;
  out.q.resize(in.n_joints, N * reps);
  out.dq.resize(in.n_joints, N * reps);
  out.tau.resize(in.n_joints, N * reps);
  out.has_dq_des = in.has_dq_des;
  if (in.has_dq_des) out.dq_des.resize(in.n_joints, N * reps);
  for (int r = 0; r < reps; ++r) {
    for (double t : in.t) out.t.push_back(t + r * period);
    out.q.middleCols(r * N, N) = in.q;
    out.dq.middleCols(r * N, N) = in.dq;
    out.tau.middleCols(r * N, N) = in.tau;
    if (in.has_dq_des) out.dq_des.middleCols(r * N, N) = in.dq_des;
  }
  update_time_steps(out);
  return out;
}

}  // namespace

TEST_CASE("friction report: one svg per plot, deterministic, self-contained", "[report]") {
  const auto& f = ur10e_fixture();
  const int n = f.model.dof();
  const auto ev = report::evaluate_logs(f.model, f.fit.file, {&f.log}, {&f.log});
  REQUIRE(ev.size() == 2);
  CHECK(ev[0].fitted);
  CHECK_FALSE(ev[1].fitted);
  const auto in = report_inputs(f, {&f.log}, {&f.log});
  const std::string html = report::format_friction_report(in, ev);
  // Per joint: 1 friction-velocity plot + 1 time plot per log.
  CHECK(count(html, "<svg") == static_cast<std::size_t>(n * (1 + 2)));
  CHECK(count(html, "</svg>") == static_cast<std::size_t>(n * (1 + 2)));
  CHECK(html.rfind("<!DOCTYPE html>", 0) == 0);
  CHECK(html.find("<script") == std::string::npos);
  CHECK(html.find("http://") == html.find("http://www.w3.org/2000/svg"));  // only the namespace
  CHECK(html.find("https://") == std::string::npos);
  CHECK(html.find("Provenance") != std::string::npos);
  CHECK(html.find(in.provenance.inputs[0].file.fnv1a64) != std::string::npos);
  CHECK(html.find("slip") != std::string::npos);
  CHECK(html.find("breakaway") != std::string::npos);
  CHECK(html == report::format_friction_report(in, ev));
  // Not-identifiable reasons reach the table.
  for (const auto& jf : f.fit.file.joints) {
    for (const auto& [name, reason] : jf.not_identifiable)
      CHECK(html.find(report::xml_escape(reason)) != std::string::npos);
  }
  auto bad = in;
  bad.fit_logs.clear();
  CHECK_THROWS_AS(report::format_friction_report(bad, ev), std::invalid_argument);
}

TEST_CASE("metrics.yaml carries evaluate_friction's numbers exactly", "[report][metrics]") {
  const auto& f = ur10e_fixture();
  const auto ev = report::evaluate_logs(f.model, f.fit.file, {}, {&f.log});
  const std::string text = report::format_metrics_yaml(f.fit.file, "f.yaml", ev);
  const YAML::Node y = YAML::Load(text);
  CHECK(y["format"].as<std::string>() == "ident-metrics/1");
  REQUIRE(y["logs"].size() == 1);
  const YAML::Node joints = y["logs"][0]["joints"];
  REQUIRE(joints.size() == static_cast<std::size_t>(f.model.dof()));
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const auto& m = ev[0].evaluation.joints[j];
    CHECK(joints[j]["name"].as<std::string>() == f.fit.file.joints[j].name);
    CHECK(joints[j]["rms"].as<double>() == m.all.rms);
    CHECK(joints[j]["nrmse"].as<double>() == m.all.nrmse);
    CHECK(joints[j]["r2"].as<double>() == m.all.r2);
    CHECK(joints[j]["max_error"].as<double>() == m.all.max_error);
    CHECK(joints[j]["moving"]["rms"].as<double>() == m.moving.rms);
    CHECK(joints[j]["samples"].as<std::size_t>() == m.all.samples);
  }
  const std::string summary = report::format_metrics_summary(f.fit.file, ev);
  CHECK(summary.find(f.fit.file.joints[0].name) != std::string::npos);
}

TEST_CASE("reports are written atomically and never over an input", "[report]") {
  const auto& f = ur10e_fixture();
  const auto dir = scratch_dir("report-write");
  const std::string input = (dir / "input.csv").string();
  { std::ofstream(input) << "t\n"; }
  const auto ev = report::evaluate_logs(f.model, f.fit.file, {}, {&f.log});
  const auto in = report_inputs(f, {}, {&f.log});
  CHECK_THROWS_AS(report::write_friction_report(input, in, ev, {input}), InputError);
  CHECK(std::filesystem::file_size(input) == 2);
  const std::string out = (dir / "r.html").string();
  report::write_friction_report(out, in, ev, {input});
  CHECK(std::filesystem::file_size(out) > 1000);
  const auto c = report::checksum_file(input);
  CHECK(c.bytes == 2);
  CHECK(c.fnv1a64 == fmt::format("{:016x}", report::fnv1a64("t\n")));
  CHECK_THROWS_AS(report::checksum_file((dir / "missing").string()), InputError);
}

TEST_CASE("report of a 600k-sample 6-DoF log stays under 3 MB", "[report][size]") {
  const auto& f = ur10e_fixture();
  const int reps = static_cast<int>(600000 / f.log.n_samples()) + 1;
  const Log big = tile(f.log, reps);
  REQUIRE(big.n_samples() >= 600000);
  const auto ev = report::evaluate_logs(f.model, f.fit.file, {}, {&big});
  const std::string html = report::format_friction_report(report_inputs(f, {}, {&big}), ev);
  WARN("friction report for " << big.n_samples() << " samples: " << html.size() << " bytes");
  CHECK(html.size() < 3u * 1024u * 1024u);

  runtime::DetectorConfig cfg = runtime::detector_config(f.fit.file);
  const int n = f.model.dof();
  const Eigen::VectorXd th = Eigen::VectorXd::Constant(n, 5.0);
  cfg.thresholds = {th, th, Eigen::VectorXd::Zero(n)};
  runtime::Detector det(f.model, runtime::friction_set(f.fit.file), cfg);
  const runtime::ReplayResult rr = runtime::replay(det, big, 0.2);
  report::DetectionReportInputs di;
  for (const auto& j : f.fit.file.joints) di.joint_names.push_back(j.name);
  di.log = &big;
  di.result = &rr;
  const std::string det_html = report::format_detection_report(di);
  WARN("detection report: " << det_html.size() << " bytes, " << rr.events.size() << " events");
  CHECK(det_html.size() < 3u * 1024u * 1024u);
  CHECK(count(det_html, "<svg") == static_cast<std::size_t>(n));
}

TEST_CASE("trust in the report, metrics.yaml and stdout: flags shown, R² hidden without motion",
          "[report][trust]") {
  const auto& f = ur10e_fixture();
  auto ev = report::evaluate_logs(f.model, f.fit.file, {&f.log}, {});
  for (const auto& t : ev[0].trust) CHECK(t.trusted());  // the fit's own, moving log
  // Joint 1 flagged as a log without motion, and its parameters as from too few events.
  ev[0].trust[0].flags.push_back({TrustCheck::kNoMotion, "r2", "R² not meaningful: test"});
  std::vector<JointTrust> trust(static_cast<std::size_t>(f.model.dof()));
  trust[0].flags.push_back({TrustCheck::kFewBreakawayEvents, "static", "2 events <test>"});
  auto in = report_inputs(f, {&f.log}, {});
  in.trust = trust;
  const std::string html = report::format_friction_report(in, ev);
  CHECK(count(html, "trust: flagged") == 1);
  CHECK(count(html, "trust: no flags") == static_cast<std::size_t>(f.model.dof() - 1));
  CHECK(html.find("2 events &lt;test&gt;") != std::string::npos);
  CHECK(html.find("R² not meaningful: test") != std::string::npos);
  CHECK(html.find("<td class=\"bad\">1 flag</td>") != std::string::npos);

  const YAML::Node y = YAML::Load(report::format_metrics_yaml(f.fit.file, "f.yaml", ev, trust));
  CHECK_FALSE(y["trust"][0]["trusted"].as<bool>());
  CHECK(y["trust"][0]["flags"][0]["check"].as<std::string>() == "few_breakaway_events");
  CHECK(y["trust"][1]["trusted"].as<bool>());
  CHECK(y["logs"][0]["joints"][0]["flags"][0]["check"].as<std::string>() == "no_motion");
  CHECK(y["logs"][0]["joints"][1]["flags"].size() == 0);

  const std::string summary = report::format_metrics_summary(f.fit.file, ev);
  CHECK(summary.find("  j1 " + f.fit.file.joints[0].name + ": R² not meaningful: test") !=
        std::string::npos);
  const std::string verdict = report::format_trust_summary(f.fit.file, trust, "the fit's data");
  CHECK(verdict.rfind("trust: 1 of 6 joints flagged", 0) == 0);
  CHECK(report::format_trust_summary(f.fit.file, {}, "x").rfind("trust: no flags", 0) == 0);
}
