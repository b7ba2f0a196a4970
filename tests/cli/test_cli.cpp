// `ident` end to end: exit codes (0 ok, 1 bad input, 2 usage), one-line errors, machine-readable
// inspect output checked against an independent closed form.

#include <catch2/catch.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>

#include "run.hpp"

using namespace ident::test;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

TEST_CASE("ident --help and subcommand help exit 0 and describe the options", "[cli]") {
  const auto top = run_ident("--help");
  CHECK(top.code == 0);
  CHECK_THAT(top.out, Contains("inspect"));
  const auto sub = run_ident("inspect --help");
  CHECK(sub.code == 0);
  CHECK_THAT(sub.out, Contains("--robot"));
  CHECK_THAT(sub.out, Contains("--format"));
}

TEST_CASE("ident inspect --format yaml gives M, g, c, ct matching the planar2 closed form",
          "[cli][inspect]") {
  const double q1 = 0.3, q2 = -1.2, d1 = 0.8, d2 = -1.5;
  const auto r = run_ident("inspect --robot '" + source_path("models/planar2/robot.yaml") +
                           "' --q 0.3,-1.2 --dq 0.8,-1.5 --format yaml");
  REQUIRE(r.code == 0);
  CHECK(r.err.empty());
  const YAML::Node y = YAML::Load(r.out);
  // models/planar2/README.md: M11 = 2.536666... + 1.2 c2, M12 = 0.32 + 0.6 c2, M22 = 0.32,
  // C dq = 0.6 s2 [-(2 d1 d2 + d2^2), d1^2], g = [-24.525 c1 - 5.886 c12, -5.886 c12],
  // C^T dq = [0, -0.6 s2 d1 (d1 + d2)].
  const double c2 = std::cos(q2), s2 = std::sin(q2), c1 = std::cos(q1), c12 = std::cos(q1 + q2);
  const double m11 = 0.05 + 2.0 / 3.0 + 0.32 + 1.5 + 1.2 * c2;
  CHECK(y["M"][0][0].as<double>() == Approx(m11).epsilon(1e-12));
  CHECK(y["M"][0][1].as<double>() == Approx(0.32 + 0.6 * c2).epsilon(1e-12));
  CHECK(y["M"][1][0].as<double>() == Approx(0.32 + 0.6 * c2).epsilon(1e-12));
  CHECK(y["M"][1][1].as<double>() == Approx(0.32).epsilon(1e-12));
  CHECK(y["g"][0].as<double>() == Approx(-24.525 * c1 - 5.886 * c12).epsilon(1e-12));
  CHECK(y["g"][1].as<double>() == Approx(-5.886 * c12).epsilon(1e-12));
  CHECK(y["c"][0].as<double>() == Approx(-0.6 * s2 * (2 * d1 * d2 + d2 * d2)).epsilon(1e-12));
  CHECK(y["c"][1].as<double>() == Approx(0.6 * s2 * d1 * d1).epsilon(1e-12));
  CHECK(std::abs(y["ct"][0].as<double>()) < 1e-12);
  CHECK(y["ct"][1].as<double>() == Approx(-0.6 * s2 * d1 * (d1 + d2)).epsilon(1e-12));
}

TEST_CASE("ident inspect text output on every shipped model", "[cli][inspect]") {
  for (const char* m : {"planar2", "ur10e", "panda"}) {
    INFO(m);
    const auto r = run_ident(std::string("inspect --robot '") +
                             source_path(std::string("models/") + m + "/robot.yaml") + "'");
    CHECK(r.code == 0);
    CHECK_THAT(r.out, Contains("M(q) [kg·m²]"));
    CHECK_THAT(r.out, Contains("g(q)"));
  }
}

TEST_CASE("usage errors exit 2, bad input exits 1, each with a one-line error", "[cli][errors]") {
  const std::string robot = source_path("models/planar2/robot.yaml");
  SECTION("wrong number of joint values") {
    const auto r = run_ident("inspect --robot '" + robot + "' --q 1,2,3");
    CHECK(r.code == 2);
    CHECK(r.err ==
          "error: --q: expected 2 values (one per joint), got 3\n"
          "Run 'ident inspect --help' for usage.\n");
  }
  SECTION("non-numeric joint value") {
    const auto r = run_ident("inspect --robot '" + robot + "' --q 1,abc");
    CHECK(r.code == 2);
    CHECK_THAT(r.err, StartsWith("error: "));
  }
  SECTION("unknown option") {
    const auto r = run_ident("inspect --robot '" + robot + "' --bogus");
    CHECK(r.code == 2);
  }
  SECTION("no subcommand") { CHECK(run_ident("").code == 2); }
  SECTION("bad robot.yaml") {
    const auto dir = scratch_dir("cli_bad_robot");
    const auto path = (dir / "robot.yaml").string();
    std::ofstream(path)
        << "format: ident-robot/1\nurdf: x.urdf\nbase_link: a\ntip_link: b\njoints: []\n";
    const auto r = run_ident("inspect --robot '" + path + "'");
    CHECK(r.code == 1);
    CHECK(r.err ==
          "error: " + path +
              ":5:9: key 'joints': expected a non-empty list, one entry per movable joint\n");
    CHECK(r.out.empty());
  }
}

TEST_CASE("ident simulate writes a log and its truth that read back", "[cli][simulate]") {
  const auto dir = scratch_dir("cli_simulate");
  const auto out = (dir / "s.csv").string();
  const auto r = run_ident("simulate --robot '" + source_path("models/planar2/robot.yaml") +
                           "' --duration 3 --excitation fourier --out '" + out + "'");
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Contains("samples"));
  const YAML::Node truth = YAML::LoadFile((dir / "s.truth.yaml").string());
  CHECK(truth["friction"]["joints"].size() == 2);
  // Output equal to an input is refused and nothing is written over it.
  const auto robot_copy = (dir / "robot.yaml").string();
  std::filesystem::copy_file(source_path("models/planar2/robot.yaml"), robot_copy);
  std::filesystem::copy_file(source_path("models/planar2/planar2.urdf"), dir / "planar2.urdf");
  const auto bad =
      run_ident("simulate --robot '" + robot_copy + "' --duration 1 --out '" + robot_copy + "'");
  CHECK(bad.code == 1);
  CHECK_THAT(bad.err, Contains("output path is also an input"));
  CHECK(read_all(robot_copy) == read_all(source_path("models/planar2/robot.yaml")));
}

TEST_CASE("ident friction on a shipped dataset recovers the truth's Coulomb friction",
          "[cli][friction]") {
  const auto dir = scratch_dir("cli_friction");
  const auto out = (dir / "friction.yaml").string();
  const auto r = run_ident("friction --robot '" + source_path("models/ur10e/robot.yaml") +
                           "' --log '" + source_path("datasets/ur10e_friction.csv") + "' --out '" +
                           out + "' --metrics '" + (dir / "m.yaml").string() + "'");
  REQUIRE(r.code == 0);
  const YAML::Node fit = YAML::LoadFile(out);
  const YAML::Node truth = YAML::LoadFile(source_path("datasets/ur10e_friction.truth.yaml"));
  REQUIRE(fit["joints"].size() == 6);
  for (std::size_t j = 0; j < 6; ++j) {
    INFO("joint " << j + 1);
    const double c_fit = fit["joints"][j]["coulomb"].as<double>(),
                 c_true = truth["friction"]["joints"][j]["coulomb"].as<double>();
    // 100 Hz log, 63 s: the Coulomb level is the best-supported parameter (docs/identification.md).
    CHECK(std::abs(c_fit - c_true) <= 0.05 * c_true);
  }
  CHECK(YAML::LoadFile((dir / "m.yaml").string())["format"].as<std::string>() == "ident-metrics/1");
  // A bad log: one-line error naming the file and the place, exit 1, no output written.
  const auto bad_log = (dir / "bad.csv").string();
  std::ofstream(bad_log) << "t,q1,q2,q3,q4,q5,q6,tau1,tau2,tau3,tau4,tau5,tau6\n0,0,0,0,0,0,0,1,1,"
                            "1,1,1,1\n0.001,0,0,abc,0,0,0,1,1,1,1,1,1\n";
  const auto out2 = (dir / "f2.yaml").string();
  const auto b = run_ident("friction --robot '" + source_path("models/ur10e/robot.yaml") +
                           "' --log '" + bad_log + "' --out '" + out2 + "'");
  CHECK(b.code == 1);
  CHECK_THAT(b.err, StartsWith("error: " + bad_log + ":3:"));
  CHECK(std::count(b.err.begin(), b.err.end(), '\n') == 1);
  CHECK_FALSE(std::filesystem::exists(out2));
}

TEST_CASE("ident friction --score prints ident excite --check's criterion for each fit log",
          "[cli][friction][excite]") {
  const auto dir = scratch_dir("cli_friction_score");
  const std::string robot = source_path("models/ur10e/robot.yaml");
  const std::string log = source_path("datasets/ur10e_friction.csv");
  const auto f = run_ident("friction --robot '" + robot + "' --log '" + log + "' --out '" +
                           (dir / "f.yaml").string() + "' --score");
  REQUIRE(f.code == 0);
  const auto c = run_ident("excite --robot '" + robot + "' --check '" + log + "' --for friction");
  REQUIRE(c.code == 0);
  // "criterion: log det F X (Y per sample), condition C, rank r/p, ..." in excite's output and
  // "check LOG: log det F X (Y per sample), condition C, rank r/p" in friction's.
  const auto field = [](const std::string& text, const std::string& after) {
    const std::size_t at = text.find(after);
    REQUIRE(at != std::string::npos);
    return text.substr(at + after.size(), text.find(',', at) - at - after.size());
  };
  const std::string line = "check " + log + ": ";
  REQUIRE(f.out.find(line) != std::string::npos);
  const std::string scored = f.out.substr(f.out.find(line));
  // The same numbers: log det F to 1 decimal in friction's line and 3 in excite's, so within
  // half a unit of the first decimal; the condition number to 4 significant digits in both.
  const double a = std::stod(field(scored, "log det F ")),
               b = std::stod(field(c.out, "log det F "));
  CAPTURE(a, b);
  CHECK(std::abs(a - b) <= 0.0501);
  CHECK(field(scored, "condition ") == field(c.out, "condition "));
  // Without --score no such line.
  const auto plain = run_ident("friction --robot '" + robot + "' --log '" + log + "' --out '" +
                               (dir / "g.yaml").string() + "'");
  REQUIRE(plain.code == 0);
  CHECK(plain.out.find(line) == std::string::npos);
}

TEST_CASE("junk rows and a killed recorder's last line: --drop-invalid-rows, notes after the table",
          "[cli][friction][io]") {
  for (const char* cmd : {"friction", "payload", "validate", "detect"}) {
    INFO(cmd);
    CHECK_THAT(run_ident(std::string(cmd) + " --help").out, Contains("--drop-invalid-rows"));
  }
  // The shipped planar2 log with three junk rows before its first sample (two implausible, one
  // a 1.5 rad jump in 5 ms) and its last line cut in half, without a line end.
  const auto dir = scratch_dir("cli_junk");
  std::string text = read_all(source_path("datasets/planar2_friction.csv"));
  std::size_t header_end = 0, header_line = 0;
  for (std::size_t p = 0; p < text.size(); p = header_end) {
    header_end = text.find('\n', p) + 1;
    ++header_line;
    if (text[p] != '#') break;
  }
  text.insert(header_end,
              "-0.015,253,253,0,0,0,0,0,0,0,0,0\n"
              "-0.010,0,0,0,0,1e180,0,0,0,0,0,0\n"
              "-0.005,1.5,0,0,0,0,0,0,0,0,0,0\n");
  text.pop_back();                                                  // the last line end
  text.resize(text.size() - (text.size() - text.rfind('\n')) / 2);  // half the last line
  const auto log = (dir / "junk.csv").string();
  std::ofstream(log, std::ios::binary) << text;
  const std::size_t last_line =
      static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1;
  const std::string robot = source_path("models/planar2/robot.yaml");
  const auto out = (dir / "friction.yaml").string();

  const auto refused =
      run_ident("friction --robot '" + robot + "' --log '" + log + "' --out '" + out + "'");
  CHECK(refused.code == 1);
  CHECK(refused.err ==
        "error: " + log + ":" + std::to_string(header_line + 1) +
            ":8: q1 (field 2) = 253 is not plausible (|q| > 100 rad): the row looks like junk; "
            "drop_invalid_rows (--drop-invalid-rows) drops such rows\n");
  CHECK_FALSE(std::filesystem::exists(out));

  const auto r = run_ident("friction --robot '" + robot + "' --log '" + log + "' --out '" + out +
                           "' --drop-invalid-rows");
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, StartsWith("friction model"));
  const std::size_t a = header_line + 1;
  const std::string rows = std::to_string(last_line - header_line);  // the cut one included
  CHECK_THAT(
      r.err,
      StartsWith("note: " + log + ": dropped 3 of " + rows + " rows: implausible value at lines " +
                 std::to_string(a) + "-" + std::to_string(a + 1) + " (first: q1 = 253 at line " +
                 std::to_string(a) + "); position jump at line " + std::to_string(a + 2) +
                 " (first: q1 = 1.5 at line " + std::to_string(a + 2) + ")\n" + "note: " + log +
                 ": dropped its incomplete last line " + std::to_string(last_line) +
                 " (cut short, no line end)\n"));
  const YAML::Node fit = YAML::LoadFile(out);
  const YAML::Node truth = YAML::LoadFile(source_path("datasets/planar2_friction.truth.yaml"));
  REQUIRE(fit["joints"].size() == 2);
  for (std::size_t j = 0; j < 2; ++j) {
    INFO("joint " << j + 1);
    const double c_fit = fit["joints"][j]["coulomb"].as<double>(),
                 c_true = truth["friction"]["joints"][j]["coulomb"].as<double>();
    CHECK(std::abs(c_fit - c_true) <= 0.05 * c_true);
  }
}

TEST_CASE("ident detect finds the shipped collision dataset's contacts and only them",
          "[cli][detect]") {
  const auto dir = scratch_dir("cli_detect");
  const auto fr = (dir / "friction.yaml").string();
  REQUIRE(run_ident("friction --robot '" + source_path("models/ur10e/robot.yaml") + "' --log '" +
                    source_path("datasets/ur10e_friction.csv") + "' --out '" + fr + "'")
              .code == 0);
  const auto events = (dir / "events.csv").string();
  const auto r = run_ident(
      "detect --robot '" + source_path("models/ur10e/robot.yaml") + "' --friction '" + fr +
      "' --log '" + source_path("datasets/ur10e_collision.csv") +
      "' --threshold auto --calibration-log '" + source_path("datasets/ur10e_friction.csv") +
      "' --write-detector '" + (dir / "detector.yaml").string() + "' --out '" + events + "'");
  REQUIRE(r.code == 0);
  const YAML::Node truth = YAML::LoadFile(source_path("datasets/ur10e_collision.truth.yaml"));
  std::ifstream in(events);
  std::string line;
  std::getline(in, line);
  CHECK(line == "t_detect,joint,residual,threshold");
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    const double t = std::stod(line.substr(0, line.find(',')));
    bool inside = false;
    for (const auto& c : truth["contacts"])
      inside = inside || (t >= c["onset"].as<double>() && t <= c["end"].as<double>() + 0.1);
    CHECK(inside);
  }
  CHECK(rows == truth["contacts"].size());
  // The thresholds written can be read back and give the same events.
  const auto events2 = (dir / "events2.csv").string();
  REQUIRE(run_ident("detect --robot '" + source_path("models/ur10e/robot.yaml") + "' --friction '" +
                    fr + "' --log '" + source_path("datasets/ur10e_collision.csv") +
                    "' --detector '" + (dir / "detector.yaml").string() + "' --out '" + events2 +
                    "'")
              .code == 0);
  CHECK(read_all(events2) == read_all(events));
}

TEST_CASE("ident detect: per-joint --threshold, --moving-bound, --metrics and false alarms",
          "[cli][detect]") {
  const auto dir = scratch_dir("cli_detect_thresholds");
  const std::string robot = source_path("models/ur10e/robot.yaml");
  const auto fr = (dir / "friction.yaml").string();
  REQUIRE(run_ident("friction --robot '" + robot + "' --log '" +
                    source_path("datasets/ur10e_friction.csv") + "' --out '" + fr + "'")
              .code == 0);
  const std::string base = "detect --robot '" + robot + "' --friction '" + fr + "' --log '" +
                           source_path("datasets/ur10e_collision.csv") + "' --out '" +
                           (dir / "events.csv").string() + "' ";
  const auto cfg = (dir / "detector.yaml").string();
  {
    // No threshold option: friction.yaml's envelopes, said on stdout; the same file without
    // them: 10 % of torque_limit, said in a note.
    const auto r = run_ident(base + "--write-config '" + cfg + "'");
    REQUIRE(r.code == 0);
    CHECK_THAT(r.out, Contains("thresholds: from " + fr + "'s residual envelopes, margin 1.5"));
    CHECK(r.err.find("no residual envelopes") == std::string::npos);
    std::istringstream in(read_all(fr));
    std::string text, line;
    bool skip = false;
    while (std::getline(in, line)) {
      if (line == "    envelope:")
        skip = true;
      else if (line.compare(0, 6, "      ") != 0)
        skip = false;
      if (!skip) text += line + "\n";
    }
    const auto bare = (dir / "bare.yaml").string();
    std::ofstream(bare) << text;
    const auto b = run_ident("detect --robot '" + robot + "' --friction '" + bare + "' --log '" +
                             source_path("datasets/ur10e_collision.csv") + "' --out '" +
                             (dir / "events.csv").string() + "'");
    REQUIRE(b.code == 0);
    CHECK_THAT(b.out, Contains("thresholds: 10 % of each joint's torque_limit\n"));
    CHECK_THAT(b.err, Contains("has no residual envelopes"));
  }
  {
    const auto r = run_ident(base + "--threshold 8,8,4,2,2,2 --write-config '" + cfg + "'");
    REQUIRE(r.code == 0);
    CHECK_THAT(r.out, Contains("thresholds: --threshold 8,8,4,2,2,2 N·m\n"));
    const YAML::Node d = YAML::LoadFile(cfg);
    const std::vector<double> want = {8, 8, 4, 2, 2, 2};
    CHECK(d["thresholds"]["rest"].as<std::vector<double>>() == want);
    CHECK(d["thresholds"]["moving"].as<std::vector<double>>() == want);
    // Every event's threshold is its joint's.
    std::ifstream in(dir / "events.csv");
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      const auto a = line.find(','), b = line.find(',', a + 1), c = line.rfind(',');
      const int joint = std::stoi(line.substr(a + 1, b - a - 1));
      CHECK(std::stod(line.substr(c + 1)) == want[static_cast<std::size_t>(joint - 1)]);
    }
  }
  {
    const auto r = run_ident(base + "--threshold 8,8");
    CHECK(r.code == 2);
    CHECK_THAT(r.err, Contains("--threshold: expected 1 or 6 values (one per joint), got 2"));
    CHECK_THAT(run_ident(base + "--threshold 8,-1,4,2,2,2").err,
               Contains("--threshold: must be positive torques in N·m, got '-1'"));
  }
  // Auto: the line by default, slope 0 with --moving-bound constant; the constant moving
  // thresholds are never below the line's at zero speed (the line fits under the same points).
  const std::string cal = "--threshold auto --calibration-log '" +
                          source_path("datasets/ur10e_friction.csv") + "' --write-config '" + cfg +
                          "' ";
  const auto metrics = (dir / "metrics.yaml").string();
  const auto report = (dir / "report.html").string();
  const auto r_line =
      run_ident(base + cal + "--metrics '" + metrics + "' --report '" + report + "'");
  REQUIRE(r_line.code == 0);
  const std::string html = read_all(report);
  CHECK_THAT(html, Contains("<h2>Thresholds and sensitivity</h2>"));
  CHECK_THAT(html, Contains("False alarms on the 1 calibration log(s): <b>0</b>"));
  CHECK_THAT(r_line.out, Contains("moving th0 + slope |dq|\n"));
  CHECK_THAT(r_line.out, Contains("false alarms on the 1 calibration log(s): 0\n"));
  const YAML::Node line = YAML::LoadFile(cfg);
  const YAML::Node m = YAML::LoadFile(metrics);
  CHECK(m["format"].as<std::string>() == "ident-detect-metrics/1");
  CHECK(m["calibration_false_alarms"].as<int>() == 0);
  REQUIRE(m["joints"].size() == 6);
  for (std::size_t j = 0; j < 6; ++j) {
    const YAML::Node e = m["joints"][j];
    CHECK(e["threshold"]["rest"].as<double>() == line["thresholds"]["rest"][j].as<double>());
    // The force is the torque over the lever (N = N·m / m), best pose below the median's.
    const double lever = e["lever"]["max"].as<double>();
    if (lever > 0.0) {
      CHECK(e["rest"]["force_min"].as<double>() ==
            Approx(e["rest"]["torque"].as<double>() / lever));
      CHECK(e["rest"]["force_min"].as<double>() <= e["rest"]["force_median"].as<double>());
    }
  }
  {
    // A detector.yaml for another observer step than the friction.yaml's: refused, no output.
    std::string text = read_all(cfg);
    const auto at = text.find("thresholds:");
    REQUIRE(at != std::string::npos);
    text.insert(at, "discretization: euler\n");
    const auto euler = (dir / "euler.yaml").string();
    std::ofstream(euler) << text;
    const auto out = (dir / "refused.csv").string();
    const auto r = run_ident("detect --robot '" + robot + "' --friction '" + fr + "' --log '" +
                             source_path("datasets/ur10e_collision.csv") + "' --config '" + euler +
                             "' --out '" + out + "'");
    CHECK(r.code == 1);
    CHECK_THAT(r.err, Contains(euler + ": key 'discretization': euler, but " + fr +
                               " was fitted with the exact observer step"));
    CHECK_FALSE(std::filesystem::exists(out));
  }
  REQUIRE(run_ident(base + cal + "--moving-bound constant").code == 0);
  const YAML::Node flat = YAML::LoadFile(cfg);
  for (std::size_t j = 0; j < 6; ++j) {
    CHECK(flat["thresholds"]["slope"][j].as<double>() == 0.0);
    CHECK(flat["thresholds"]["moving"][j].as<double>() >=
          line["thresholds"]["moving"][j].as<double>());
  }
}

TEST_CASE("ident payload then ident detect --payload: the payload is not mistaken for a collision",
          "[cli][payload][detect]") {
  const auto dir = scratch_dir("cli_payload_detect");
  const std::string robot = source_path("models/ur10e/robot.yaml");
  const auto fr = (dir / "friction.yaml").string(), pl = (dir / "payload.yaml").string();
  REQUIRE(run_ident("friction --robot '" + robot + "' --log '" +
                    source_path("datasets/ur10e_friction.csv") + "' --out '" + fr + "'")
              .code == 0);
  REQUIRE(run_ident("payload --robot '" + robot + "' --friction '" + fr + "' --log '" +
                    source_path("datasets/ur10e_payload.csv") + "' --out '" + pl + "'")
              .code == 0);
  // The shipped payload is 2.5 kg; friction comes from another run with other truth parameters
  // (docs/payload.md), so allow 5 %.
  CHECK(YAML::LoadFile(pl)["mass"].as<double>() == Approx(2.5).epsilon(0.05));
  auto events = [&](const std::string& extra) {
    const auto out = (dir / "events.csv").string();
    const auto r =
        run_ident("detect --robot '" + robot + "' --friction '" + fr + "' " + extra + " --log '" +
                  source_path("datasets/ur10e_payload.csv") + "' --out '" + out + "'");
    REQUIRE(r.code == 0);
    const std::string text = read_all(out);
    return std::count(text.begin(), text.end(), '\n') - 1;  // rows after the header
  };
  CHECK(events("--payload '" + pl + "'") == 0);  // the payload run has no contacts
  CHECK(events("") > 0);  // without the payload its torques look like contacts
  const auto r = run_ident("detect --robot '" + source_path("models/panda/robot.yaml") +
                           "' --friction '" + fr + "' --payload '" + pl + "' --log '" +
                           source_path("datasets/panda_friction.csv") + "' --out '" +
                           (dir / "x.csv").string() + "'");
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Contains("a payload file for another robot?"));
  CHECK_FALSE(std::filesystem::exists(dir / "x.csv"));
}

TEST_CASE("a mistyped option or subcommand names the likely one and the subcommand's own help",
          "[cli][errors]") {
  const std::string robot = source_path("models/planar2/robot.yaml");
  SECTION("--robto: the typo, not the missing --robot") {
    const auto r = run_ident("friction --robto '" + robot + "' --log x.csv --out f.yaml");
    CHECK(r.code == 2);
    CHECK(r.err ==
          "error: unknown option --robto: did you mean --robot?\n"
          "Run 'ident friction --help' for usage.\n");
  }
  SECTION("a subcommand typed wrong") {
    const auto r = run_ident("frictoin --robot '" + robot + "'");
    CHECK(r.code == 2);
    CHECK(r.err ==
          "error: unknown subcommand 'frictoin': did you mean friction?\n"
          "Run 'ident --help' for usage.\n");
  }
  SECTION("a long option typed with one dash") {
    const auto r = run_ident("inspect -robot '" + robot + "'");
    CHECK(r.code == 2);
    CHECK_THAT(r.err, StartsWith("error: unknown option -robot: did you mean --robot?\n"));
  }
  SECTION("nothing close: no guess") {
    const auto r = run_ident("inspect --robot '" + robot + "' --frobnicate");
    CHECK(r.code == 2);
    CHECK(r.err == "error: unknown option --frobnicate\nRun 'ident inspect --help' for usage.\n");
  }
  SECTION("an option of another subcommand") {
    const auto r = run_ident("inspect --robot '" + robot + "' --payload-mass 2");
    CHECK(r.code == 2);
    CHECK_THAT(r.err, StartsWith("error: unknown option --payload-mass for 'inspect' (an option "
                                 "of simulate, dynamics, calibrate)\n"));
  }
  SECTION("a value typed wrong") {
    const auto r = run_ident("payload --robot '" + robot + "' --loss hubr");
    CHECK(r.code == 2);
    CHECK(r.err ==
          "error: --loss: hubr not in {ls,huber,cauchy}: did you mean huber?\n"
          "Run 'ident payload --help' for usage.\n");
  }
  SECTION("CLI11's own usage errors name the subcommand's help too") {
    const auto r = run_ident("payload --friction '" + robot + "'");
    CHECK(r.code == 2);
    CHECK(r.err == "error: --robot is required\nRun 'ident payload --help' for usage.\n");
  }
}

TEST_CASE("deprecated option spellings still work, with a one-line note each",
          "[cli][vocabulary]") {
  const auto dir = scratch_dir("cli_vocabulary");
  const std::string robot = source_path("models/planar2/robot.yaml");
  const std::string log = source_path("datasets/planar2_friction.csv");
  const std::string common = "friction --robot '" + robot + "' --log '" + log + "' --out '";
  const auto old_r = run_ident(common + (dir / "old.yaml").string() +
                               "' --method huber --model paper --min-rest 0.3");
  const auto new_r = run_ident(common + (dir / "new.yaml").string() +
                               "' --loss huber --friction-model paper --min-breakaway-rest 0.3");
  REQUIRE(old_r.code == 0);
  REQUIRE(new_r.code == 0);
  CHECK(read_all((dir / "old.yaml").string()) == read_all((dir / "new.yaml").string()));
  const std::string vocabulary = " (docs/guide.md \"One vocabulary\")\n";
  CHECK_THAT(old_r.err,
             StartsWith("note: --method is deprecated: use --loss" + vocabulary +
                        "note: --model is deprecated: use --friction-model" + vocabulary +
                        "note: --min-rest is deprecated: use "
                        "--min-breakaway-rest" +
                        vocabulary));
  CHECK_THAT(new_r.err, !Contains("deprecated"));
  // The value reaches the new option: its checks and its name in the error.
  const auto bad = run_ident(common + (dir / "bad.yaml").string() + "' --min-rest=-1");
  CHECK(bad.code == 2);
  CHECK_THAT(bad.err, Contains("error: --min-breakaway-rest: Value -1 not in range"));
  const auto solver = run_ident("payload --robot '" + robot + "' --solver l1");
  CHECK_THAT(solver.err, Contains("note: --solver is deprecated: use --loss"));
  CHECK_THAT(solver.err, Contains("error: --loss: l1 not in {ls,huber,cauchy}"));
  const auto pose_rest = run_ident("payload --robot '" + robot + "' --min-rest 0");
  CHECK_THAT(pose_rest.err, Contains("error: --min-pose-rest: Value 0 not in range"));

  // detect --mode joint-torque is --source torque_sensor: the same events from a log with joint
  // torque sensors; --config / --write-config are --detector / --write-detector.
  const std::string sim = (dir / "sensor.csv").string();
  REQUIRE(run_ident("simulate --robot '" + robot +
                    "' --duration 3 --excitation collision "
                    "--torque-sensor --pulses 3 --out '" +
                    sim + "'")
              .code == 0);
  const std::string det = "detect --robot '" + robot + "' --log '" + sim + "' --out '";
  const auto a = run_ident(det + (dir / "a.csv").string() +
                           "' --source torque_sensor "
                           "--write-detector '" +
                           (dir / "a.yaml").string() + "'");
  const auto b = run_ident(det + (dir / "b.csv").string() + "' --mode joint-torque --config '" +
                           (dir / "a.yaml").string() + "'");
  REQUIRE(a.code == 0);
  REQUIRE(b.code == 0);
  CHECK_THAT(b.err, Contains("note: --mode is deprecated: use --source"));
  CHECK_THAT(b.err, Contains("note: --config is deprecated: use --detector"));
  const std::string events = read_all((dir / "a.csv").string());
  CHECK(std::count(events.begin(), events.end(), '\n') >= 2);  // header and at least one event
  CHECK(events == read_all((dir / "b.csv").string()));
  CHECK_THAT(read_all((dir / "a.yaml").string()), Contains("mode: joint_torque"));
}

TEST_CASE("a file of the wrong kind is named as what it is", "[cli][errors]") {
  const std::string robot = source_path("models/planar2/robot.yaml");
  const std::string urdf = source_path("models/planar2/planar2.urdf");
  const auto u = run_ident("inspect --robot '" + urdf + "'");
  CHECK(u.code == 1);
  CHECK_THAT(u.err, StartsWith("error: " + urdf +
                               ":1:1: this is a URDF (XML, <robot name=\"planar2\">"
                               "), not YAML: a robot.yaml names its URDF"));
  // A payload.yaml as friction.yaml: its format: line, not "unknown key 'frame'".
  const std::string payload = source_path("tests/corpus/payload/good.yaml");
  const auto p = run_ident("validate --robot '" + robot + "' --friction '" + payload + "' --log '" +
                           source_path("datasets/planar2_friction.csv") + "'");
  CHECK(p.code == 1);
  CHECK(p.err == "error: " + payload +
                     ":1:9: key 'format': this is a payload.yaml ('ident-payload/1', written by "
                     "'ident payload'), not a friction.yaml ('ident-friction/1')\n");
  // A robot.yaml as column map.
  const auto c = run_ident("friction --robot '" + robot + "' --log '" +
                           source_path("datasets/planar2_friction.csv") + "' --columns '" + robot +
                           "' --out '" + (scratch_dir("cli_kind") / "f.yaml").string() + "'");
  CHECK(c.code == 1);
  CHECK_THAT(c.err,
             Contains(":1:9: key 'format': this is a robot.yaml ('ident-robot/1', the robot "
                      "description, docs/formats.md), not a column map ('ident-columns/1')"));
}
