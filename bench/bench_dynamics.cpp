// Cost of one dynamics evaluation at a random state, per model:
//   full   = M, g, C dq, C^T dq (exact), p, energies  (compute_dynamics: what the observer needs)
//   parts  = each call alone; ct_fd = the finite-difference C^T dq route, for comparison;
//   tau = compute_inverse_dynamics (one RNE pass) vs tau_parts = M ddq + C dq + g from three
//   calls, the route the synthetic logs took before (ddq: the state's dq reused, any value does).
// Run: build/bench/ident_bench --benchmark_filter=Dynamics

#include <benchmark/benchmark.h>

#include <random>

#include "ident/model/dynamics.hpp"
#include "ident/model/robot_model.hpp"

namespace {

struct Setup {
  explicit Setup(const char* rel)
      : model(ident::RobotModel::load(std::string(IDENT_SOURCE_DIR) + "/" + rel)), ws(model) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    for (int i = 0; i < 64; ++i) {
      Eigen::VectorXd q(model.dof()), dq(model.dof());
      for (int j = 0; j < model.dof(); ++j) {
        q[j] = u(rng);
        dq[j] = u(rng);
      }
      qs.push_back(q);
      dqs.push_back(dq);
    }
  }
  ident::RobotModel model;
  ident::DynamicsWorkspace ws;
  std::vector<Eigen::VectorXd> qs, dqs;
};

template <typename F>
void run(benchmark::State& state, const char* model, F f) {
  Setup s(model);
  std::size_t i = 0;
  for (auto _ : state) {
    f(s, s.qs[i & 63], s.dqs[i & 63]);
    benchmark::DoNotOptimize(s.ws.M.data());
    benchmark::DoNotOptimize(s.ws.ct.data());
    ++i;
  }
}

// M ddq + C dq + g assembled from the parts (ddq = dq), into ws.tau.
void inverse_dynamics_by_parts(Setup& s, const Eigen::VectorXd& q, const Eigen::VectorXd& dq) {
  ident::compute_mass_matrix(s.model, s.ws, q);
  ident::compute_coriolis(s.model, s.ws, q, dq);
  ident::compute_gravity(s.model, s.ws, q);
  s.ws.tau.noalias() = s.ws.M * dq;
  s.ws.tau += s.ws.c + s.ws.g;
}

#define IDENT_DYN_BENCH(name, body)                                                          \
  void BM_Dynamics_##name(benchmark::State& st, const char* model) {                         \
    run(st, model,                                                                           \
        [](Setup& s, const Eigen::VectorXd& q, [[maybe_unused]] const Eigen::VectorXd& dq) { \
          body;                                                                              \
        });                                                                                  \
  }                                                                                          \
  BENCHMARK_CAPTURE(BM_Dynamics_##name, ur10e, "models/ur10e/robot.yaml")                    \
      ->Unit(benchmark::kMicrosecond);                                                       \
  BENCHMARK_CAPTURE(BM_Dynamics_##name, panda, "models/panda/robot.yaml")                    \
      ->Unit(benchmark::kMicrosecond);

IDENT_DYN_BENCH(full, ident::compute_dynamics(s.model, s.ws, q, dq))
IDENT_DYN_BENCH(M, ident::compute_mass_matrix(s.model, s.ws, q))
IDENT_DYN_BENCH(g, ident::compute_gravity(s.model, s.ws, q))
IDENT_DYN_BENCH(c, ident::compute_coriolis(s.model, s.ws, q, dq))
IDENT_DYN_BENCH(ct_p_energy, ident::compute_momentum_terms(s.model, s.ws, q, dq))
// The observer's per-sample terms: KDL's gravity plus the momentum recursion (before) against the
// one recursion that also gives g (compute_observer_terms).
IDENT_DYN_BENCH(observer_g_kdl_plus_ct, (ident::compute_gravity(s.model, s.ws, q),
                                         ident::compute_momentum_terms(s.model, s.ws, q, dq)))
IDENT_DYN_BENCH(observer_terms, ident::compute_observer_terms(s.model, s.ws, q, dq))
IDENT_DYN_BENCH(ct_fd, ident::compute_coriolis_transpose_fd(s.model, s.ws, q, dq))
IDENT_DYN_BENCH(tau, ident::compute_inverse_dynamics(s.model, s.ws, q, dq, dq))
IDENT_DYN_BENCH(tau_parts, inverse_dynamics_by_parts(s, q, dq))

}  // namespace
