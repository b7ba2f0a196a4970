// Real recordings from ../shared/data (see its README): read with their column maps, sample counts
// checked against the files themselves. Skipped when the folder is absent (a fresh clone).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "../support/paths.hpp"
#include "ident/core/error.hpp"
#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"

using namespace ident;

namespace {

// Lines that are neither blank nor '#' comments, counted the slow, obvious way.
std::size_t content_lines(const std::string& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) {
    const auto p = line.find_first_not_of(" \t\r");
    if (p != std::string::npos && line[p] != '#') ++n;
  }
  return n;
}

// Field `field` (1-based) of the first content line, parsed with strtod.
double first_row_cell(const std::string& path, int field) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  const char* p = line.c_str();
  for (int f = 1; f < field; ++f) p = std::strchr(p, ',') + 1;
  return std::strtod(p, nullptr);
}

bool strictly_increasing(const std::vector<double>& t) {
  for (std::size_t k = 1; k < t.size(); ++k) {
    if (!(t[k] > t[k - 1])) return false;
  }
  return true;
}

// UR10e drive gains, N·m/A: gear_ratio * torque_constant from ur10e.robot.yaml (data facts).
Eigen::VectorXd ur10e_gains() {
  Eigen::VectorXd g(6);
  g << 101 * 0.099010, 101 * 0.105897, 101 * 0.083729, 101 * 0.089138, 101 * 0.093861,
      101 * 0.100230;
  return g;
}

// URDF velocity limits of the UR10e, rad/s (ur10e.urdf).
Eigen::VectorXd ur10e_velocity_limits() {
  Eigen::VectorXd v(6);
  v << 3.14, 3.14, 3.14, 6.28, 6.28, 6.28;
  return v;
}

// What a UR10e sample can be: joints within +-360 degrees, speeds within the URDF's limits
// (rated 120-180 deg/s), drive torque within the largest rated torque (330 N·m).
void check_plausible_ur10e(const Log& log) {
  CHECK(strictly_increasing(log.t));
  CHECK(log.q.cwiseAbs().maxCoeff() < 6.283185307179586);
  for (int j = 0; j < 6; ++j) {
    CHECK(log.dq.row(j).cwiseAbs().maxCoeff() <= ur10e_velocity_limits()(j));
  }
  CHECK(log.tau.cwiseAbs().maxCoeff() < 330.0);
}

}  // namespace

TEST_CASE("real data: UR10e identification log, headerless, motor currents", "[io][real]") {
  if (!test::shared_data_available()) {
    WARN("shared data folder " IDENT_SHARED_DATA " not found: skipped");
    return;
  }
  const ColumnMap map = load_column_map(test::shared_path("ur10e/ur10e.columns.yaml"));
  CHECK_FALSE(map.header);
  LogOptions opts;
  opts.n_joints = 6;
  opts.columns = &map;
  opts.current_gain = ur10e_gains();
  // 31 columns; the map reads the first 19. This file has a 16 ms step among 10 ms ones.
  const std::string path = test::shared_path("ur10e/identification/ur-20_02_12-50sec_12harm.csv");
  const Log log = read_log(path, opts);
  CHECK(log.n_samples() == content_lines(path));
  CHECK(strictly_increasing(log.t));
  CHECK(log.t.front() == first_row_cell(path, 1));
  CHECK(log.q(5, 0) == first_row_cell(path, 7));
  CHECK(log.dq(0, 0) == first_row_cell(path, 8));
  CHECK(log.tau_from_current);
  CHECK_FALSE(log.dq_differentiated);
  for (int j = 0; j < 6; ++j)
    CHECK(log.tau(j, 0) == ur10e_gains()(j) * first_row_cell(path, 14 + j));
  CHECK(log.dt_median == Approx(0.01).margin(5e-4));
  REQUIRE_FALSE(log.gaps.empty());
  for (const Gap& g : log.gaps) {
    CHECK(g.dt > kGapFactor * log.dt_median);
    CHECK(g.line == g.index + 1);  // no header, no comments: sample k is on line k+1
    CHECK(g.dt == log.t[g.index] - log.t[g.index - 1]);
  }
  CHECK(log.dt_max == Approx(0.016).margin(5e-4));
}

TEST_CASE(
    "real data: the UR10e log with junk rows is refused, then read with "
    "drop_invalid_rows or skip_rows",
    "[io][real]") {
  if (!test::shared_data_available()) {
    WARN("shared data folder " IDENT_SHARED_DATA " not found: skipped");
    return;
  }
  // ur-19_09_27-11_32_02.csv (19 columns): data rows 2-20 are uninitialised memory printed as
  // numbers (q = 253.0, 1e+184, 0, ...), with a plausible time column; the recording goes on at
  // line 21 with the robot at rest (q = 0, -pi/2, 0, -pi/2, 0, 0), line 1 is a sample near it.
  const ColumnMap map = load_column_map(test::shared_path("ur10e/ur10e.columns.yaml"));
  LogOptions opts;
  opts.n_joints = 6;
  opts.columns = &map;
  opts.current_gain = ur10e_gains();
  const std::string path = test::shared_path("ur10e/identification/ur-19_09_27-11_32_02.csv");
  CHECK_THROWS_MATCHES(
      read_log(path, opts), InputError,
      Catch::Message(path + ":2:7: q1 (field 2) = 253 is not plausible (|q| > 100 rad): the row "
                            "looks like junk; drop_invalid_rows (--drop-invalid-rows) drops such "
                            "rows"));
  // Some junk rows hold plausible numbers (line 15: all zeros; line 13: q1 = -pi/2, others 0):
  // only the position-jump check, with the URDF's velocity limits, finds them.
  LogOptions drop = opts;
  drop.drop_invalid_rows = true;
  drop.velocity_limit = ur10e_velocity_limits();
  const Log log = read_log(path, drop);
  REQUIRE(log.dropped_rows.size() == 19);
  for (std::size_t i = 0; i < 19; ++i) CHECK(log.dropped_rows[i].line == i + 2);
  CHECK(log.n_samples() == content_lines(path) - 19);
  CHECK(log.t[0] == 0.511);
  CHECK(log.t[1] == 0.727);
  check_plausible_ur10e(log);

  opts.skip_rows = 20;
  const Log skipped = read_log(path, opts);
  CHECK(skipped.skipped_rows == 20);
  CHECK(skipped.n_samples() == content_lines(path) - 20);
  CHECK(skipped.t.front() == 0.727);
  CHECK(strictly_increasing(skipped.t));
  for (Eigen::Index k = 0; k < skipped.q.cols(); ++k) {
    CHECK(skipped.q.col(k) == log.q.col(k + 1));
  }
}

TEST_CASE("real data: every UR10e log reads with drop_invalid_rows, as it is", "[io][real]") {
  if (!test::shared_data_available()) {
    WARN("shared data folder " IDENT_SHARED_DATA " not found: skipped");
    return;
  }
  const ColumnMap map = load_column_map(test::shared_path("ur10e/ur10e.columns.yaml"));
  LogOptions opts;
  opts.n_joints = 6;
  opts.columns = &map;
  opts.current_gain = ur10e_gains();
  opts.drop_invalid_rows = true;
  opts.velocity_limit = ur10e_velocity_limits();
  std::size_t logs = 0;
  std::size_t dropped = 0;
  for (const char* folder : {"identification", "validation", "jointwise", "payload_known"}) {
    for (const auto& entry :
         std::filesystem::directory_iterator(test::shared_path(std::string("ur10e/") + folder))) {
      if (entry.path().extension() != ".csv") continue;
      const std::string path = entry.path().string();
      INFO(path);
      const Log log = read_log(path, opts);
      ++logs;
      // Every content line is a kept sample or a listed drop.
      CHECK(log.n_samples() + log.dropped_rows.size() == content_lines(path));
      check_plausible_ur10e(log);
      // Only the junk rows of ur-19_09_27-11_32_02.csv (the previous test) and incomplete last
      // lines are dropped.
      const bool junk_file = entry.path().filename() == "ur-19_09_27-11_32_02.csv";
      for (const DroppedRow& r : log.dropped_rows) {
        CHECK((junk_file || r.reason == DropReason::kIncomplete));
      }
      dropped += log.dropped_rows.size();
    }
  }
  CHECK(logs == 35);  // the data README's files: 17 + 11 + 6 + 1
  CHECK(dropped >= 19);
}

TEST_CASE("real data: Kinova Gen3 log with header and scaled time", "[io][real]") {
  if (!test::shared_data_available()) {
    WARN("shared data folder " IDENT_SHARED_DATA " not found: skipped");
    return;
  }
  const ColumnMap map = load_column_map(test::shared_path("kinova_gen3/gen3.columns.yaml"));
  CHECK(map.header);
  LogOptions opts;
  opts.n_joints = 7;
  opts.columns = &map;
  const std::string path =
      test::shared_path("kinova_gen3/data/kinova/identification_data/Trajectory1.csv");
  const Log log = read_log(path, opts);
  CHECK(log.n_samples() == content_lines(path) - 1);  // minus the header
  CHECK(strictly_increasing(log.t));
  CHECK(log.t[0] == 0.0);
  CHECK(log.t[1] == 0.001);  // Time is a 1 kHz sample index, scale 0.001
  CHECK(log.dt_median == Approx(0.001));
  CHECK(log.gaps.empty());
  CHECK_FALSE(log.tau_from_current);  // TorqueCur<j> is already a joint torque
  CHECK(log.q(0, 0) == -1.57077);
  CHECK(log.tau(0, 0) == 1.7669);

  // This one has '-nan' in two ignored columns (PositionCmptd2/3 at line 4723): not read, no error.
  const std::string nan_file =
      test::shared_path("kinova_gen3/data/kinova/validation_data/opti_traj_testing1.csv");
  const Log v = read_log(nan_file, opts);
  CHECK(v.n_samples() == content_lines(nan_file) - 1);
  CHECK(v.dropped_rows.empty());
}

TEST_CASE("real data: Panda log in the contract's own format", "[io][real]") {
  if (!test::shared_data_available()) {
    WARN("shared data folder " IDENT_SHARED_DATA " not found: skipped");
    return;
  }
  const std::string path = test::shared_path("panda/panda_exciting_traj_1.csv");
  LogOptions opts;
  opts.n_joints = 7;
  const Log log = read_log(path, opts);
  CHECK(log.n_samples() == content_lines(path) - 1);
  CHECK(log.n_samples() == 20544);  // as the data README says
  CHECK(strictly_increasing(log.t));
  CHECK(log.comments.size() == 2);
  CHECK(log.comments[1].rfind("tau<j> = measured joint torque", 0) == 0);
  CHECK(log.dt_median == Approx(0.001).margin(1e-6));
  CHECK_FALSE(log.gaps.empty());  // steps up to 8.8 ms
  CHECK(log.dt_max > 0.008);
  CHECK_FALSE(log.dq_differentiated);

  // The Panda log read as 6 joints names the extra joint.
  opts.n_joints = 6;
  CHECK_THROWS_MATCHES(read_log(path, opts), InputError,
                       Catch::Message(path + ":3:21: column 'q7' (field 8) is for joint 7, but the "
                                             "robot has 6 joints"));
}

TEST_CASE("real data: Kinova Gen3 joint temperatures through a column map", "[io][real]") {
  if (!test::shared_data_available()) {
    WARN("shared data folder " IDENT_SHARED_DATA " not found: skipped");
    return;
  }
  // tests/io/gen3_temperature.columns.yaml: the data's gen3.columns.yaml plus Temp1..7.
  const ColumnMap map =
      load_column_map(test::source_path("tests/io/gen3_temperature.columns.yaml"));
  LogOptions opts;
  opts.n_joints = 7;
  opts.columns = &map;
  const std::string path =
      test::shared_path("kinova_gen3/data/kinova/identification_data/Trajectory1.csv");
  const Log log = read_log(path, opts);
  REQUIRE(log.has_temperature);
  CHECK(log.temperature.cols() == static_cast<Eigen::Index>(log.n_samples()));
  // Temp1..7 are fields 37..43 (Time, Position1..7, Velocity1..7, Torque1..7, TorqueSm1..7,
  // TorqueCur1..7 before them).
  std::ifstream in(path);
  std::string header;
  std::string row;
  std::getline(in, header);
  std::getline(in, row);
  const char* p = row.c_str();
  for (int f = 1; f < 37; ++f) p = std::strchr(p, ',') + 1;
  for (int j = 0; j < 7; ++j) {
    CHECK(log.temperature(j, 0) == std::strtod(p, nullptr));
    p = std::strchr(p, ',') + 1;
  }
  // Plausible joint temperatures for an arm in a lab, °C.
  CHECK(log.temperature.minCoeff() > 15.0);
  CHECK(log.temperature.maxCoeff() < 60.0);
  // The rest reads as with the data's own map.
  CHECK(log.q(0, 0) == -1.57077);
  CHECK(log.tau(0, 0) == 1.7669);
}
