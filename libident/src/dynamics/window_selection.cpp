// The velocity window of the dynamics fit, chosen by cross-validation over time (dynamics_fit.hpp).

#include <algorithm>
#include <cmath>
#include <limits>

#include "ident/core/error.hpp"
#include "ident/dynamics/dynamics_fit.hpp"

namespace ident {

namespace {

/// Mean log rms over the joints with rows: the log of the geometric-mean rms. Each joint counts
/// alike whatever its torque scale, and one joint that no window predicts well (a direction a
/// half-log does not excite) shifts every candidate's score alike instead of deciding it.
double fold_score(const std::vector<JointPrediction>& p) {
  double sum = 0.0;
  int count = 0;
  for (const JointPrediction& j : p) {
    if (j.rows == 0 || !(j.rms > 0.0) || !std::isfinite(j.rms)) continue;
    sum += std::log(j.rms);
    ++count;
  }
  return count ? sum / count : std::numeric_limits<double>::infinity();
}

}  // namespace

double shortest_window_within(const std::vector<double>& windows, const std::vector<double>& scores,
                              double tolerance) {
  const double best = *std::min_element(scores.begin(), scores.end());
  double shortest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < windows.size(); ++i)
    if (std::isfinite(scores[i]) && scores[i] <= best * (1.0 + tolerance))
      shortest = std::min(shortest, windows[i]);
  return shortest;
}

VelocityWindowChoice choose_velocity_window(const RobotModel& model, const std::vector<Log>& logs,
                                            const DynamicsFitOptions& options,
                                            const std::vector<double>& candidates,
                                            int fold_iterations) {
  // Fold k leaves out half k of every log: [t_first, t_mid) or [t_mid, t_last].
  std::vector<TimeSegment> halves[2];
  for (std::size_t li = 0; li < logs.size(); ++li) {
    const std::vector<double>& t = logs[li].t;
    if (t.empty()) continue;
    const double mid = 0.5 * (t.front() + t.back());
    const double pad = 1.0 + (t.back() - t.front());
    halves[0].push_back({static_cast<int>(li), t.front() - pad, mid});
    halves[1].push_back({static_cast<int>(li), mid, t.back() + pad});
  }
  VelocityWindowChoice c;
  double best = std::numeric_limits<double>::infinity();
  for (const double w : candidates) {  // score: log geometric-mean rms, mean of both folds
    DynamicsFitOptions o = options;
    o.velocity_window = w;
    o.max_iterations = std::min(o.max_iterations, fold_iterations);
    double score = 0.0;
    for (int k = 0; k < 2 && std::isfinite(score); ++k) {
      // Fit without half k (and without what the user excluded); predict half k alone.
      o.exclude = options.exclude;
      o.exclude.insert(o.exclude.end(), halves[k].begin(), halves[k].end());
      std::vector<TimeSegment> test = options.exclude;
      test.insert(test.end(), halves[1 - k].begin(), halves[1 - k].end());
      try {
        const DynamicsFitResult fit = fit_dynamics(model, logs, o);
        score += 0.5 * fold_score(predict_dynamics(model, logs, fit.corrected, o, fit.slip_speed,
                                                   nullptr, test));
      } catch (const InputError&) {
        score = std::numeric_limits<double>::infinity();
      }
    }
    c.tried.push_back(w);
    c.score.push_back(std::exp(score));
    best = std::min(best, score);
  }
  if (!std::isfinite(best))
    throw InputError("velocity window: no candidate could be fitted on both halves of the logs");
  c.window = shortest_window_within(c.tried, c.score, kWindowTolerance);
  return c;
}

}  // namespace ident
