#include "ident/runtime/detector_config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "ident/core/atomic_file.hpp"
#include "ident/core/error.hpp"
#include "ident/core/parallel.hpp"
#include "ident/model/dynamics.hpp"
#include "yaml/strict_yaml.hpp"

namespace ident::runtime {
namespace {

/// A list of n numbers, positive (> 0) or non-negative.
Eigen::VectorXd per_joint(const yaml::Node& n, int size, bool positive) {
  const Eigen::VectorXd v = n.as_vector(static_cast<std::size_t>(size), " (one per joint)");
  for (int i = 0; i < size; ++i) {
    if (positive ? !(v[i] > 0.0) : v[i] < 0.0) {
      n.at(static_cast<std::size_t>(i))
          .fail(positive ? "must be positive" : "must be non-negative");
    }
  }
  return v;
}

}  // namespace

std::string format_detector_yaml(const DetectorFile& file) {
  using yaml::list;
  using yaml::number;
  const DetectorConfig& c = file.config;
  const Thresholds& th = c.thresholds;
  std::string y = "format: ident-detector/1\n";
  y += fmt::format("mode: {}\n",
                   c.mode == DetectorMode::kJointTorque ? "joint_torque" : "motor_torque");
  y += "observer_gain: " + list(c.observer_gain) + "\n";
  if (c.discretization != Discretization::kExact)
    y += fmt::format("discretization: {}\n", to_string(c.discretization));
  y += "thresholds:\n";
  y += "  rest: " + list(th.rest) + "\n";
  y += "  moving: " + list(th.moving) + "\n";
  y += "  slope: " + list(th.slope.size() ? th.slope : Eigen::VectorXd::Zero(th.moving.size())) +
       "\n";
  if (c.rest_settle >= 0.0) y += "  rest_settle: " + number(c.rest_settle) + "\n";
  y += "max_step: " + number(c.max_step) + "\nquiet_time: " + number(file.quiet_time) + "\n";
  const DetectorConfig defaults;
  const bool plausibility = c.velocity_limit.size() != 0 || c.drive_limit.size() != 0 ||
                            c.velocity_margin != defaults.velocity_margin ||
                            c.position_slack != defaults.position_slack;
  if (plausibility) {
    y += "plausibility:\n";
    if (c.velocity_limit.size() != 0) y += "  velocity_limit: " + list(c.velocity_limit) + "\n";
    y += "  velocity_margin: " + number(c.velocity_margin) + "\n";
    y += "  position_slack: " + number(c.position_slack) + "\n";
    if (c.drive_limit.size() != 0) y += "  drive_limit: " + list(c.drive_limit) + "\n";
  }
  if (!file.calibration_logs.empty()) {
    y += "calibration:\n  logs: " + list(file.calibration_logs) + "\n";
    y += "  margin: " + number(file.margin) + "\n";
    y += "  max_rest: " + list(file.max_rest) + "\n  max_moving: " + list(file.max_moving) + "\n";
  }
  return y;
}

void write_detector_yaml(const std::string& path, const DetectorFile& file,
                         const std::vector<std::string>& inputs) {
  write_file_atomically(path, format_detector_yaml(file), inputs);
}

DetectorFile read_detector_yaml(const std::string& path, int n) {
  const yaml::Node root = yaml::load_file(path, "ident-detector/1");
  if (!root.is_map()) root.fail("expected a mapping (format: ident-detector/1)");
  root.check_keys({"format", "mode", "observer_gain", "discretization", "thresholds", "max_step",
                   "quiet_time", "plausibility", "calibration"});
  const yaml::Node format = root.get("format");
  if (format.as_string() != "ident-detector/1") {
    format.fail("expected 'ident-detector/1', got '" + format.scalar() + "'");
  }
  DetectorFile f;
  if (const auto m = root.find("mode")) {
    const std::string mode = m->as_one_of({"motor_torque", "joint_torque"});
    f.config.mode =
        mode == "joint_torque" ? DetectorMode::kJointTorque : DetectorMode::kMotorTorque;
  }
  if (const auto g = root.find("observer_gain")) {
    // One gain for every joint (DetectorConfig's default, size 1) or one per joint.
    f.config.observer_gain = per_joint(*g, g->is_sequence() && g->size() == 1 ? 1 : n, true);
  }
  if (const auto d = root.find("discretization")) {
    f.config.discretization = d->as_one_of({"exact", "euler"}) == "euler" ? Discretization::kEuler
                                                                          : Discretization::kExact;
  }
  const yaml::Node th = root.get("thresholds");
  if (!th.is_map()) th.fail("expected a mapping {rest, moving, slope, rest_settle}");
  th.check_keys({"rest", "moving", "slope", "rest_settle"});
  f.config.thresholds.rest = per_joint(th.get("rest"), n, true);
  f.config.thresholds.moving = per_joint(th.get("moving"), n, true);
  const auto slope = th.find("slope");
  f.config.thresholds.slope = slope ? per_joint(*slope, n, false) : Eigen::VectorXd::Zero(n);
  if (const auto s = th.find("rest_settle")) {
    f.config.rest_settle = s->as_finite();
    if (f.config.rest_settle < 0.0) s->fail("must be non-negative (s; omit it for 3/K)");
  }
  if (const auto s = root.find("max_step")) {
    f.config.max_step = s->as_finite();
    if (!(f.config.max_step > 0.0)) s->fail("must be positive (s)");
  }
  if (const auto p = root.find("plausibility")) {
    if (!p->is_map()) {
      p->fail("expected a mapping {velocity_limit, velocity_margin, position_slack, drive_limit}");
    }
    p->check_keys({"velocity_limit", "velocity_margin", "position_slack", "drive_limit"});
    if (const auto v = p->find("velocity_limit")) f.config.velocity_limit = per_joint(*v, n, true);
    if (const auto m = p->find("velocity_margin")) {
      f.config.velocity_margin = m->as_finite();
      const double x = f.config.velocity_margin;
      if (x != 0.0 && !(x >= 1.0)) m->fail("must be >= 1 (or 0: no velocity or position check)");
    }
    if (const auto s = p->find("position_slack")) {
      f.config.position_slack = s->as_finite();
      if (f.config.position_slack < 0.0) s->fail("must be non-negative (rad)");
    }
    if (const auto d = p->find("drive_limit")) f.config.drive_limit = per_joint(*d, n, true);
  }
  if (const auto q = root.find("quiet_time")) f.quiet_time = q->as_finite();
  if (const auto c = root.find("calibration")) {
    if (!c->is_map()) c->fail("expected a mapping {logs, margin, max_rest, max_moving}");
    c->check_keys({"logs", "margin", "max_rest", "max_moving"});
    if (const auto l = c->find("logs")) f.calibration_logs = l->as_strings();
    if (const auto m = c->find("margin")) f.margin = m->as_finite();
    if (const auto r = c->find("max_rest")) f.max_rest = per_joint(*r, n, false);
    if (const auto m = c->find("max_moving")) f.max_moving = per_joint(*m, n, false);
  }
  return f;
}

ReplayResult replay(Detector& det, const Log& log, double quiet_time) {
  if (log.n_joints != det.dof())
    throw_size_mismatch("replay: log joints", static_cast<std::size_t>(det.dof()),
                        static_cast<std::size_t>(log.n_joints));
  const int n = det.dof();
  const auto N = static_cast<Eigen::Index>(log.n_samples());
  ReplayResult r;
  r.tau_ext = Eigen::MatrixXd::Zero(n, N);
  r.threshold = Eigen::MatrixXd::Zero(n, N);
  r.collision.assign(log.n_samples(), 0);
  r.max_rest = Eigen::VectorXd::Zero(n);
  r.max_moving = Eigen::VectorXd::Zero(n);
  r.at_rest.setZero(n, N);
  r.settled.setZero(n, N);
  r.valid.assign(log.n_samples(), 0);
  det.reset();
  double last_over = -1e300;
  const Eigen::MatrixXd& dq_des = log.has_dq_des ? log.dq_des : log.dq;
  const Eigen::MatrixXd& drive =
      det.config().mode == DetectorMode::kJointTorque ? log.tau_j : log.tau;
  for (Eigen::Index k = 0; k < N; ++k) {
    const double t = log.t[static_cast<std::size_t>(k)];
    const DetectorOutput& o =
        log.has_temperature
            ? det.update(t, log.q.col(k), log.dq.col(k), drive.col(k), dq_des.col(k),
                         log.temperature.col(k))
            : det.update(t, log.q.col(k), log.dq.col(k), drive.col(k), dq_des.col(k));
    if (o.faults != kFaultNone) ++r.faults;
    if (!o.valid) continue;
    r.valid[static_cast<std::size_t>(k)] = 1;
    r.at_rest.col(k) = o.at_rest;
    r.settled.col(k) = o.settled;
    r.tau_ext.col(k) = o.tau_ext;
    r.threshold.col(k) = o.threshold;
    for (int j = 0; j < n; ++j) {
      const double a = std::abs(o.tau_ext[j]);
      if (o.settled[j])
        r.max_rest[j] = std::max(r.max_rest[j], a);
      else
        r.max_moving[j] = std::max(r.max_moving[j], a);
    }
    if (o.collision) {
      r.collision[static_cast<std::size_t>(k)] = 1;
      const int j = std::max(o.isolated, 1) - 1;
      if (t - last_over > quiet_time) {
        r.events.push_back({t, o.isolated, o.tau_ext[j], o.threshold[j]});
      } else if (!r.events.empty() && o.isolated > r.events.back().joint) {
        // Isolation over the whole event: the highest joint that crosses its threshold before
        // the event goes quiet (the contact torque reaches the distal joints later or weaker).
        r.events.back().joint = o.isolated;
        r.events.back().residual = o.tau_ext[j];
        r.events.back().threshold = o.threshold[j];
      }
      last_over = t;
    }
  }
  return r;
}

DetectorConfig detector_config(const FrictionFile& file) {
  DetectorConfig c;
  c.mode = DetectorMode::kMotorTorque;
  if (file.observer_gain.size() != 0) c.observer_gain = file.observer_gain;
  c.discretization = file.discretization.value_or(Discretization::kExact);
  return c;
}

void check_same_observer(const DetectorConfig& config, const std::string& detector_path,
                         const FrictionFile& file, const std::string& friction_path) {
  const Discretization fitted = file.discretization.value_or(Discretization::kExact);
  if (config.discretization != fitted) {
    throw InputError(fmt::format(
        "{}: key 'discretization': {}, but {} was fitted with the {} observer step: a friction "
        "model is only valid with the observer it was fitted with",
        detector_path, to_string(config.discretization), friction_path, to_string(fitted)));
  }
}

Line fit_moving_bound(const std::vector<double>& s, const std::vector<double>& y, double s_mean,
                      MovingBound kind) {
  if (s.size() != y.size()) throw_size_mismatch("fit_moving_bound: y", s.size(), y.size());
  if (s.empty()) return {};
  if (kind == MovingBound::kConstant) return {*std::max_element(y.begin(), y.end()), 0.0};
  // Upper convex hull of the points (monotone chain over s ascending; for equal s the highest).
  std::vector<std::size_t> idx(s.size());
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
    return s[a] < s[b] || (s[a] == s[b] && y[a] > y[b]);
  });
  std::vector<std::pair<double, double>> hull;
  for (const std::size_t i : idx) {
    if (!hull.empty() && hull.back().first == s[i]) continue;  // a lower point at the same s
    while (hull.size() >= 2) {
      const auto& [x1, y1] = hull[hull.size() - 2];
      const auto& [x2, y2] = hull.back();
      // Drop the middle point when it lies on or below the chord from x1 to s[i].
      if ((y2 - y1) * (s[i] - x1) <= (y[i] - y1) * (x2 - x1))
        hull.pop_back();
      else
        break;
    }
    hull.emplace_back(s[i], y[i]);
  }
  // f(k) = max_i (y_i - k s_i) + k s_mean is convex and piecewise linear in k: its minimum over
  // k >= 0 is at k = 0 or at the slope of a hull edge. The max over the points is a hull vertex.
  const auto th0_of = [&](double k) {
    double m = -std::numeric_limits<double>::infinity();
    for (const auto& [x, v] : hull) m = std::max(m, v - k * x);
    return m;
  };
  Line best{th0_of(0.0), 0.0};
  double best_mean = best.th0;
  for (std::size_t i = 1; i < hull.size(); ++i) {
    const double k = (hull[i].second - hull[i - 1].second) / (hull[i].first - hull[i - 1].first);
    if (!(k > 0.0)) continue;
    const double th0 = th0_of(k);
    if (th0 + k * s_mean < best_mean) {
      best = {th0, k};
      best_mean = th0 + k * s_mean;
    }
  }
  return best;
}

Eigen::VectorXd threshold_floor(const RobotModel& model, double floor_fraction) {
  const int n = model.dof();
  Eigen::VectorXd floor(n);
  for (int j = 0; j < n; ++j) {
    const auto& lim = model.drives()[static_cast<std::size_t>(j)].torque_limit;
    floor[j] = lim ? floor_fraction * *lim : 0.5;
  }
  return floor;
}

namespace {

/// N·m: the smallest threshold written (detector.yaml's thresholds are positive), for a joint
/// whose residual is zero (at rest, inside the static friction) with `--floor 0`.
constexpr double kMinThreshold = 1e-3;

/// The floors per joint, never below kMinThreshold.
Eigen::VectorXd floors(const RobotModel& model, double floor_fraction) {
  return threshold_floor(model, floor_fraction).cwiseMax(kMinThreshold);
}

/// The smallest line over the points with th0 >= floor: the floor is one more point, at s = 0
/// (with k >= 0 the line is then at least the floor at every speed, and no higher than it
/// must be: raising th0 of the unfloored line would lift it over the whole speed range).
Line floored_line(std::vector<double> s, std::vector<double> y, double s_mean, double floor,
                  MovingBound bound) {
  s.push_back(0.0);
  y.push_back(floor);
  return fit_moving_bound(s, y, s_mean, bound);
}

}  // namespace

const char* to_string(ExclusionReason reason) {
  switch (reason) {
    case ExclusionReason::kNone:
      return "";
    case ExclusionReason::kNotValid:
      return "not valid";
    case ExclusionReason::kAfterRestart:
      return "after a restart";
    case ExclusionReason::kLogEdge:
      return "log edge";
    case ExclusionReason::kUnresolvedStop:
      return "unresolved stop";
  }
  return "?";
}

Exclusions& Exclusions::operator+=(const Exclusions& o) {
  reason.insert(reason.end(), o.reason.begin(), o.reason.end());
  counted += o.counted;
  not_valid += o.not_valid;
  after_restart += o.after_restart;
  log_edge += o.log_edge;
  unresolved_stop += o.unresolved_stop;
  stops += o.stops;
  return *this;
}

std::string summary(const Exclusions& e) {
  return fmt::format(
      "{} samples counted; left out: {} not valid, {} after a restart, {} at the log's ends, {} "
      "in {} unresolved stop(s)",
      e.counted, e.not_valid, e.after_restart, e.log_edge, e.unresolved_stop, e.stops);
}

namespace {

/// The q-quantile (ceil(q N)-th smallest) of `x`, reordered; 0 when empty.
double quantile_of(std::vector<double>& x, double q) {
  if (x.empty()) return 0.0;
  const double rank = std::ceil(q * static_cast<double>(x.size()));
  const auto k = static_cast<std::size_t>(std::clamp(rank, 1.0, static_cast<double>(x.size()))) - 1;
  std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(k), x.end());
  return x[k];
}

}  // namespace

std::vector<std::uint8_t> unresolved_stops(
    const Log& log, const Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic>& at_rest,
    double tail, const CalibrationScreen& o, std::size_t* stops) {
  return unresolved_stops(log, 0, static_cast<Eigen::Index>(log.n_samples()), at_rest, tail, o,
                          stops);
}

std::vector<std::uint8_t> unresolved_stops(
    const Log& log, Eigen::Index begin, Eigen::Index end,
    const Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic>& at_rest, double tail,
    const CalibrationScreen& o, std::size_t* stops) {
  if (begin < 0 || begin > end || end > static_cast<Eigen::Index>(log.n_samples()))
    throw std::invalid_argument(fmt::format(
        "unresolved_stops: samples [{}, {}) outside a log of {}", begin, end, log.n_samples()));
  const auto N = static_cast<std::size_t>(end - begin);
  const auto n = static_cast<int>(log.n_joints);
  if (at_rest.rows() != n || static_cast<std::size_t>(at_rest.cols()) != N)
    throw_size_mismatch("unresolved_stops: at_rest columns", N,
                        static_cast<std::size_t>(at_rest.cols()));
  // Indices: i from 0 in the range (at_rest, step, out), c = begin + i in the log.
  std::vector<std::uint8_t> step(N, 0), out(N, 0);
  if (stops) *stops = 0;
  if (!o.enabled || N < 2) return out;
  // The velocity step each joint's own motion makes: a quantile over its slipping samples. The
  // joints in parallel, one buffer of N values per chunk of joints (a chunk per thread).
  std::vector<double> limit(static_cast<std::size_t>(n));
  parallel_for(
      n,
      [&](std::ptrdiff_t b, std::ptrdiff_t e) {
        std::vector<double> steps;
        steps.reserve(N - 1);
        for (auto j = static_cast<Eigen::Index>(b); j < e; ++j) {
          steps.clear();
          for (Eigen::Index i = 1; i < static_cast<Eigen::Index>(N); ++i) {
            const Eigen::Index c = begin + i;
            const double d = std::abs(log.dq(j, c) - log.dq(j, c - 1));
            if (!at_rest(j, i) && std::isfinite(d)) steps.push_back(d);
          }
          limit[static_cast<std::size_t>(j)] =
              std::max(o.stop_ratio * quantile_of(steps, o.stop_quantile), o.stop_min);
        }
      },
      chunk_per_thread(n));
  // The steps (any joint), by ranges of samples.
  parallel_for(
      static_cast<std::ptrdiff_t>(N - 1),
      [&](std::ptrdiff_t b, std::ptrdiff_t e) {
        for (auto i = static_cast<Eigen::Index>(b) + 1; i <= e; ++i) {
          const Eigen::Index c = begin + i;
          for (int j = 0; j < n; ++j) {
            const double before = log.dq(j, c - 1), d = log.dq(j, c) - before;
            // A stop: the step brakes the joint, by at least half its speed (or reverses it).
            const bool brakes = d * (before < 0.0 ? -1.0 : 1.0) <= -0.5 * std::abs(before);
            if (std::abs(d) > limit[static_cast<std::size_t>(j)] && brakes) {
              step[static_cast<std::size_t>(i)] = 1;
              break;
            }
          }
        }
      },
      kSampleChunk);
  // Each step: the sample before it, the step and `tail` s after it.
  double last = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < N; ++i) {
    const double t = log.t[static_cast<std::size_t>(begin) + i];
    if (step[i] && !(i > 0 && step[i - 1]) && stops) ++*stops;
    if (step[i] || (i + 1 < N && step[i + 1])) last = t;
    if (t - last <= tail + 1e-9) out[i] = 1;  // 1 ns: the clock's rounding
  }
  return out;
}

Exclusions calibration_exclusions(const Log& log, const ReplayResult& r,
                                  const Eigen::VectorXd& gain, const CalibrationScreen& o) {
  const std::size_t N = log.n_samples();
  if (r.valid.size() != N) throw_size_mismatch("calibration_exclusions: replay", N, r.valid.size());
  Exclusions e;
  e.reason.assign(N, ExclusionReason::kNone);
  const double k_min = gain.size() ? gain.minCoeff() : 25.0;
  const double tail = o.stop_tail >= 0.0 ? o.stop_tail : 3.0 / k_min;
  const std::vector<std::uint8_t> stop = unresolved_stops(log, r.at_rest, tail, o, &e.stops);
  const double t0 = N ? log.t.front() : 0.0, t1 = N ? log.t.back() : 0.0;
  double last_invalid = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < N; ++k) {
    const double t = log.t[k];
    if (!r.valid[k]) last_invalid = t;
    ExclusionReason& why = e.reason[k];
    if (!r.valid[k])
      why = ExclusionReason::kNotValid;
    else if (o.enabled && t - last_invalid <= o.settle_time)
      why = ExclusionReason::kAfterRestart;
    else if (o.enabled && (t - t0 < o.edge_time || t1 - t < o.edge_time))
      why = ExclusionReason::kLogEdge;
    else if (stop[k])
      why = ExclusionReason::kUnresolvedStop;
    switch (why) {
      case ExclusionReason::kNone:
        ++e.counted;
        break;
      case ExclusionReason::kNotValid:
        ++e.not_valid;
        break;
      case ExclusionReason::kAfterRestart:
        ++e.after_restart;
        break;
      case ExclusionReason::kLogEdge:
        ++e.log_edge;
        break;
      case ExclusionReason::kUnresolvedStop:
        ++e.unresolved_stop;
        break;
    }
  }
  return e;
}

Thresholds auto_thresholds(const RobotModel& model, const FrictionSet& friction,
                           DetectorConfig config, const std::vector<Log>& logs, double margin,
                           double floor_fraction, Eigen::VectorXd* max_rest,
                           Eigen::VectorXd* max_moving, MovingBound bound,
                           const CalibrationScreen& screen, Exclusions* excluded) {
  const int n = model.dof();
  config.thresholds.rest = Eigen::VectorXd::Constant(n, 1e300);
  config.thresholds.moving = config.thresholds.rest;
  config.thresholds.slope = Eigen::VectorXd::Zero(n);
  Detector det(model, friction, config);
  Eigen::VectorXd mr = Eigen::VectorXd::Zero(n), mm = Eigen::VectorXd::Zero(n);
  // Per joint, the moving samples (|dq|, margin |tau_ext|) for the line.
  std::vector<std::vector<double>> speed(static_cast<std::size_t>(n)),
      residual(static_cast<std::size_t>(n));
  Exclusions all;
  for (const Log& log : logs) {
    const ReplayResult r = replay(det, log, 0.0);
    const Exclusions ex = calibration_exclusions(log, r, config.observer_gain, screen);
    for (std::size_t k = 0; k < log.n_samples(); ++k) {
      if (ex.reason[k] != ExclusionReason::kNone) continue;
      const auto c = static_cast<Eigen::Index>(k);
      for (int j = 0; j < n; ++j) {
        const double a = std::abs(r.tau_ext(j, c));
        if (r.settled(j, c)) {
          mr[j] = std::max(mr[j], a);
          continue;
        }
        mm[j] = std::max(mm[j], a);
        speed[static_cast<std::size_t>(j)].push_back(std::abs(log.dq(j, c)));
        residual[static_cast<std::size_t>(j)].push_back(margin * a);
      }
    }
    all += ex;
  }
  if (excluded) *excluded = std::move(all);
  if (max_rest) *max_rest = mr;
  if (max_moving) *max_moving = mm;
  Thresholds th;
  th.rest = margin * mr;
  th.moving = Eigen::VectorXd::Zero(n);
  th.slope = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd floor = floors(model, floor_fraction);
  th.rest = th.rest.cwiseMax(floor);
  for (int j = 0; j < n; ++j) {
    const auto& sj = speed[static_cast<std::size_t>(j)];
    const double mean =
        sj.empty() ? 0.0
                   : std::accumulate(sj.begin(), sj.end(), 0.0) / static_cast<double>(sj.size());
    const Line l = floored_line(sj, residual[static_cast<std::size_t>(j)], mean, floor[j], bound);
    th.moving[j] = l.th0;
    th.slope[j] = l.slope;
  }
  return th;
}

bool has_envelopes(const FrictionFile& file) {
  return !file.joints.empty() &&
         std::all_of(file.joints.begin(), file.joints.end(),
                     [](const JointFriction& j) { return j.envelope.has_value(); });
}

Thresholds envelope_thresholds(const RobotModel& model, const FrictionFile& file,
                               const std::string& path, double margin, double floor_fraction,
                               MovingBound bound) {
  const int n = model.dof();
  if (static_cast<int>(file.joints.size()) != n)
    throw InputError(
        fmt::format("{}: has {} joints, the robot has {}", path, file.joints.size(), n));
  Thresholds th;
  th.rest = Eigen::VectorXd::Zero(n);
  th.moving = Eigen::VectorXd::Zero(n);
  th.slope = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd floor = floors(model, floor_fraction);
  for (int j = 0; j < n; ++j) {
    const auto& e = file.joints[static_cast<std::size_t>(j)].envelope;
    if (!e) throw InputError(fmt::format("{}: joint {} has no residual envelope", path, j + 1));
    th.rest[j] = margin * e->rest;
    const double eps = j < file.velocity_deadband.size() ? file.velocity_deadband[j] : 0.0;
    std::vector<double> s, y;
    double weighted = 0.0, count = 0.0;
    for (Eigen::Index i = 0; i < e->speed.size(); ++i) {
      const std::size_t m = static_cast<std::size_t>(i) < e->moving_samples.size()
                                ? e->moving_samples[static_cast<std::size_t>(i)]
                                : 0;
      if (m == 0 || !std::isfinite(e->moving[i])) continue;
      const double lo = i == 0 ? eps : e->speed[i - 1];
      s.push_back(lo);
      y.push_back(margin * e->moving[i]);
      weighted += static_cast<double>(m) * 0.5 * (lo + e->speed[i]);
      count += static_cast<double>(m);
    }
    const Line l = floored_line(s, y, count > 0.0 ? weighted / count : 0.0, floor[j], bound);
    th.moving[j] = l.th0;
    th.slope[j] = l.slope;
  }
  th.rest = th.rest.cwiseMax(floor);
  return th;
}

double JointSensitivity::force(double th, bool best) const {
  const double lever = best ? lever_max : lever_median;
  return lever > 0.0 ? th / lever : std::numeric_limits<double>::infinity();
}

std::vector<JointSensitivity> detection_sensitivity(const RobotModel& model, const Thresholds& th,
                                                    const Log& log, double low_speed,
                                                    std::size_t max_poses) {
  const int n = model.dof();
  if (log.n_joints != n)
    throw_size_mismatch("detection_sensitivity: log joints", static_cast<std::size_t>(n),
                        static_cast<std::size_t>(log.n_joints));
  const std::size_t N = log.n_samples();
  const std::size_t poses = std::min(N, std::max<std::size_t>(max_poses, 1));
  std::vector<std::vector<double>> lever(static_cast<std::size_t>(n));
  DynamicsWorkspace ws(model);
  const Eigen::Vector3d tip = model.tip_offset().translation();  // tip origin, body n frame
  for (std::size_t p = 0; p < poses; ++p) {
    const std::size_t k = poses > 1 ? p * (N - 1) / (poses - 1) : 0;
    const auto q = log.q.col(static_cast<Eigen::Index>(k));
    if (!q.allFinite()) continue;
    compute_point_jacobian(model, ws, q, n, tip);
    for (int j = 0; j < n; ++j) {
      // Rounding leaves ~1e-16 m for a joint whose axis passes through the tip: no lever.
      const double l = ws.jacobian.block(0, j, 3, 1).norm();
      lever[static_cast<std::size_t>(j)].push_back(l > 1e-9 ? l : 0.0);
    }
  }
  std::vector<JointSensitivity> out(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    JointSensitivity& s = out[static_cast<std::size_t>(j)];
    const double slope = j < th.slope.size() ? th.slope[j] : 0.0;
    double vmax = 0.0;
    for (Eigen::Index k = 0; k < log.dq.cols(); ++k) {
      const double v = std::abs(log.dq(j, k));
      if (std::isfinite(v)) vmax = std::max(vmax, v);
    }
    s.rest = th.rest[j];
    s.low_speed = low_speed;
    s.moving_low = th.moving[j] + slope * low_speed;
    s.high_speed = std::max(vmax, low_speed);
    s.moving_high = th.moving[j] + slope * s.high_speed;
    auto& l = lever[static_cast<std::size_t>(j)];
    if (!l.empty()) {
      std::sort(l.begin(), l.end());
      s.lever_max = l.back();
      s.lever_median = l[l.size() / 2];
    }
  }
  return out;
}

}  // namespace ident::runtime
