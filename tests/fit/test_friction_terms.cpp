// fit_friction with the optional terms (temperature, load, Stribeck) on synthetic UR10e logs
// whose true friction has them (sim_terms.hpp): the fit recovers the coefficients from noisy
// data, the base model leaves a larger error (held out), identifiability and input errors.
// The numbers are printed ("[numbers] ...") for docs/identification.md.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "../support/paths.hpp"
#include "ident/core/error.hpp"
#include "ident/fit/evaluate.hpp"
#include "ident/fit/friction_fit.hpp"
#include "ident/fit/residual_envelope.hpp"
#include "ident/fit/term_selection.hpp"
#include "sim.hpp"
#include "sim_terms.hpp"

using namespace ident;
using Eigen::VectorXd;

namespace {

RobotModel ur10e() { return RobotModel::load(test::source_path("models/ur10e/robot.yaml")); }

FrictionFitOptions options(const FrictionTerms& terms) {
  FrictionFitOptions o;
  o.model = FrictionModelType::kOdd;
  o.terms = terms;
  o.deadband = VectorXd::Constant(1, 1e-3);
  o.observer.gain = VectorXd::Constant(1, 25.0);
  return o;
}

/// Truth per joint j: coulomb 6 - 0.5 j, b = (-1, 0.5, 8 - j), T_ref 35 °C; with `terms`:
/// every parameter -1 %/°C (-20 % over 20 °C), mu = 0.02, Stribeck static 1.5 x coulomb at
/// v_s = 0.05 rad/s, delta 2.
test::TermsTruth truth_of(const FrictionTerms& terms) {
  test::TermsTruth t;
  t.terms = terms;
  for (int j = 0; j < 6; ++j) {
    JointFrictionParameters p;
    FrictionSide& s = p.positive;
    s.coulomb = 6.0 - 0.5 * j;
    s.static_friction = terms.stribeck ? 1.5 * s.coulomb : s.coulomb;
    s.viscous = {-1.0, 0.5, 8.0 - j};
    s.stribeck_velocity = 0.05;
    s.stribeck_exponent = 2.0;
    s.temperature.coulomb = -0.01 * s.coulomb;
    s.temperature.static_friction = -0.01 * s.static_friction;
    for (std::size_t i = 0; i < 3; ++i) s.temperature.viscous[i] = -0.01 * s.viscous[i];
    s.load = 0.02;
    p.negative = s;
    p.reference_temperature = 35.0;
    t.joints.push_back(p);
  }
  return t;
}

double rel(double got, double want) { return std::abs(got - want) / std::abs(want); }

/// Mean over joints of the held-out moving rms of `file` on `log`.
double heldout_rms(const RobotModel& model, const FrictionFile& file, const Log& log) {
  const FrictionEvaluation ev = evaluate_friction(model, file, log);
  double s = 0.0;
  for (const JointMetrics& m : ev.joints) s += m.moving.rms;
  return s / static_cast<double>(ev.joints.size());
}

}  // namespace

TEST_CASE("temperature term: Coulomb at T_ref within 3 %, its coefficient within 10 %",
          "[fit][terms][temperature]") {
  const RobotModel model = ur10e();
  FrictionTerms temp;
  temp.temperature = true;
  const test::TermsTruth truth = truth_of(temp);
  const test::WarmUp warm{25.0, 20.0, 8.0, 20.0};
  const Log log =
      test::terms_log(model, test::random_motion(6, 8), truth, warm, 20.0, 2e-3, 0.05, 3);
  // Held out: another motion, warm (40 -> 45 °C).
  const Log hot = test::terms_log(model, test::random_motion(6, 9), truth,
                                  test::WarmUp{40.0, 5.0, 8.0, 10.0}, 10.0, 2e-3, 0.05, 4);
  const FrictionFitResult with = fit_friction(model, {log}, options(temp));
  const FrictionFitResult without = fit_friction(model, {log}, options(FrictionTerms{}));
  CHECK(with.file.terms == temp);
  double mean_t = 0.0;
  for (std::size_t k = 0; k < log.n_samples(); ++k)
    mean_t += log.temperature(0, static_cast<Eigen::Index>(k));
  mean_t /= static_cast<double>(log.n_samples());
  double e_c = 0.0, e_ct = 0.0, e_c_base = 0.0, e_b3t = 0.0;
  for (int j = 0; j < 6; ++j) {
    const auto ju = static_cast<std::size_t>(j);
    const JointFriction& jf = with.file.joints[ju];
    const double t_ref = jf.params.reference_temperature;
    CHECK(t_ref == Approx(std::round(10.0 * mean_t) / 10.0).margin(1e-9));
    CHECK(jf.not_identifiable.count("temperature.coulomb") == 0);
    const FrictionSide& ts = truth.joints[ju].positive;
    // The truth's Coulomb at the fit's T_ref.
    const double c_true = ts.coulomb + ts.temperature.coulomb * (t_ref - 35.0);
    e_c = std::max(e_c, rel(jf.params.positive.coulomb, c_true));
    e_ct = std::max(e_ct, rel(jf.params.positive.temperature.coulomb, ts.temperature.coulomb));
    e_b3t =
        std::max(e_b3t, rel(jf.params.positive.temperature.viscous[2], ts.temperature.viscous[2]));
    e_c_base = std::max(e_c_base, rel(without.file.joints[ju].params.positive.coulomb, c_true));
  }
  const double rms_with = heldout_rms(model, with.file, hot);
  const double rms_without = heldout_rms(model, without.file, hot);
  std::printf(
      "[numbers] temperature term (ur10e, 25->45 °C, -20 %%): max error coulomb(T_ref) %.2f %%, "
      "temperature.coulomb %.2f %%, temperature.b3 %.2f %%; without the term coulomb %.2f %%; "
      "held-out (40-45 °C) moving rms %.4f vs %.4f N·m without\n",
      100 * e_c, 100 * e_ct, 100 * e_b3t, 100 * e_c_base, rms_with, rms_without);
  CHECK(e_c < 0.03);
  CHECK(e_ct < 0.10);
  CHECK(rms_without > 2.0 * rms_with);

  // Model selection: the same two numbers per joint from compare_terms (base refitted).
  const TermSelection sel = compare_terms(model, {log}, {&hot}, options(temp), with.file);
  REQUIRE(sel.candidates.size() == 2);
  CHECK(sel.candidates[0].label == "base");
  CHECK(sel.candidates[1].label == "+temperature");
  for (std::size_t j = 0; j < 6; ++j) CHECK(sel.candidates[1].rms[j] < sel.candidates[0].rms[j]);
  // The detector's residual on the warm log: the temperature model leaves less (it is replayed
  // with the log's temperatures), and without temperature columns it is taken at T_ref.
  const Eigen::MatrixXd ext_with = detector_residual(model, with.file, hot);
  const Eigen::MatrixXd ext_without = detector_residual(model, without.file, hot);
  // (moving samples only: static friction is not identified on these slip-only logs, so the
  // rest band is empty there.)
  double ss_with = 0.0, ss_without = 0.0;
  for (Eigen::Index k = 0; k < hot.dq.cols(); ++k)
    for (Eigen::Index j = 0; j < 6; ++j)
      if (std::abs(hot.dq(j, k)) > 0.05) {
        ss_with += ext_with(j, k) * ext_with(j, k);
        ss_without += ext_without(j, k) * ext_without(j, k);
      }
  std::printf("[numbers] temperature term: detector residual rms (moving) %.4f vs %.4f N·m\n",
              std::sqrt(ss_with / 6.0 / static_cast<double>(hot.dq.cols())),
              std::sqrt(ss_without / 6.0 / static_cast<double>(hot.dq.cols())));
  CHECK(ss_with < 0.25 * ss_without);
  Log no_temp = hot;
  no_temp.has_temperature = false;
  no_temp.temperature.resize(0, 0);
  const FrictionEvaluation ev = evaluate_friction(model, with.file, no_temp);
  REQUIRE(ev.notes.size() == 1);
  CHECK_THAT(ev.notes[0], Catch::Contains("reference temperature"));
}

TEST_CASE("temperature term: no spread is not identifiable, no temp columns is an input error",
          "[fit][terms][temperature]") {
  const RobotModel model = ur10e();
  FrictionTerms temp;
  temp.temperature = true;
  const test::TermsTruth truth = truth_of(FrictionTerms{});
  Log flat = test::terms_log(model, test::random_motion(6, 8), truth,
                             test::WarmUp{30.0, 1.0, 8.0, 5.0}, 5.0, 2e-3, 0.05, 3);
  const FrictionFitResult res = fit_friction(model, {flat}, options(temp));
  for (const JointFriction& jf : res.file.joints) {
    REQUIRE(jf.not_identifiable.count("temperature.coulomb") == 1);
    CHECK_THAT(jf.not_identifiable.at("temperature.coulomb"), Catch::Contains("span 1 °C"));
    CHECK(std::isnan(jf.params.positive.temperature.coulomb));
    CHECK(std::isfinite(jf.params.positive.coulomb));
  }
  flat.has_temperature = false;
  flat.temperature.resize(0, 0);
  flat.path = "cold.csv";
  CHECK_THROWS_WITH(fit_friction(model, {flat}, options(temp)),
                    Catch::Contains("cold.csv") && Catch::Contains("temp1..temp6"));
}

TEST_CASE("load term: mu and Coulomb recovered with tau_l = tau - r", "[fit][terms][load]") {
  const RobotModel model = ur10e();
  FrictionTerms load;
  load.load = true;
  const test::TermsTruth truth = truth_of(load);
  const test::WarmUp none{35.0, 0.0, 8.0, 10.0};
  const Log log =
      test::terms_log(model, test::random_motion(6, 8), truth, none, 20.0, 2e-3, 0.05, 3);
  const Log held =
      test::terms_log(model, test::random_motion(6, 9), truth, none, 10.0, 2e-3, 0.05, 4);
  const FrictionFitResult with = fit_friction(model, {log}, options(load));
  const FrictionFitResult without = fit_friction(model, {log}, options(FrictionTerms{}));
  double e_c = 0.0, e_mu = 0.0, e_c_base = 0.0;
  for (int j = 0; j < 6; ++j) {
    const auto ju = static_cast<std::size_t>(j);
    const FrictionSide& got = with.file.joints[ju].params.positive;
    const FrictionSide& ts = truth.joints[ju].positive;
    e_c = std::max(e_c, rel(got.coulomb, ts.coulomb));
    // mu on the shoulder and elbow (j < 3), whose transmitted torque (gravity) dwarfs the
    // friction: on the wrists tau_l = tau - r is mostly the observer's lag error of the
    // friction itself (tau_f - F[tau_f]), and mu comes out biased towards 0 (errors in
    // variables; printed, not asserted).
    if (j < 3) e_mu = std::max(e_mu, rel(got.load, ts.load));
    std::printf("[numbers] load term joint %d: mu %.4f (true 0.02)\n", j + 1, got.load);
    e_c_base = std::max(e_c_base, rel(without.file.joints[ju].params.positive.coulomb, ts.coulomb));
  }
  const double rms_with = heldout_rms(model, with.file, held);
  const double rms_without = heldout_rms(model, without.file, held);
  std::printf(
      "[numbers] load term (ur10e, mu 0.02): max error coulomb %.2f %%, mu (joints 1-3) %.2f %%; "
      "without the "
      "term coulomb %.2f %%; held-out moving rms %.4f vs %.4f N·m without\n",
      100 * e_c, 100 * e_mu, 100 * e_c_base, rms_with, rms_without);
  CHECK(e_c < 0.03);
  CHECK(e_mu < 0.10);
  CHECK(rms_without > 1.5 * rms_with);
}

TEST_CASE("Stribeck term: v_s from the profile, static as the curve's peak",
          "[fit][terms][stribeck]") {
  const RobotModel model = ur10e();
  FrictionTerms st;
  st.stribeck = true;
  const test::TermsTruth truth = truth_of(st);
  const test::WarmUp none{35.0, 0.0, 8.0, 10.0};
  const Log log =
      test::terms_log(model, test::random_motion(6, 8), truth, none, 20.0, 2e-3, 0.05, 3);
  const Log held =
      test::terms_log(model, test::random_motion(6, 9), truth, none, 10.0, 2e-3, 0.05, 4);
  const FrictionFitResult with = fit_friction(model, {log}, options(st));
  const FrictionFitResult without = fit_friction(model, {log}, options(FrictionTerms{}));
  double e_c = 0.0, e_s = 0.0, e_v = 0.0, z_v = 0.0;
  for (int j = 0; j < 6; ++j) {
    const auto ju = static_cast<std::size_t>(j);
    const JointFriction& jf = with.file.joints[ju];
    const FrictionSide& got = jf.params.positive;
    const FrictionSide& ts = truth.joints[ju].positive;
    e_c = std::max(e_c, rel(got.coulomb, ts.coulomb));
    e_s = std::max(e_s, rel(got.static_friction, ts.static_friction));
    e_v = std::max(e_v, rel(got.stribeck_velocity, ts.stribeck_velocity));
    const double se = jf.standard_error->positive.stribeck_velocity;
    CHECK(se > 0.0);
    z_v = std::max(z_v, std::abs(got.stribeck_velocity - ts.stribeck_velocity) / se);
    CHECK(got.static_friction > got.coulomb);
  }
  const double rms_with = heldout_rms(model, with.file, held);
  const double rms_without = heldout_rms(model, without.file, held);
  std::printf(
      "[numbers] Stribeck term (ur10e, v_s 0.05, static 1.5 x coulomb): max error coulomb %.2f "
      "%%, static %.2f %%, v_s %.2f %% (%.1f stderr); held-out moving rms %.4f vs %.4f N·m "
      "without\n",
      100 * e_c, 100 * e_s, 100 * e_v, z_v, rms_with, rms_without);
  CHECK(e_c < 0.03);
  CHECK(e_s < 0.05);
  CHECK(e_v < 0.10);
  CHECK(rms_without > 1.5 * rms_with);
}
