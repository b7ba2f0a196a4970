// The shipped datasets: readable by the log reader, consistent with their truth, and exactly
// reproducible from the command in datasets/regenerate.

#include <catch2/catch.hpp>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "../cli/run.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/model/robot_model.hpp"

using namespace ident;

namespace {

std::vector<std::string> lines_without(const std::string& path, const std::regex& skip) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) {
    if (!std::regex_search(line, skip)) out.push_back(line);
  }
  return out;
}

}  // namespace

TEST_CASE("every shipped dataset reads back and matches its truth", "[datasets]") {
  struct Entry {
    const char* name;
    const char* robot;
  };
  for (const Entry e : {Entry{"ur10e_friction", "ur10e"}, Entry{"ur10e_payload", "ur10e"},
                        Entry{"ur10e_collision", "ur10e"}, Entry{"panda_friction", "panda"},
                        Entry{"planar2_friction", "planar2"}}) {
    INFO(e.name);
    const std::string csv = test::source_path(std::string("datasets/") + e.name + ".csv");
    const RobotModel model =
        RobotModel::load(test::source_path(std::string("models/") + e.robot + "/robot.yaml"));
    LogOptions o;
    o.n_joints = model.dof();
    o.current_gain = model.current_gains();
    const Log log = read_log(csv, o);
    CHECK(log.n_samples() > 3000);
    CHECK(log.has_dq_des);
    CHECK(std::filesystem::file_size(csv) <= 2u * 1024u * 1024u);
    const YAML::Node truth =
        YAML::LoadFile(test::source_path(std::string("datasets/") + e.name + ".truth.yaml"));
    CHECK(truth["format"].as<std::string>() == "ident-truth/1");
    CHECK(truth["friction"]["joints"].size() == static_cast<std::size_t>(model.dof()));
    CHECK(truth["simulation"]["samples"].as<std::size_t>() == log.n_samples());
    // Contact labels in the log agree with the truth's list of contacts.
    std::size_t labelled = 0;
    for (double c : log.contact) labelled += c > 0.5 ? 1 : 0;
    CHECK((labelled > 0) == (truth["contacts"].size() > 0));
  }
}

TEST_CASE("datasets/regenerate reproduces the shipped planar2 dataset exactly",
          "[datasets][regen]") {
  // The planar2 line of datasets/regenerate, run into a scratch folder.
  std::ifstream script(test::source_path("datasets/regenerate"));
  std::stringstream ss;
  ss << script.rdbuf();
  const std::string text = ss.str();
  const std::smatch m = [&] {
    std::smatch r;
    REQUIRE(std::regex_search(
        text, r,
        std::regex(
            R"("\$ident" (simulate --robot models/planar2/robot.yaml[^\n]*\\\n\s*--out datasets/planar2_friction.csv))")));
    return r;
  }();
  std::string args = std::regex_replace(m[1].str(), std::regex(R"(\\\n\s*)"), "");
  const auto dir = test::scratch_dir("regen");
  args = std::regex_replace(args, std::regex("--out datasets/planar2_friction.csv"),
                            "--out " + (dir / "p.csv").string());
  args = std::regex_replace(args, std::regex("models/"), test::source_path("models/"));
  const auto r = test::run_ident(args);
  REQUIRE(r.code == 0);
  const std::regex comment("^#");
  CHECK(lines_without((dir / "p.csv").string(), comment) ==
        lines_without(test::source_path("datasets/planar2_friction.csv"), comment));
  const std::regex paths("^(robot|command):");
  CHECK(lines_without((dir / "p.truth.yaml").string(), paths) ==
        lines_without(test::source_path("datasets/planar2_friction.truth.yaml"), paths));
}
