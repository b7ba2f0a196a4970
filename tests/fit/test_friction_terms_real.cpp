// The temperature term on the real Kinova Gen3 (../shared/data/kinova_gen3; skipped without it):
// its logs carry joint temperatures (Temp1..7), nearly constant within a log and 24-43 °C across
// logs. Fitted on the three identification_data logs (25 °C and 34-43 °C), held out: the two
// validation_data logs (29-38 °C). Sensorless (TorqueCur as tau), model odd. The Temp<j>
// columns are read here into Log::temperature (the log reader's temp<j> mapping is another
// part's), by the same header.
// The numbers are printed ("[numbers] ...") for docs/identification.md.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../support/paths.hpp"
#include "ident/fit/evaluate.hpp"
#include "ident/fit/friction_fit.hpp"
#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"

using namespace ident;

namespace {

/// Temp1..Temp7 of a Kinova CSV (header row), n x N; empty when the row count differs from N.
Eigen::MatrixXd kinova_temperatures(const std::string& path, std::size_t N) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  {
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) head.push_back(cell);
  }
  std::vector<std::size_t> col;
  for (int j = 1; j <= 7; ++j)
    for (std::size_t c = 0; c < head.size(); ++c)
      if (head[c] == "Temp" + std::to_string(j)) col.push_back(c);
  if (col.size() != 7) return {};
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    std::vector<double> t;
    for (std::size_t c : col) t.push_back(std::stod(cells.at(c)));
    rows.push_back(t);
  }
  if (rows.size() != N) return {};
  Eigen::MatrixXd T(7, static_cast<Eigen::Index>(N));
  for (std::size_t k = 0; k < N; ++k)
    for (int j = 0; j < 7; ++j)
      T(j, static_cast<Eigen::Index>(k)) = rows[k][static_cast<std::size_t>(j)];
  return T;
}

}  // namespace

TEST_CASE("Kinova Gen3 (real): the temperature term's held-out error vs the base model",
          "[fit][terms][temperature][real]") {
  if (!test::shared_data_available()) {
    SUCCEED("../shared/data absent: skipped");
    return;
  }
  const std::string data = test::shared_path("kinova_gen3");
  const auto dir = test::scratch_dir("kinova_gen3_terms");
  {
    std::ofstream y(dir / "robot.yaml");
    y << "format: ident-robot/1\nurdf: " << data
      << "/gen3.urdf\nbase_link: base_link\ntip_link: end_effector_link\ngravity: [0, 0, "
         "-9.81]\njoints:\n";
    for (int j = 1; j <= 7; ++j)
      y << "  - {name: joint_" << j << ", armature: 0.0, torque_limit: " << (j <= 4 ? 39 : 9)
        << "}\n";
  }
  const RobotModel model = RobotModel::load((dir / "robot.yaml").string());
  const ColumnMap map = load_column_map(data + "/gen3.columns.yaml");
  LogOptions lo;
  lo.n_joints = 7;
  lo.columns = &map;
  auto read = [&](const std::string& rel) {
    Log log = read_log(data + "/data/kinova/" + rel, lo);
    log.temperature = kinova_temperatures(data + "/data/kinova/" + rel, log.n_samples());
    log.has_temperature = log.temperature.size() > 0;
    return log;
  };
  std::vector<Log> fit;
  for (const char* f :
       {"identification_data/RecordTrajectory_quadratic.csv",
        "identification_data/RunTrajectory1.csv", "identification_data/Trajectory1.csv"})
    fit.push_back(read(f));
  std::vector<Log> held;
  for (const char* f :
       {"validation_data/opti_traj_testing1.csv", "validation_data/opti_traj_testing2.csv"})
    held.push_back(read(f));
  for (const Log& l : fit) REQUIRE(l.has_temperature);
  for (const Log& l : held) REQUIRE(l.has_temperature);
  FrictionFitOptions o;
  o.model = FrictionModelType::kOdd;
  const FrictionFitResult base = fit_friction(model, fit, o);
  o.terms.temperature = true;
  const FrictionFitResult temp = fit_friction(model, fit, o);
  int better = 0, compared = 0;
  for (int j = 0; j < 7; ++j) {
    double se[2] = {0.0, 0.0};
    std::size_t n[2] = {0, 0};
    for (int m = 0; m < 2; ++m) {
      for (const Log& l : held) {
        const ResidualMetrics r = evaluate_friction(model, (m == 0 ? base : temp).file, l)
                                      .joints[static_cast<std::size_t>(j)]
                                      .moving;
        if (r.samples == 0 || !std::isfinite(r.rms)) continue;
        se[m] += static_cast<double>(r.samples) * r.rms * r.rms;
        n[m] += r.samples;
      }
    }
    const JointFriction& jf = temp.file.joints[static_cast<std::size_t>(j)];
    const double rb = n[0] ? std::sqrt(se[0] / static_cast<double>(n[0])) : NAN;
    const double rt = n[1] ? std::sqrt(se[1] / static_cast<double>(n[1])) : NAN;
    std::printf(
        "[numbers] kinova joint %d: T_ref %.1f, coulomb base %.3f / temp %.3f, temperature.coulomb "
        "%.4f /°C, b3_T %.4f; held-out moving rms base %.4f, temperature %.4f N·m\n",
        j + 1, jf.params.reference_temperature,
        base.file.joints[static_cast<std::size_t>(j)].params.positive.coulomb,
        jf.params.positive.coulomb, jf.params.positive.temperature.coulomb,
        jf.params.positive.temperature.viscous[2], rb, rt);
    if (std::isfinite(rb) && std::isfinite(rt)) {
      ++compared;
      better += rt < rb ? 1 : 0;
    }
  }
  std::printf("[numbers] kinova temperature term: lower held-out rms on %d of %d joints\n", better,
              compared);
  CHECK(compared >= 5);  // what is measured; which way it goes is the finding (docs)
}

// Torque-sensor mode (--source torque-sensor): the logs with a nonzero TorqueSm are
// RunTrajectory1 (joints 2-7; its TorqueSm1 column is zero) and the two validation_data logs, one
// temperature per log and joint. With three logs the temperature term is held out by leaving one
// log out in turn (fit on the other two). Columns: gen3.columns.yaml plus tau_j<j>: TorqueSm<j>
// and temp<j>: Temp<j> (the log reader's own mapping). Joint 1 is not scored: RunTrajectory1 has
// no sensor signal on it and the validation logs' joint 1 temperatures differ by 0.2 °C.
TEST_CASE("Kinova Gen3 (real, torque sensor): the temperature term held out, leave one log out",
          "[fit][terms][temperature][torque-sensor][real]") {
  if (!test::shared_data_available()) {
    SUCCEED("../shared/data absent: skipped");
    return;
  }
  const std::string data = test::shared_path("kinova_gen3");
  const auto dir = test::scratch_dir("kinova_gen3_terms_ts");
  {
    std::ofstream y(dir / "robot.yaml");
    y << "format: ident-robot/1\nurdf: " << data
      << "/gen3.urdf\nbase_link: base_link\ntip_link: end_effector_link\ngravity: [0, 0, "
         "-9.81]\njoints:\n";
    for (int j = 1; j <= 7; ++j)
      y << "  - {name: joint_" << j << ", armature: 0.0, torque_limit: " << (j <= 4 ? 39 : 9)
        << "}\n";
    std::ifstream in(data + "/gen3.columns.yaml");
    std::ofstream c(dir / "columns.yaml");
    c << in.rdbuf();
    for (int j = 1; j <= 7; ++j)
      c << "  tau_j" << j << ": TorqueSm" << j << "\n  temp" << j << ": Temp" << j << "\n";
  }
  const RobotModel model = RobotModel::load((dir / "robot.yaml").string());
  const ColumnMap map = load_column_map((dir / "columns.yaml").string());
  LogOptions lo;
  lo.n_joints = 7;
  lo.columns = &map;
  std::vector<Log> logs;
  for (const char* f :
       {"identification_data/RunTrajectory1.csv", "validation_data/opti_traj_testing1.csv",
        "validation_data/opti_traj_testing2.csv"})
    logs.push_back(read_log(data + "/data/kinova/" + f, lo));
  for (const Log& l : logs) {
    REQUIRE(l.has_tau_j);
    REQUIRE(l.has_temperature);
  }
  FrictionFitOptions o;
  o.model = FrictionModelType::kOdd;
  o.source = FrictionSource::kTorqueSensor;
  // Per joint, pooled over the three held-out logs: sum of n rms^2 and n, base [0] / term [1].
  double se[7][2] = {};
  std::size_t n[7][2] = {};
  int term_fitted = 0;  // (fold, joint) pairs where the temperature slope was identifiable
  for (std::size_t h = 0; h < logs.size(); ++h) {
    std::vector<Log> fit;
    for (std::size_t k = 0; k < logs.size(); ++k)
      if (k != h) fit.push_back(logs[k]);
    FrictionFitOptions ob = o;
    const FrictionFitResult base = fit_friction(model, fit, ob);
    ob.terms.temperature = true;
    const FrictionFitResult temp = fit_friction(model, fit, ob);
    for (int j = 1; j < 7; ++j) {
      const auto J = static_cast<std::size_t>(j);
      double r[2] = {NAN, NAN};
      for (int m = 0; m < 2; ++m) {
        const ResidualMetrics e =
            evaluate_friction(model, (m == 0 ? base : temp).file, logs[h]).joints[J].moving;
        if (e.samples == 0 || !std::isfinite(e.rms)) continue;
        r[m] = e.rms;
        se[j][m] += static_cast<double>(e.samples) * e.rms * e.rms;
        n[j][m] += e.samples;
      }
      const JointFrictionParameters& p = temp.file.joints[J].params;
      const bool slope = std::isfinite(p.positive.temperature.coulomb);
      term_fitted += slope ? 1 : 0;
      std::printf(
          "[numbers] kinova ts held out log %zu joint %d: T_ref %.1f, held T %.1f, coulomb base "
          "%.3f / temp %.3f, temperature.coulomb %.4f /°C, held-out moving rms base %.4f, "
          "temperature %.4f N·m\n",
          h + 1, j + 1, p.reference_temperature, logs[h].temperature.row(j).mean(),
          base.file.joints[J].params.positive.coulomb, p.positive.coulomb,
          p.positive.temperature.coulomb, r[0], r[1]);
    }
  }
  int better = 0;
  for (int j = 1; j < 7; ++j) {
    const double rb = std::sqrt(se[j][0] / static_cast<double>(n[j][0]));
    const double rt = std::sqrt(se[j][1] / static_cast<double>(n[j][1]));
    std::printf(
        "[numbers] kinova ts joint %d pooled held-out moving rms base %.4f, temperature %.4f\n",
        j + 1, rb, rt);
    better += rt < rb ? 1 : 0;
    CHECK(n[j][0] > 0);
  }
  std::printf("[numbers] kinova ts temperature term: lower held-out rms on %d of 6 joints\n",
              better);
  CHECK(term_fitted >= 12);  // 12 of the 18 (fold, joint) pairs span >= 2 °C (docs)
}
