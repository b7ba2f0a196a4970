// Where the calibration residual peaks come from: replays each log through the detector (no
// thresholds) and prints, per joint, the largest |tau_ext| of every log at rest and moving with
// its time, the time to the log's ends, |dq|, the largest velocity step in the 0.15 s before it,
// and whether the calibration screen (runtime/detector_config.hpp, calibration_exclusions) leaves
// it out. IDENT_COUNTED=1: the largest of the kept samples instead; IDENT_SAMPLES, IDENT_DUMP
// below.
//   ident_calibration_peaks ROBOT FRICTION COLUMNS|- LOG...   (docs/detector.md, real UR10e)

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/model/robot_model.hpp"
#include "ident/observe/friction_yaml.hpp"
#include "ident/runtime/detector_config.hpp"

int main(int argc, char** argv) {
  using namespace ident;
  if (argc < 5) {
    fmt::print(stderr, "usage: {} ROBOT FRICTION COLUMNS LOG...\n", argv[0]);
    return 2;
  }
  const RobotModel model = RobotModel::load(argv[1]);
  const FrictionFile ff = read_friction_yaml(argv[2]);
  const bool mapped = std::string(argv[3]) != "-";  // "-": the log's own header names
  const ColumnMap map = mapped ? load_column_map(argv[3]) : ColumnMap{};
  LogOptions lo;
  lo.n_joints = model.dof();
  lo.current_gain = model.current_gains();
  lo.allow_nan = true;
  lo.drop_invalid_rows = true;
  lo.columns = mapped ? &map : nullptr;
  lo.velocity_limit = Eigen::VectorXd::Constant(model.dof(), NAN);
  for (int j = 0; j < model.dof(); ++j) {
    const auto& v = model.bodies()[static_cast<std::size_t>(j)].velocity_limit;
    if (v) lo.velocity_limit(j) = *v;
  }
  runtime::DetectorConfig cfg = runtime::detector_config(ff);
  const int n = model.dof();
  cfg.thresholds = {Eigen::VectorXd::Constant(n, 1e300), Eigen::VectorXd::Constant(n, 1e300),
                    Eigen::VectorXd::Zero(n)};
  const runtime::FrictionSet fs = runtime::friction_set(ff);
  runtime::Detector det(model, fs, cfg);
  const runtime::CalibrationScreen screen;
  // IDENT_COUNTED=1: the largest among the samples the screen keeps.
  const bool counted_only = std::getenv("IDENT_COUNTED") != nullptr;
  fmt::print("{:>2} {:<34} {:>4} {:>8} {:>9} {:>7} {:>7} {:>7} {:>8} {}\n", "j", "log", "mode",
             "|ext|", "t", "from0", "toEnd", "|dq|", "step", "excluded");
  for (int a = 4; a < argc; ++a) {
    const Log log = read_log(argv[a], lo);
    const runtime::ReplayResult r = runtime::replay(det, log, 0.0);
    const runtime::Exclusions ex =
        runtime::calibration_exclusions(log, r, cfg.observer_gain, screen);
    std::string name = argv[a];
    name = name.substr(name.find_last_of('/') + 1);
    const std::size_t N = log.n_samples();
    for (int j = 0; j < std::min(n, 3); ++j) {
      for (int rest = 1; rest >= 0; --rest) {
        double best = -1;
        std::size_t kb = 0;
        for (std::size_t k = 1; k < N; ++k) {
          const auto c = static_cast<Eigen::Index>(k);
          if (!r.valid[k] || r.at_rest(j, c) != rest) continue;
          if (counted_only && ex.reason[k] != runtime::ExclusionReason::kNone) continue;
          const double x = std::abs(r.tau_ext(j, c));
          if (x > best) best = x, kb = k;
        }
        if (best < 0) continue;
        const auto c = static_cast<Eigen::Index>(kb);
        // The largest velocity step of this joint in the 0.15 s up to the peak.
        double step = 0.0;
        for (std::size_t k = kb; k > 0 && log.t[kb] - log.t[k] <= 0.15; --k) {
          const auto ck = static_cast<Eigen::Index>(k);
          step = std::max(step, std::abs(log.dq(j, ck) - log.dq(j, ck - 1)));
        }
        fmt::print("{:>2} {:<34} {:>4} {:>8.2f} {:>9.3f} {:>7.2f} {:>7.2f} {:>7.3f} {:>8.3f} {}\n",
                   j + 1, name, rest ? "rest" : "mov", best, log.t[kb], log.t[kb] - log.t[0],
                   log.t[N - 1] - log.t[kb], std::abs(log.dq(j, c)), step,
                   runtime::to_string(ex.reason[kb]));
      }
    }
    fmt::print("   {}: {}\n", name, runtime::summary(ex));
    // IDENT_SAMPLES=file: every counted sample appended as "joint |dq| |tau_ext| rest".
    if (const char* f = std::getenv("IDENT_SAMPLES")) {
      if (FILE* out = std::fopen(f, "a")) {
        for (std::size_t k = 0; k < N; ++k) {
          if (ex.reason[k] != runtime::ExclusionReason::kNone) continue;
          const auto c = static_cast<Eigen::Index>(k);
          for (int j = 0; j < n; ++j)
            fmt::print(out, "{} {:.4f} {:.4f} {}\n", j + 1, std::abs(log.dq(j, c)),
                       std::abs(r.tau_ext(j, c)), static_cast<int>(r.at_rest(j, c)));
        }
        std::fclose(out);
      }
    }
    // IDENT_DUMP="t0 t1": every sample in [t0, t1] (t, then dq, tau_ext, at_rest of joints 1-3).
    if (const char* d = std::getenv("IDENT_DUMP")) {
      double t0 = 0, t1 = 0;
      if (std::sscanf(d, "%lf %lf", &t0, &t1) == 2) {
        for (std::size_t k = 0; k < N; ++k) {
          if (log.t[k] < t0 || log.t[k] > t1) continue;
          const auto c = static_cast<Eigen::Index>(k);
          fmt::print("{:.3f}", log.t[k]);
          for (int j = 0; j < std::min(n, 3); ++j)
            fmt::print("  {:8.4f} {:8.2f} {:8.2f} {}", log.dq(j, c), log.tau(j, c), r.tau_ext(j, c),
                       static_cast<int>(r.at_rest(j, c)));
          fmt::print("  {}\n", runtime::to_string(ex.reason[k]));
        }
      }
    }
  }
  return 0;
}
