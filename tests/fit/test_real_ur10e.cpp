// Real data: friction of a real UR10e (Mamedov et al. 2020; ../shared/data/ur10e, motor currents
// at ~100 Hz, nominal URDF without armature). Fitted on 9 Fourier identification logs, validated
// on a held-out Fourier log and on the point-to-point validation log. Prints the per-joint
// parameters and metrics ("[real] ..."), which docs/identification.md quotes.
// Skipped (with a warning) when the recordings are absent.

#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>

#include "../support/paths.hpp"
#include "ident/fit/evaluate.hpp"
#include "ident/fit/friction_fit.hpp"
#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"

using namespace ident;

TEST_CASE("UR10e real logs: fit, parameters, and prediction on held-out logs", "[fit][real]") {
  if (!test::shared_data_available() ||
      !std::filesystem::exists(test::shared_path("ur10e/ur10e.robot.yaml"))) {
    WARN("skipped: no real recordings at " << IDENT_SHARED_DATA);
    return;
  }
  const RobotModel model = RobotModel::load(test::shared_path("ur10e/ur10e.robot.yaml"));
  const ColumnMap map = load_column_map(test::shared_path("ur10e/ur10e.columns.yaml"));
  LogOptions lo;
  lo.n_joints = 6;
  lo.current_gain = model.current_gains();
  lo.columns = &map;
  const std::vector<std::string> fit_names = {
      "ur-20_02_05-20sec_12harm.csv", "ur-20_02_05-20sec_8harm.csv",
      "ur-20_02_06-20sec_10harm.csv", "ur-20_02_06-20sec_5harm.csv",
      "ur-20_02_10-20sec_7harm.csv",  "ur-20_02_10-30sec_12harm.csv",
      "ur-20_02_12-40sec_12harm.csv", "ur-20_02_12-50sec_12harm.csv",
      "ur-20_02_19_14harm50sec.csv"};
  std::vector<Log> logs;
  for (const auto& name : fit_names)
    logs.push_back(read_log(test::shared_path("ur10e/identification/" + name), lo));
  const Log held_out =
      read_log(test::shared_path("ur10e/identification/ur-20_02_19_15harm50sec.csv"), lo);
  const Log ptp = read_log(test::shared_path("ur10e/validation/ur-20_01_17-ptp_10_points.csv"), lo);

  for (FrictionModelType type : {FrictionModelType::kOdd, FrictionModelType::kPaper}) {
    FrictionFitOptions o;
    o.model = type;
    const FrictionFitResult res = fit_friction(model, logs, o);
    const FrictionEvaluation ev_h = evaluate_friction(model, res.file, held_out);
    const FrictionEvaluation ev_p = evaluate_friction(model, res.file, ptp);
    std::printf("[real] model %s, 9 logs, %zu samples per joint, K = 25 1/s\n", to_string(type),
                res.file.joints[0].fit.samples);
    for (int j = 0; j < 6; ++j) {
      std::printf(
          "[real] j%d deadband: %zu standstill samples, 99 %% quantile of |dq| %.5f rad/s -> eps "
          "%.5f\n",
          j + 1, res.deadband.standstill[static_cast<std::size_t>(j)], res.deadband.quantile[j],
          res.deadband.eps[j]);
    }
    for (int j = 0; j < 6; ++j) {
      const JointFriction& jf = res.file.joints[static_cast<std::size_t>(j)];
      const FrictionSide& s = jf.params.positive;
      const JointMetrics& h = ev_h.joints[static_cast<std::size_t>(j)];
      const JointMetrics& p = ev_p.joints[static_cast<std::size_t>(j)];
      std::printf(
          "[real] j%d tau_c %6.3f tau_s %6.3f (%zu events) b [%7.3f %7.3f %7.3f] eps %.4f | fit "
          "rms %.3f r2 %.3f | "
          "held-out r2 %.3f nrmse %.3f (moving r2 %.3f) | ptp r2 %.3f nrmse %.3f (moving r2 %.3f "
          "nrmse %.3f, rest rms %.2f vs "
          "moving rms %.2f)\n",
          j + 1, s.coulomb, s.static_friction, jf.fit.breakaway_events, s.viscous[0], s.viscous[1],
          s.viscous[2], res.file.velocity_deadband[j], jf.fit.rms, jf.fit.r2, h.all.r2, h.all.nrmse,
          h.moving.r2, p.all.r2, p.all.nrmse, p.moving.r2, p.moving.nrmse, p.rest.rms,
          p.moving.rms);
      INFO("model " << to_string(type) << " joint " << j + 1);
      CHECK(jf.fit.identifiable);
      CHECK(s.coulomb > 0.0);
      CHECK(jf.fit.breakaway_events >= 9);  // every log starts from rest
      // What the model explains while the robot moves (docs/theory.md: ~0.98 on most joints, ~0.8
      // on the shoulder, whose gravity model is off). Thresholds a little below what was measured.
      const double r2_min = j == 1 ? 0.8 : 0.9;
      CHECK(jf.fit.r2 > r2_min);
      CHECK(h.moving.r2 > r2_min - 0.05);
      CHECK(p.moving.r2 > (j == 1 ? 0.6 : 0.9));
      // At rest the residual is the holding torque, which no friction law predicts.
      CHECK(p.rest.r2 < p.moving.r2);
    }
  }
}
