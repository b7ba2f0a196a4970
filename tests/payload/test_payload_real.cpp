// Real data: a real UR10e WITHOUT payload (../shared/data/ur10e, Mamedov et al. 2020; motor
// currents at ~100 Hz, nominal URDF). Friction is identified as in docs/identification.md (9
// Fourier logs, model odd); then the payload is estimated on logs the friction never saw. The
// truth is zero: what comes out is the false payload the toolkit reports on this robot (its
// model error), and its spread. Lines "[payload-real]" are quoted in docs/payload.md §7.
// Skipped (with a warning) when the recordings are absent.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "../support/paths.hpp"
#include "ident/fit/friction_fit.hpp"
#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/payload/payload_fit.hpp"

using namespace ident;

TEST_CASE("UR10e without payload: the estimate stays near zero mass", "[payload][real]") {
  if (!test::shared_data_available() ||
      !std::filesystem::exists(test::shared_path("ur10e/ur10e.robot.yaml"))) {
    WARN("skipped: no real recordings at " << IDENT_SHARED_DATA);
    return;
  }
  const std::string D = test::shared_path("ur10e/");
  const RobotModel model = RobotModel::load(D + "ur10e.robot.yaml");
  const ColumnMap map = load_column_map(D + "ur10e.columns.yaml");
  LogOptions lo;
  lo.n_joints = 6;
  lo.current_gain = model.current_gains();
  lo.columns = &map;
  std::vector<Log> fit_logs;
  for (const char* name : {"ur-20_02_05-20sec_12harm.csv", "ur-20_02_05-20sec_8harm.csv",
                           "ur-20_02_06-20sec_10harm.csv", "ur-20_02_06-20sec_5harm.csv",
                           "ur-20_02_10-20sec_7harm.csv", "ur-20_02_10-30sec_12harm.csv",
                           "ur-20_02_12-40sec_12harm.csv", "ur-20_02_12-50sec_12harm.csv",
                           "ur-20_02_19_14harm50sec.csv"}) {
    fit_logs.push_back(read_log(D + "identification/" + name, lo));
  }
  FrictionFitOptions fo;
  fo.model = FrictionModelType::kOdd;
  const FrictionFile friction = fit_friction(model, fit_logs, fo).file;

  SECTION("dynamic method on moving logs the friction fit never saw") {
    double sum = 0.0, sum2 = 0.0, lo_m = 1e9, hi_m = -1e9;
    int count = 0;
    for (const char* name :
         {"identification/ur-19_09_27-11_28_22.csv", "identification/ur-19_09_27-11_32_02.csv",
          "identification/ur-19_09_27-15_11_06.csv", "identification/ur-19_10_01-13_51_41.csv",
          "identification/ur-19_10_01-14_04_13.csv", "identification/ur-19_10_01-14_04_41.csv",
          "identification/ur-19_12_23_free.csv", "identification/ur-20_02_19_15harm50sec.csv",
          "validation/ur-20_01_17-ptp_10_points.csv"}) {
      LogOptions l2 = lo;
      if (std::string(name).find("11_32_02") != std::string::npos)
        l2.skip_rows = 20;  // junk rows (log_reader.hpp)
      const Log log = read_log(D + name, l2);
      const PayloadFitResult r = fit_payload(model, {log}, friction, PayloadFitOptions{});
      const double mc = (r.value.mass * r.value.com).norm();
      std::printf(
          "[payload-real] %-42s %5.1f s dynamic: mass %+.3f ± %.3f kg, |m c| %.3f kg·m, rms %.2f "
          "N·m, condition %.3g, %zu rows\n",
          name, log.t.back() - log.t.front(), r.value.mass, r.standard_error.mass, mc, r.rms,
          r.condition, r.rows);
      INFO(name);
      REQUIRE(r.identifiable);
      CHECK(std::abs(r.value.mass) < 0.4);  // UR10e rated payload 12.5 kg: < 3.2 % of it
      CHECK(mc < 0.1);                      // < 1 N·m of gravity moment at the flange
      sum += r.value.mass;
      sum2 += r.value.mass * r.value.mass;
      lo_m = std::min(lo_m, r.value.mass);
      hi_m = std::max(hi_m, r.value.mass);
      ++count;
    }
    const double mean = sum / count, sd = std::sqrt(std::max(0.0, sum2 / count - mean * mean));
    std::printf(
        "[payload-real] false payload over %d logs: mean %+.3f kg, sd %.3f kg, range [%+.3f, "
        "%+.3f] kg\n",
        count, mean, sd, lo_m, hi_m);
  }

  SECTION(
      "static method: the Fourier and point-to-point logs move too fast for it, and it says so") {
    const Log ptp = read_log(D + "validation/ur-20_01_17-ptp_10_points.csv", lo);
    PayloadFitOptions o;
    o.method = PayloadMethod::kStatic;
    const PayloadFitResult r = fit_payload(model, {ptp}, friction, o);
    CHECK_FALSE(r.identifiable);
    REQUIRE(r.not_identifiable.count("mass") == 1);
    CHECK(r.not_identifiable.at("mass").find("too little data") == 0);
  }

  SECTION(
      "ten static poses (p1..p10): the rest-only estimate and its holding-friction bound contain "
      "zero") {
    std::vector<Log> poses;
    for (int i = 1; i <= 10; ++i)
      poses.push_back(read_log(D + "validation/ur-20_01_17-p" + std::to_string(i) + ".csv", lo));
    PayloadFitOptions o;
    o.method = PayloadMethod::kStatic;
    const PayloadFitResult r = fit_payload(model, poses, friction, o);
    CHECK(r.rows == 0);  // nothing moves
    CHECK_FALSE(r.identifiable);
    REQUIRE(r.rest.poses.size() == 10);
    REQUIRE(r.rest.rest_only_available);
    const RestPoseCheck& rc = r.rest;
    std::printf(
        "[payload-real] rest poses p1..p10: mass %+.3f kg (bound ±%.3f), m c [%+.3f %+.3f %+.3f] "
        "(bound ±[%.3f %.3f %.3f]) kg·m, "
        "condition %.3g\n",
        rc.rest_only[0], rc.rest_only_bound[0], rc.rest_only[1], rc.rest_only[2], rc.rest_only[3],
        rc.rest_only_bound[1], rc.rest_only_bound[2], rc.rest_only_bound[3],
        rc.rest_only_condition);
    for (int i = 0; i < 4; ++i) CHECK(std::abs(rc.rest_only[i]) <= rc.rest_only_bound[i]);
    CHECK(rc.rest_only_bound[0] < 1.5);
  }

  SECTION("one joint at a time: what a single joint cannot see is reported, not fitted") {
    for (int j = 1; j <= 5; ++j) {
      const Log log = read_log(D + "jointwise/ur-20_01_22-joint_" + std::to_string(j) + ".csv", lo);
      for (const PayloadMethod method : {PayloadMethod::kStatic, PayloadMethod::kDynamic}) {
        PayloadFitOptions o;
        o.method = method;
        const PayloadFitResult r = fit_payload(model, {log}, friction, o);
        std::string unknown;
        for (const auto& [name, reason] : r.not_identifiable) unknown += " " + name;
        std::printf("[payload-real] jointwise joint %d %-7s: mass %+.3f kg, unknown:%s\n", j,
                    to_string(method), r.value.mass, unknown.c_str());
        INFO("joint " << j << " " << to_string(method));
        CHECK_FALSE(r.identifiable);
      }
    }
    // Joint 1 turns about the vertical: gravity keeps its direction in the tool frame.
    const Log j1 = read_log(D + "jointwise/ur-20_01_22-joint_1.csv", lo);
    const PayloadFitResult r = fit_payload(model, {j1}, friction, PayloadFitOptions{});
    REQUIRE_FALSE(r.unobserved.empty());
    CHECK(r.unobserved[0].gravity_axis);
    CHECK(r.unobserved[0].reason.find("gravity pointed along") != std::string::npos);
  }
}
