#pragma once
// Excitation trajectory design (docs/excite.md): maximize the criterion of information.hpp over
// the free Fourier coefficients (fourier.hpp) subject to the limits of limits.hpp, with NLopt's
// SLSQP (sequential quadratic programming; analytic gradients) from several random starts.
//
// Pipeline (design_excitation):
//   1. plan the rest-to-motion section (friction only; excitation.hpp), shrunk until it respects
//      every limit and takes at most 40 % of the duration; its information is a constant term;
//   2. fit whole Fourier periods into the rest: the base frequency is adjusted to
//      periods / (duration - section);
//   3. per start: random coefficients (fixed --seed), scaled into the limits; SLSQP on a grid of
//      `grid` samples of one period (the motion is periodic), with every limit tightened by
//      `tighten` and written as (value/limit)^2 <= 1 at every grid sample;
//   4. keep the best; sample at `rate`, check every limit at every row, and scale the
//      coefficients down by 2 % until every row passes (the grid does not see between samples).
// The gradient of log det F is the chain rule through q, q', q'' (each linear in the
// coefficients): d log det F = sum_k 2 <dYbar_k, Ybar_k F^-1>, with dYbar_k/dq_j and dYbar_k/dq'_j
// from forward differences and dYbar_k/dq''_j exact (Ybar is linear in q''). The torque
// constraints' gradients are formed the same way. Deterministic for a given seed.

#include <functional>
#include <string>
#include <vector>

#include "ident/excite/excitation.hpp"
#include "ident/excite/information.hpp"
#include "ident/excite/limits.hpp"

namespace ident::excite {

struct DesignOptions {
  double duration = 60.0;       ///< s, total
  int harmonics = 5;            ///< N
  double base_frequency = 0.1;  ///< Hz, adjusted to whole periods (step 2)
  double rate = 500.0;          ///< Hz of the output rows and of the final check
  unsigned long long seed = 1;
  int starts = 4;            ///< random starts
  int max_evaluations = 60;  ///< SLSQP evaluations per start
  int grid = 100;            ///< samples of one period in the optimization
  double tighten = 0.97;     ///< limits used in the optimization, fraction of the real ones
  int rest_pairs = 6;        ///< friction: out-and-back move pairs (2 breakaways each)
  double rest = 0.4;         ///< s of standstill before every move (> the fits' 0.2 s)
  /// Called after every evaluation with a one-line status (for a progress line); may be empty.
  std::function<void(const std::string&)> progress;
};

struct DesignResult {
  Excitation trajectory;               ///< the design
  Excitation random;                   ///< the best random start (scaled into the limits)
  InformationReport report;            ///< of `trajectory` at `rate`
  InformationReport random_report;     ///< of `random` at `rate`
  std::vector<double> start_criteria;  ///< log det on the grid per start: random, optimized
  std::vector<double> optimized_criteria;
  LimitUse use;  ///< of `trajectory` at `rate`
  int evaluations = 0;
  double seconds = 0.0;
  std::vector<std::string> notes;
};

/// What the optimizer sees at the free coefficients x of `shape` (fourier.hpp) on a grid of
/// `grid` samples of one period (no friction section, weight 1, limits tightened to `tighten`):
/// the objective log det F with its analytic gradient, and the per-sample constraints
/// (8 per sample and joint, see design.cpp) with their Jacobian (rows = constraints). For tests.
struct ProblemEvaluation {
  double value = 0.0;
  Eigen::VectorXd gradient;
  Eigen::VectorXd constraints;
  Eigen::MatrixXd jacobian;
};
[[nodiscard]] ProblemEvaluation evaluate_design_problem(const RobotModel& model,
                                                        const Limits& limits,
                                                        InformationModel& info,
                                                        const FourierTrajectory& shape, int grid,
                                                        double tighten, const Eigen::VectorXd& x);

/// @throws InputError when the duration cannot hold the rest-to-motion section and one period,
///   or no start could be scaled into the limits.
[[nodiscard]] DesignResult design_excitation(const RobotModel& model, const Limits& limits,
                                             InformationModel& info, const DesignOptions& options);

}  // namespace ident::excite
