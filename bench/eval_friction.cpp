// Friction identification accuracy on simulated logs whose truth is known (not a timed benchmark):
//   build/bench/ident_eval_friction            -> the tables in docs/identification.md
// Seeds differ from the shipped datasets'. Each log: 1 kHz, ~60 s friction excitation, default
// sensors (encoder 2^20, 200 Hz velocity filter, 0.2 % current noise, 1 mA), 5 % controller model
// error, odd friction law; fitted with --torque-timing held (the simulator logs the command it
// holds over the control period). Errors per joint:
//   coulomb, static: |fit - truth| / truth
//   viscous curve:   RMS over |dq| in [0.05, 2] rad/s (both directions) of the fitted minus true
//                    viscous part b1 dq^3 + b2 dq|dq| + b3 dq, relative to the RMS of the true one.

#include <cmath>
#include <cstdio>
#include <random>

#include "ident/fit/friction_fit.hpp"
#include "ident/sim/simulator.hpp"

using namespace ident;

namespace {

struct Errors {
  Eigen::VectorXd coulomb, stat, viscous;
};

Errors compare(const FrictionFitResult& fit, const std::vector<sim::JointFriction>& truth) {
  const int n = static_cast<int>(truth.size());
  Errors e{Eigen::VectorXd(n), Eigen::VectorXd(n), Eigen::VectorXd(n)};
  for (int j = 0; j < n; ++j) {
    const auto& t = truth[static_cast<std::size_t>(j)].positive;
    const auto& f = fit.file.joints[static_cast<std::size_t>(j)].params.positive;
    e.coulomb[j] = std::abs(f.coulomb - t.coulomb) / t.coulomb;
    e.stat[j] = std::abs(f.static_friction - t.static_friction) / t.static_friction;
    double num = 0.0, den = 0.0;
    for (int s = -1; s <= 1; s += 2) {
      for (int i = 0; i <= 100; ++i) {
        const double v = s * (0.05 + 1.95 * i / 100.0);
        auto visc = [&](const std::array<double, 3>& b) {
          return b[0] * v * v * v + b[1] * v * std::abs(v) + b[2] * v;
        };
        num += std::pow(visc(f.viscous) - visc(t.viscous), 2);
        den += std::pow(visc(t.viscous), 2);
      }
    }
    e.viscous[j] = std::sqrt(num / den);
  }
  return e;
}

void print_row(const char* label, const Errors& e) {
  std::printf(
      "  %-34s coulomb max %5.2f %%  static max %5.1f %%  viscous max %5.2f %%   (per joint:",
      label, 100 * e.coulomb.maxCoeff(), 100 * e.stat.maxCoeff(), 100 * e.viscous.maxCoeff());
  for (Eigen::Index j = 0; j < e.coulomb.size(); ++j)
    std::printf(" %.1f/%.0f/%.1f", 100 * e.coulomb[j], 100 * e.stat[j], 100 * e.viscous[j]);
  std::printf(")\n");
}

sim::SimResult run(const RobotModel& model, std::uint64_t seed, int pulses = 0) {
  sim::SimOptions o;
  o.duration = 60.0;
  o.seed = seed;
  o.random_pulses = pulses;
  o.sensors.log_current = model.current_gains().allFinite();
  return sim::simulate(model, o);
}

// The simulator's torque is a command held over the control period: --torque-timing held.
FrictionFitOptions options(FitMethod method = FitMethod::kLeastSquares,
                           RegressorKind reg = RegressorKind::kFiltered,
                           Discretization disc = Discretization::kExact, double gain = 25.0) {
  FrictionFitOptions o;
  o.model = FrictionModelType::kOdd;
  o.method = method;
  o.regressor = reg;
  o.observer.discretization = disc;
  o.observer.gain = Eigen::VectorXd::Constant(1, gain);
  o.observer.torque_timing = TorqueTiming::kHeld;
  return o;
}

FrictionFitResult fit(const RobotModel& model, const Log& log,
                      FitMethod method = FitMethod::kLeastSquares,
                      RegressorKind reg = RegressorKind::kFiltered,
                      Discretization disc = Discretization::kExact, double gain = 25.0) {
  return fit_friction(model, {log}, options(method, reg, disc, gain));
}

}  // namespace

int main() {
  for (const char* name : {"ur10e", "panda"}) {
    const RobotModel model =
        RobotModel::load(std::string(IDENT_SOURCE_DIR) + "/models/" + name + "/robot.yaml");
    std::printf("\n%s (%d joints), per joint coulomb/static/viscous error in %%\n", name,
                model.dof());
    std::printf(
        " recovery, LS, filtered regressor, exact observer, held torque, velocities from q (the "
        "defaults + held):\n");
    for (std::uint64_t seed : {201, 202, 203}) {
      const auto r = run(model, seed);
      char label[64];
      std::snprintf(label, sizeof label, "seed %llu (%zu samples)",
                    static_cast<unsigned long long>(seed), r.log.n_samples());
      print_row(label, compare(fit(model, r.log), r.friction));
    }
    const auto base = run(model, 204);
    std::printf(" time alignment (seed 204): what each part removes\n");
    {
      FrictionFitOptions o = options();
      print_row("defaults + held (above)",
                compare(fit_friction(model, {base.log}, o), base.friction));
      o.observer.torque_timing = TorqueTiming::kSampled;
      print_row("torque read as sampled",
                compare(fit_friction(model, {base.log}, o), base.friction));
      o.observer.torque_timing = TorqueTiming::kHeld;
      o.regressor_velocity = RegressorVelocity::kLogged;
      print_row("regressor velocity logged",
                compare(fit_friction(model, {base.log}, o), base.friction));
      o.regressor_velocity = RegressorVelocity::kFromPositions;
      o.observer_velocity = ObserverVelocity::kLogged;
      print_row("observer velocity logged",
                compare(fit_friction(model, {base.log}, o), base.friction));
      o.observer_velocity = ObserverVelocity::kLagCorrected;
      print_row("observer velocity lag-corrected",
                compare(fit_friction(model, {base.log}, o), base.friction));
      o.observer_velocity = ObserverVelocity::kLogged;
      o.regressor_velocity = RegressorVelocity::kLogged;
      o.observer.torque_timing = TorqueTiming::kSampled;
      print_row("all logged + sampled (before)",
                compare(fit_friction(model, {base.log}, o), base.friction));
    }
    std::printf(" regressor and observer variants (seed 204):\n");
    print_row("filtered regressor (default)", compare(fit(model, base.log), base.friction));
    print_row("plain regressor (W theta = r)",
              compare(fit(model, base.log, FitMethod::kLeastSquares, RegressorKind::kPlain),
                      base.friction));
    print_row("Euler observer, K = 25",
              compare(fit(model, base.log, FitMethod::kLeastSquares, RegressorKind::kFiltered,
                          Discretization::kEuler),
                      base.friction));
    print_row("exact observer, K = 800",
              compare(fit(model, base.log, FitMethod::kLeastSquares, RegressorKind::kFiltered,
                          Discretization::kExact, 800),
                      base.friction));
    print_row("Euler observer, K = 800 (K dt 0.8)",
              compare(fit(model, base.log, FitMethod::kLeastSquares, RegressorKind::kFiltered,
                          Discretization::kEuler, 800),
                      base.friction));

    // Robustness: ~2 % of samples contaminated: contact pulses plus current spikes.
    auto dirty = run(model, 204, 12);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::size_t spiked = 0, contact = 0;
    for (std::size_t k = 0; k < dirty.log.n_samples(); ++k) {
      contact += dirty.log.contact[k] > 0.5 ? 1 : 0;
      if (u(rng) < 0.01) {
        ++spiked;
        for (int j = 0; j < model.dof(); ++j) {
          const double lim =
              model.drives()[static_cast<std::size_t>(j)].torque_limit.value_or(50.0);
          dirty.log.tau(j, static_cast<Eigen::Index>(k)) += (u(rng) < 0.5 ? -1 : 1) * 0.3 * lim;
        }
      }
    }
    std::printf(
        " robustness (seed 204 + 12 contact pulses on %.1f %% of samples + current spikes on %.1f "
        "%%):\n",
        100.0 * static_cast<double>(contact) / static_cast<double>(dirty.log.n_samples()),
        100.0 * static_cast<double>(spiked) / static_cast<double>(dirty.log.n_samples()));
    print_row("clean, LS", compare(fit(model, base.log), base.friction));
    print_row("contaminated, LS", compare(fit(model, dirty.log), dirty.friction));
    print_row("contaminated, Huber",
              compare(fit(model, dirty.log, FitMethod::kHuber), dirty.friction));
    print_row("contaminated, Cauchy",
              compare(fit(model, dirty.log, FitMethod::kCauchy), dirty.friction));
    for (FitMethod fm : {FitMethod::kLeastSquares, FitMethod::kHuber, FitMethod::kCauchy}) {
      FrictionFitOptions o = options(fm);
      o.auto_exclude = true;
      char label[64];
      std::snprintf(label, sizeof label, "contaminated, %s, --auto-exclude", to_string(fm));
      print_row(label, compare(fit_friction(model, {dirty.log}, o), dirty.friction));
    }
    {
      FrictionFitOptions o = options();
      o.auto_exclude = true;
      print_row("clean, ls, --auto-exclude",
                compare(fit_friction(model, {base.log}, o), base.friction));
    }
    for (FitMethod fm : {FitMethod::kLeastSquares, FitMethod::kHuber, FitMethod::kCauchy}) {
      FrictionFitOptions o = options(fm);
      o.despike = false;
      char label[64];
      std::snprintf(label, sizeof label, "contaminated, %s, --despike off", to_string(fm));
      print_row(label, compare(fit_friction(model, {dirty.log}, o), dirty.friction));
    }
  }
  return 0;
}
