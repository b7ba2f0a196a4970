// `ident friction --terms` end to end on the shipped planar2 dataset: the terms table and the
// model-selection table on stdout, term_selection in --metrics; a temperature term on a log
// without temp<j> columns: one-line error naming the log, exit 1, nothing written.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

#include "../support/paths.hpp"

namespace {

std::string slurp(const std::string& path) {
  std::stringstream ss;
  ss << std::ifstream(path).rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("ident friction --terms: tables on stdout, term_selection in metrics, input errors",
          "[cli][terms]") {
  const auto dir = ident::test::scratch_dir("friction_terms_cli");
  const std::string exe = IDENT_EXE;
  const std::string robot = ident::test::source_path("models/planar2/robot.yaml");
  const std::string log = ident::test::source_path("datasets/planar2_friction.csv");
  const std::string out = (dir / "f.yaml").string(), metrics = (dir / "m.yaml").string();
  const std::string so = (dir / "out.txt").string(), err = (dir / "err.txt").string();
  std::string cmd = exe + " friction --robot " + robot + " --log " + log + " --validate " + log +
                    " --out " + out + " --metrics " + metrics + " --terms stribeck,load > " + so +
                    " 2> " + err;
  int rc = std::system(cmd.c_str());
  REQUIRE(WIFEXITED(rc));
  REQUIRE(WEXITSTATUS(rc) == 0);
  const std::string text = slurp(so);
  CHECK(text.find("friction model 'odd' + stribeck, load") != std::string::npos);
  CHECK(text.find("terms (stribeck, load):") != std::string::npos);
  CHECK(text.find("held-out moving rms per term") != std::string::npos);
  CHECK(text.find("+stribeck") != std::string::npos);
  const std::string m = slurp(metrics);
  CHECK(m.find("term_selection:\n") != std::string::npos);
  CHECK(m.find("models: [\"base\", \"+stribeck\", \"+load\", \"all\"]") != std::string::npos);

  std::filesystem::remove(out);
  cmd = exe + " friction --robot " + robot + " --log " + log + " --out " + out +
        " --terms temperature 2> " + err;
  rc = std::system(cmd.c_str());
  REQUIRE(WIFEXITED(rc));
  CHECK(WEXITSTATUS(rc) == 1);
  const std::string msg = slurp(err);
  CHECK(msg.find("planar2_friction.csv") != std::string::npos);
  CHECK(msg.find("temp1..temp2") != std::string::npos);
  CHECK(std::count(msg.begin(), msg.end(), '\n') == 1);
  CHECK_FALSE(std::filesystem::exists(out));

  cmd = exe + " friction --robot " + robot + " --log " + log + " --out " + out +
        " --terms stribeck,heat 2> " + err;
  rc = std::system(cmd.c_str());
  REQUIRE(WIFEXITED(rc));
  CHECK(WEXITSTATUS(rc) == 1);
  CHECK(slurp(err).find("unknown term 'heat'") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(out));
}
