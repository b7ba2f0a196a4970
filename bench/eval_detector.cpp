// Runtime detector on simulated runs with known contacts, and on real UR10e logs without any
// (not a timed benchmark):   build/bench/ident_eval_detector   -> docs/detector.md
// Seeds differ from the shipped datasets'.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "ident/fit/friction_fit.hpp"
#include "ident/io/column_map.hpp"
#include "ident/io/log_reader.hpp"
#include "ident/runtime/detector_config.hpp"
#include "ident/sim/simulator.hpp"

using namespace ident;
using namespace ident::runtime;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

sim::SimResult simulate(const RobotModel& m, sim::Excitation e, double duration, std::uint64_t seed,
                        int pulses, double force) {
  sim::SimOptions o;
  o.excitation = e;
  o.duration = duration;
  o.seed = seed;
  o.random_pulses = pulses;
  o.random_pulse_force = force;
  o.truth_columns = true;
  return sim::simulate(m, o);
}

struct Score {
  int contacts = 0, detectable = 0, detected = 0, isolated_exact = 0, isolated_bound = 0,
      false_alarms = 0;
  std::vector<double> delay_touch, delay_cross;
};

Score score(Detector& det, const sim::SimResult& run, const Thresholds& th) {
  const ReplayResult r = replay(det, run.log, 0.2);
  Score s;
  for (const auto& c : run.contacts) {
    ++s.contacts;
    // When the true contact torque first exceeds a threshold (the detector's own lag is measured
    // from there).
    double t_cross = std::nan("");
    for (std::size_t k = 0; k < run.log.n_samples(); ++k) {
      if (run.log.t[k] < c.onset || run.log.t[k] > c.end) continue;
      const auto col = static_cast<Eigen::Index>(k);
      if ((run.tau_c.col(col).cwiseAbs().array() > th.moving.array()).any()) {
        t_cross = run.log.t[k];
        break;
      }
    }
    if (!std::isnan(t_cross)) ++s.detectable;
    const DetectionEvent* hit = nullptr;
    for (const auto& e : r.events)
      if (!hit && e.t_detect >= c.onset && e.t_detect <= c.end + 0.05) hit = &e;
    if (!hit) continue;
    ++s.detected;
    s.isolated_exact += hit->joint == c.body ? 1 : 0;
    s.isolated_bound += hit->joint <= c.body ? 1 : 0;
    s.delay_touch.push_back(hit->t_detect - c.onset);
    if (!std::isnan(t_cross)) s.delay_cross.push_back(hit->t_detect - t_cross);
  }
  for (const auto& e : r.events) {
    bool explained = false;
    for (const auto& c : run.contacts)
      explained = explained || (e.t_detect >= c.onset && e.t_detect <= c.end + 0.3);
    s.false_alarms += explained ? 0 : 1;
  }
  return s;
}

void print(const char* label, const Score& s) {
  std::printf(
      "  %-28s contacts %3d  torque over threshold %3d  detected %3d  isolation exact %3d, "
      "on-or-before %3d  "
      "delay from touch median %5.1f ms, from threshold crossing median %5.1f ms  false alarms "
      "%d\n",
      label, s.contacts, s.detectable, s.detected, s.isolated_exact, s.isolated_bound,
      1e3 * median(s.delay_touch), 1e3 * median(s.delay_cross), s.false_alarms);
}

void print_th(const char* label, const Thresholds& th) {
  std::printf("  %-28s rest", label);
  for (Eigen::Index j = 0; j < th.rest.size(); ++j) std::printf(" %6.2f", th.rest[j]);
  std::printf("   moving");
  for (Eigen::Index j = 0; j < th.moving.size(); ++j) std::printf(" %6.2f", th.moving[j]);
  std::printf("  N·m\n");
}

}  // namespace

int main() {
  const RobotModel model =
      RobotModel::load(std::string(IDENT_SOURCE_DIR) + "/models/ur10e/robot.yaml");
  const int n = model.dof();
  std::printf(
      "UR10e-class arm, 1 kHz, default sensors; friction identified on a 60 s friction run (seed "
      "301)\n");
  const auto friction_run = simulate(model, sim::Excitation::kFriction, 60, 301, 0, 0);
  FrictionFitOptions fo;
  fo.model = FrictionModelType::kOdd;
  const FrictionFitResult fit = fit_friction(model, {friction_run.log}, fo);
  const FrictionSet identified = friction_set(fit.file);
  FrictionSet none = identified;
  for (auto& j : none.joints) j = JointFrictionParameters{};

  const auto calibration = simulate(model, sim::Excitation::kCollision, 120, 302, 0, 0);
  const auto quiet = simulate(model, sim::Excitation::kCollision, 600, 303, 0, 0);
  // The observer gain trades delay for noise; the detector's K need not be the fit's.
  for (const double K : {25.0, 100.0, 250.0}) {
    DetectorConfig c;
    c.observer_gain = Eigen::VectorXd::Constant(1, K);
    c.thresholds = auto_thresholds(model, identified, c, {calibration.log}, 1.5, 0.02);
    Detector dq(model, identified, c);
    const std::size_t fa = replay(dq, quiet.log, 0.2).events.size();
    const auto h = simulate(model, sim::Excitation::kCollision, 120, 344, 24, 40);
    Detector dh(model, identified, c);
    char label[64];
    std::snprintf(label, sizeof label, "K = %.0f, 40 N", K);
    print_th(label, c.thresholds);
    Score s = score(dh, h, c.thresholds);
    s.false_alarms += static_cast<int>(fa);
    print(label, s);
  }
  DetectorConfig cfg = detector_config(fit.file);
  Eigen::VectorXd mr, mm;
  cfg.thresholds = auto_thresholds(model, identified, cfg, {calibration.log}, 1.5, 0.02, &mr, &mm);
  print_th("auto thresholds (x1.5, 2 %)", cfg.thresholds);

  {
    Detector det(model, identified, cfg);
    const ReplayResult r = replay(det, quiet.log, 0.2);
    std::printf("  collision-free run: %.0f s, %zu false alarms\n", quiet.log.t.back(),
                r.events.size());
  }
  std::printf(
      " contact pulses (half-sine 50-300 ms, random links 2-6, random direction, force +-30 %%), "
      "120 s each:\n");
  for (const double force : {20.0, 40.0, 80.0}) {
    const auto hits = simulate(model, sim::Excitation::kCollision, 120,
                               304 + static_cast<std::uint64_t>(force), 24, force);
    Detector det(model, identified, cfg);
    char label[64];
    std::snprintf(label, sizeof label, "%.0f N pulses", force);
    print(label, score(det, hits, cfg.thresholds));
  }

  std::printf(
      " the friction model's worth: lowest false-alarm-free thresholds on the calibration run "
      "(margin 1, no floor)\n");
  DetectorConfig tight = cfg;
  tight.thresholds = auto_thresholds(model, identified, cfg, {calibration.log}, 1.0, 0.0);
  DetectorConfig bare = cfg;
  bare.thresholds = auto_thresholds(model, none, cfg, {calibration.log}, 1.0, 0.0);
  print_th("identified friction", tight.thresholds);
  print_th("no friction model", bare.thresholds);
  std::printf("  ratio (no model / identified), moving:");
  for (int j = 0; j < n; ++j)
    std::printf(" %.1f", bare.thresholds.moving[j] / tight.thresholds.moving[j]);
  std::printf("\n");
  const auto hits = simulate(model, sim::Excitation::kCollision, 120, 399, 24, 60);
  {
    Detector a(model, identified, tight), b(model, none, bare);
    print("60 N, identified friction", score(a, hits, tight.thresholds));
    print("60 N, no friction model", score(b, hits, bare.thresholds));
  }

  // Real data: UR10e logs without collisions (../shared/data).
  const std::string shared = IDENT_SHARED_DATA;
  if (std::filesystem::is_directory(shared + "/ur10e")) {
    const RobotModel ur = RobotModel::load(shared + "/ur10e/ur10e.robot.yaml");
    const ColumnMap map = load_column_map(shared + "/ur10e/ur10e.columns.yaml");
    LogOptions lo;
    lo.n_joints = ur.dof();
    lo.current_gain = ur.current_gains();
    lo.columns = &map;
    std::vector<Log> ident_logs, valid_logs;
    for (const auto& e : std::filesystem::directory_iterator(shared + "/ur10e/identification")) {
      const std::string p = e.path().string();
      if (p.find("harm") == std::string::npos) continue;  // the Fourier logs
      ident_logs.push_back(read_log(p, lo));
    }
    for (const auto& e : std::filesystem::directory_iterator(shared + "/ur10e/validation"))
      valid_logs.push_back(read_log(e.path().string(), lo));
    std::sort(ident_logs.begin(), ident_logs.end(),
              [](const Log& a, const Log& b) { return a.path < b.path; });
    std::sort(valid_logs.begin(), valid_logs.end(),
              [](const Log& a, const Log& b) { return a.path < b.path; });
    const FrictionFitResult rf = fit_friction(ur, ident_logs, fo);
    const FrictionSet f = friction_set(rf.file);
    DetectorConfig c = detector_config(rf.file);
    c.thresholds = auto_thresholds(ur, f, c, ident_logs, 1.5, 0.02);
    print_th("real UR10e auto thresholds", c.thresholds);
    Detector det(ur, f, c);
    double minutes = 0.0;
    std::size_t alarms = 0;
    for (const Log& l : valid_logs) {
      const ReplayResult r = replay(det, l, 0.2);
      minutes += (l.t.back() - l.t.front()) / 60.0;
      alarms += r.events.size();
      std::printf("    %s: %.1f s, %zu alarms\n", std::filesystem::path(l.path).filename().c_str(),
                  l.t.back() - l.t.front(), r.events.size());
    }
    std::printf(
        "  real UR10e validation logs: %.1f min, %zu false alarms (%zu identification logs "
        "fitted)\n",
        minutes, alarms, ident_logs.size());
  } else {
    std::printf("  (../shared/data absent: real-data check skipped)\n");
  }
  return 0;
}
