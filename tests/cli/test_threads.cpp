// --threads N does not change a result: friction, validate, detect and payload run with
// --threads 1, 3 and the default (every core) on the shipped datasets and write byte-identical
// files (ident/core/parallel.hpp; docs/performance.md "Parallel evaluation").

#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "run.hpp"

using namespace ident::test;
namespace fs = std::filesystem;

namespace {

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

/// Runs `args` (with OUT for the output folder) once per thread setting; every file named in
/// `outputs` must have the same bytes in each run. The last run's files stay.
void same_for_every_thread_count(const fs::path& root, const std::string& name,
                                 const std::string& args, const std::vector<std::string>& outputs) {
  std::vector<std::string> first;
  for (const std::string threads : {"--threads 1", "", "--threads 3"}) {
    // The same folder each time (files record their own paths), emptied in between.
    const fs::path out = root / name;
    fs::remove_all(out);
    fs::create_directories(out);
    std::string cmd = args;
    for (std::size_t at = cmd.find("OUT"); at != std::string::npos; at = cmd.find("OUT"))
      cmd.replace(at, 3, out.string());
    const RunResult r = run_ident(cmd + " " + threads);
    INFO("ident " << cmd << " " << threads << "\nstderr: " << r.err);
    REQUIRE(r.code == 0);
    std::vector<std::string> files;
    for (const std::string& o : outputs) files.push_back(read_all((out / o).string()));
    if (first.empty()) {
      first = files;
      for (const std::string& f : files) CHECK(!f.empty());
    } else {
      for (std::size_t i = 0; i < files.size(); ++i) {
        INFO(outputs[i]);
        CHECK(files[i] == first[i]);
      }
    }
  }
}

}  // namespace

TEST_CASE("friction, validate, detect, payload: the same files for --threads 1, 3 and the default",
          "[cli][threads]") {
  const fs::path root = scratch_dir("cli_threads");
  const std::string robot = q(source_path("models/ur10e/robot.yaml"));
  const std::string friction_log = q(source_path("datasets/ur10e_friction.csv"));
  same_for_every_thread_count(root, "friction",
                              "friction --robot " + robot + " --log " + friction_log +
                                  " --out OUT/friction.yaml --metrics OUT/metrics.yaml",
                              {"friction.yaml", "metrics.yaml"});
  const std::string fr = q(root / "friction" / "friction.yaml");
  same_for_every_thread_count(root, "validate",
                              "validate --robot " + robot + " --friction " + fr + " --log " +
                                  q(source_path("datasets/ur10e_payload.csv")) +
                                  " --metrics OUT/metrics.yaml",
                              {"metrics.yaml"});
  same_for_every_thread_count(root, "detect",
                              "detect --robot " + robot + " --friction " + fr + " --log " +
                                  q(source_path("datasets/ur10e_collision.csv")) +
                                  " --threshold auto --calibration-log " + friction_log +
                                  " --out OUT/events.csv",
                              {"events.csv"});
  same_for_every_thread_count(root, "payload",
                              "payload --robot " + robot + " --friction " + fr + " --log " +
                                  q(source_path("datasets/ur10e_payload.csv")) +
                                  " --out OUT/payload.yaml",
                              {"payload.yaml"});
  fs::remove_all(root);
}
