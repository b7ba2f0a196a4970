// Loads the controller plugin (controller_plugin.cpp) with dlopen and runs it over a recorded
// log, cycle by cycle, as a controller would: the same loop and output as detector_loop.
//
//   plugin_host libident_controller_plugin.so robot.yaml friction.yaml log.csv [threshold_Nm]

#include <dlfcn.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <vector>

#include "ident/io/log_reader.hpp"
#include "ident/model/robot_model.hpp"

namespace {

template <typename F>
F symbol(void* lib, const char* name) {
  void* s = dlsym(lib, name);
  if (s == nullptr) {
    std::fprintf(stderr, "error: %s: %s\n", name, dlerror());
    std::exit(1);
  }
  return reinterpret_cast<F>(s);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s plugin.so robot.yaml friction.yaml log.csv [threshold_Nm]\n",
                 argv[0]);
    return 2;
  }
  void* lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
  if (lib == nullptr) {
    std::fprintf(stderr, "error: %s\n", dlerror());
    return 1;
  }
  using Create = void* (*)(const char*, const char*, double, char*, std::size_t);
  using Update = int (*)(void*, double, const double*, const double*, const double*, const double*);
  using Destroy = void (*)(void*);
  const auto create = symbol<Create>(lib, "ident_detector_create");
  const auto update = symbol<Update>(lib, "ident_detector_update");
  const auto destroy = symbol<Destroy>(lib, "ident_detector_destroy");
  try {
    const ident::RobotModel robot = ident::RobotModel::load(argv[2]);
    ident::LogOptions lo;
    lo.n_joints = robot.dof();
    lo.current_gain = robot.current_gains();
    const ident::Log log = ident::read_log(argv[4], lo);
    char error[512] = "";
    void* det = create(argv[2], argv[3], argc > 5 ? std::atof(argv[5]) : 0.0, error, sizeof error);
    if (det == nullptr) {
      std::fprintf(stderr, "error: %s\n", error);
      return 1;
    }
    // Column-major n x N: column k is sample k, contiguous.
    bool in_collision = false;
    int events = 0;
    for (Eigen::Index k = 0; k < static_cast<Eigen::Index>(log.n_samples()); ++k) {
      const double t = log.t[static_cast<std::size_t>(k)];
      const double* dq = log.dq.col(k).data();
      const double* dq_des = log.has_dq_des ? log.dq_des.col(k).data() : dq;
      const int joint = update(det, t, log.q.col(k).data(), dq, log.tau.col(k).data(), dq_des);
      if (joint < 0) continue;
      if (joint > 0 && !in_collision) {
        ++events;
        std::printf("collision at t = %.3f s, contact on link %d or beyond\n", t, joint);
      }
      in_collision = joint > 0;
    }
    std::printf("%d collision(s) in %zu cycles\n", events, log.n_samples());
    destroy(det);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  dlclose(lib);
  return 0;
}
