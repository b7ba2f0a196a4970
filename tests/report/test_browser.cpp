// Opens generated reports in headless Chromium: they must render (non-blank screenshot), have the
// expected number of <svg> elements in the DOM and log no console errors.

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common.hpp"
#include "ident/core/atomic_file.hpp"

using namespace ident;
using namespace ident::test;

namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs chromium with `mode` ("--dump-dom" or "--screenshot=...") on `html`; stdout -> out, stderr
// -> err.
int chromium(const std::filesystem::path& dir, const std::string& mode,
             const std::filesystem::path& html, const std::string& tag) {
  const auto profile = dir / ("profile-" + tag);
  std::filesystem::remove_all(profile);
  const std::string cmd =
      "/usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-background-networking "
      "--disable-component-update "
      "--disable-sync --no-first-run --enable-logging=stderr --v=0 --user-data-dir='" +
      profile.string() + "' --window-size=1200,2000 " + mode + " 'file://" + html.string() +
      "' >'" + (dir / (tag + ".out")).string() + "' 2>'" + (dir / (tag + ".err")).string() + "'";
  return std::system(cmd.c_str());
}

void check_in_browser(const std::filesystem::path& dir, const std::filesystem::path& html,
                      std::size_t svgs, const std::string& tag) {
  REQUIRE(chromium(dir, "--dump-dom", html, tag + "-dom") == 0);
  const std::string dom = slurp(dir / (tag + "-dom.out"));
  CHECK(count(dom, "<svg") == svgs);
  const std::string err = slurp(dir / (tag + "-dom.err"));
  CHECK(err.find("Uncaught") == std::string::npos);
  CHECK(err.find("ERROR:CONSOLE") == std::string::npos);
  const auto png = dir / (tag + ".png");
  std::filesystem::remove(png);
  REQUIRE(chromium(dir, "--screenshot='" + png.string() + "'", html, tag + "-shot") == 0);
  REQUIRE(std::filesystem::exists(png));
  // A blank 1200x2000 page compresses to a few kB; one with plots and tables to far more.
  CHECK(std::filesystem::file_size(png) > 60000);
  const std::string shot_err = slurp(dir / (tag + "-shot.err"));
  CHECK(shot_err.find("ERROR:CONSOLE") == std::string::npos);
}

}  // namespace

TEST_CASE("friction and detection reports render in headless Chromium", "[report][browser]") {
  const auto& f = ur10e_fixture();
  const auto dir = scratch_dir("report-browser");
  const auto ev = report::evaluate_logs(f.model, f.fit.file, {&f.log}, {});
  const auto html = dir / "friction.html";
  report::write_friction_report(html.string(), report_inputs(f, {&f.log}, {}), ev);
  const int n = f.model.dof();
  check_in_browser(dir, html, static_cast<std::size_t>(2 * n), "friction");

  runtime::DetectorConfig cfg = runtime::detector_config(f.fit.file);
  const Eigen::VectorXd th = Eigen::VectorXd::Constant(n, 5.0);
  cfg.thresholds = {th, th, Eigen::VectorXd::Zero(n)};
  runtime::Detector det(f.model, runtime::friction_set(f.fit.file), cfg);
  const runtime::ReplayResult rr = runtime::replay(det, f.log, 0.2);
  report::DetectionReportInputs di;
  for (const auto& j : f.fit.file.joints) di.joint_names.push_back(j.name);
  di.log = &f.log;
  di.result = &rr;
  const auto dhtml = dir / "detect.html";
  report::write_detection_report(dhtml.string(), di);
  check_in_browser(dir, dhtml, static_cast<std::size_t>(n), "detect");
}

TEST_CASE("payload report renders in headless Chromium", "[report][browser][payload]") {
  const auto& f = ur10e_fixture();
  const auto& p = payload_fixture();
  const auto dir = scratch_dir("report-browser-payload");
  const auto ev = report::evaluate_payload_logs(f.model, f.fit.file, p.dynamic, {&p.log});
  const auto html = dir / "payload.html";
  write_file_atomically(html.string(), report::format_payload_report(
                                           payload_report_inputs(f, p, p.dynamic, {&p.log}), ev));
  check_in_browser(dir, html, static_cast<std::size_t>(f.model.dof()), "payload");
}
