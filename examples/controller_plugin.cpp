// A controller plugin: the runtime detector inside a shared library with a C interface, the way
// a robot controller loads its extensions (dlopen). The library links ident::runtime alone: no
// log reader, no fitting code, no Ceres (tests/install checks the built .so for that).
//
//   void* h = ident_detector_create("robot.yaml", "friction.yaml", 6.0, err, sizeof err);
//   every cycle: int joint = ident_detector_update(h, t, q, dq, tau, dq_des);
//   ident_detector_destroy(h);
//
// create() loads the files (allocates, may fail); update() does neither (Detector::update).

#include <cstddef>
#include <cstdio>
#include <exception>
#include <memory>

#include "ident/observe/friction_yaml.hpp"
#include "ident/runtime/detector.hpp"

#define IDENT_PLUGIN_API extern "C" __attribute__((visibility("default")))

namespace {

ident::runtime::Detector make_detector(const char* robot_yaml, const char* friction_yaml,
                                       double threshold) {
  const ident::RobotModel robot = ident::RobotModel::load(robot_yaml);
  const ident::FrictionFile friction = ident::read_friction_yaml(friction_yaml);
  const int n = robot.dof();
  ident::runtime::DetectorConfig cfg;
  cfg.observer_gain = friction.observer_gain;
  Eigen::VectorXd th(n);
  for (int j = 0; j < n; ++j) {
    const auto& drive = robot.drives()[static_cast<std::size_t>(j)];
    th[j] = threshold > 0 ? threshold : 0.1 * drive.torque_limit.value_or(10.0);
  }
  cfg.thresholds = {th, th, Eigen::VectorXd::Zero(n)};
  return ident::runtime::Detector(robot, ident::runtime::friction_set(friction), cfg);
}

}  // namespace

/// Loads robot.yaml and friction.yaml; `threshold` N·m on every joint (<= 0: a tenth of each
/// joint's torque limit). Returns nullptr on failure, with the message in `error`.
IDENT_PLUGIN_API void* ident_detector_create(const char* robot_yaml, const char* friction_yaml,
                                             double threshold, char* error,
                                             std::size_t error_size) {
  try {
    return new ident::runtime::Detector(make_detector(robot_yaml, friction_yaml, threshold));
  } catch (const std::exception& e) {
    if (error_size > 0) std::snprintf(error, error_size, "%s", e.what());
    return nullptr;
  }
}

/// Joints of the detector's robot.
IDENT_PLUGIN_API int ident_detector_dof(const void* handle) {
  return static_cast<const ident::runtime::Detector*>(handle)->dof();
}

/// One control cycle; q, dq, tau (drive torque), dq_des are dof() values each. Returns the
/// isolated joint (1-based) when a collision is flagged, 0 when none, -1 on an input fault.
/// No heap allocation.
IDENT_PLUGIN_API int ident_detector_update(void* handle, double t, const double* q,
                                           const double* dq, const double* tau,
                                           const double* dq_des) {
  auto* det = static_cast<ident::runtime::Detector*>(handle);
  using Map = Eigen::Map<const Eigen::VectorXd>;
  const Eigen::Index n = det->dof();
  const auto& out = det->update(t, Map(q, n), Map(dq, n), Map(tau, n), Map(dq_des, n));
  if (out.faults != ident::runtime::kFaultNone) return -1;
  return out.collision ? out.isolated : 0;
}

IDENT_PLUGIN_API void ident_detector_destroy(void* handle) {
  delete static_cast<ident::runtime::Detector*>(handle);
}
