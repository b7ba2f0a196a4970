// fit_friction on the shipped simulated datasets (datasets/*_friction.csv, made by `ident
// simulate`: MuJoCo physics, stiction as a real stick state, 2^20-count encoder, velocity from a
// 200 Hz low-pass, current noise, 5 % controller model error, logged at 100-200 Hz) against their
// .truth.yaml. An independent generator: nothing here shares code with the fit.

#include <catch2/catch.hpp>
#include <yaml-cpp/yaml.h>

#include <cstdio>

#include "../support/paths.hpp"
#include "ident/fit/friction_fit.hpp"
#include "ident/io/log_reader.hpp"

using namespace ident;

TEST_CASE("shipped friction datasets: tau_c, b3 and tau_s against the simulator's truth",
          "[fit][datasets]") {
  for (const std::string robot : {"planar2", "ur10e", "panda"}) {
    const std::string csv = test::source_path("datasets/" + robot + "_friction.csv");
    const std::string truth_path = test::source_path("datasets/" + robot + "_friction.truth.yaml");
    const RobotModel model = RobotModel::load(test::source_path("models/" + robot + "/robot.yaml"));
    LogOptions lo;
    lo.n_joints = model.dof();
    lo.current_gain = model.current_gains();
    const Log log = read_log(csv, lo);
    const YAML::Node truth = YAML::LoadFile(truth_path)["friction"]["joints"];
    REQUIRE(truth.size() == static_cast<std::size_t>(model.dof()));
    FrictionFitOptions o;
    o.model = FrictionModelType::kOdd;
    const FrictionFitResult res = fit_friction(model, {log}, o);
    std::string line = "[numbers] dataset " + robot + ":";
    for (int j = 0; j < model.dof(); ++j) {
      const YAML::Node t = truth[static_cast<std::size_t>(j)];
      const JointFriction& jf = res.file.joints[static_cast<std::size_t>(j)];
      const double tc = t["coulomb"].as<double>(), ts = t["static"].as<double>(),
                   b3 = t["viscous"][2].as<double>();
      const double ec = jf.params.positive.coulomb / tc - 1.0,
                   es = jf.params.positive.static_friction / ts - 1.0,
                   eb = jf.params.positive.viscous[2] / b3 - 1.0;
      char buf[128];
      std::snprintf(buf, sizeof buf, " j%d tau_c %+.1f%% tau_s %+.0f%% b3 %+.0f%%", j + 1, 100 * ec,
                    100 * es, 100 * eb);
      line += buf;
      INFO(robot << " joint " << j + 1);
      CHECK(jf.fit.identifiable);
      CHECK(std::abs(ec) < 0.02);  // measured: within 1 %
      CHECK(std::abs(eb) < 0.3);   // measured: within 19 %
      // Static friction from 100-200 Hz samples: per-event peaks scatter widely (the logged drive
      // torque moves by ~1 N·m between samples at breakaway, and the window's maximum is biased up
      // by that), and the breakaway can fall between samples (biased down): measured -22..+21 %.
      CHECK(std::abs(es) < 0.3);
      CHECK(jf.fit.breakaway_events >= 10);
    }
    std::printf("%s\n", line.c_str());
  }
}
