#pragma once
// The first-order low-pass K/(s+K) in discrete time: the one filter the momentum observer, the
// energy residual and the filtered friction regressor all share (docs/identification.md §1).
//
// Continuous:  y' = K (x - y).  One step of length h from t_k to t_{k+1}:
//
//   y_{k+1} = a y_k + b0 x_k + b1 x_{k+1}
//
// kExact (default): a = e^{-Kh}, b1 = 1 - (1 - a)/(Kh), b0 = (1 - a) - b1.
//   Exact solution of y' = K (x - y) over the step when x is LINEAR between x_k and x_{k+1}
//   (first-order hold). Stable and non-oscillating for every K h > 0 (0 < a < 1), so irregular
//   steps and gaps are handled by using the real h of every step.
// kEuler: a = 1 - Kh, b0 = 0, b1 = Kh: the forward-Euler form of Lee & Song (2016) Eq. 16
// (docs/theory.md §5).
//   Stable only for K h < 2; rings (a < 0) for K h > 1.
//
// In both, a momentum-like term enters as -(1 - a)/h (p_{k+1} - p_k) (observer_step.hpp), and
// b0 + b1 = 1 - a (unit DC gain).

#include <cmath>
#include <limits>

#include "ident/observe/discretization.hpp"

namespace ident {

/// Coefficients of one filter step: y_{k+1} = a y_k + b0 x_k + b1 x_{k+1}; `slope` = (1 - a)/h
/// multiplies the increment of an integrated input (the momentum p in the observer).
struct FilterStep {
  double a = 0.0;
  double b0 = 0.0;
  double b1 = 0.0;
  double slope = 0.0;

  /// y_{k+1} from y_k and the input at both ends of the step. No heap allocation.
  [[nodiscard]] double apply(double y, double x0, double x1) const {
    return a * y + b0 * x0 + b1 * x1;
  }
};

/// Coefficients for gain K (1/s, > 0) and step h (s, > 0). No heap allocation.
/// kExact evaluates 1 - e^{-Kh} with expm1 and b1 by its series below Kh = 1e-4, so both stay
/// accurate to rounding for tiny K h.
[[nodiscard]] inline FilterStep filter_step(double K, double h, Discretization d) {
  FilterStep s;
  const double x = K * h;
  if (d == Discretization::kEuler) {
    s.a = 1.0 - x;
    s.b0 = 0.0;
    s.b1 = x;
    s.slope = K;
  } else {
    const double one_minus_a = -std::expm1(-x);
    s.a = std::exp(-x);
    // b1 = 1 - (1 - e^{-x})/x = x/2 - x^2/6 + x^3/24 - x^4/120 + ...
    s.b1 = x < 1e-4 ? x * (0.5 - x * (1.0 / 6.0 - x * (1.0 / 24.0 - x / 120.0)))
                    : 1.0 - one_minus_a / x;
    s.b0 = one_minus_a - s.b1;
    s.slope = one_minus_a / h;
  }
  return s;
}

/// filter_step with the last (K, h, d) remembered: a log sampled at a constant rate asks for the
/// same coefficients at every step, and exp/expm1 are most of a step's cost. The same numbers as
/// filter_step. No heap allocation.
class FilterStepCache {
 public:
  [[nodiscard]] const FilterStep& operator()(double K, double h, Discretization d) {
    if (!(K == K_ && h == h_ && d == d_)) {
      s_ = filter_step(K, h, d);
      K_ = K;
      h_ = h;
      d_ = d;
    }
    return s_;
  }

 private:
  double K_ = std::numeric_limits<double>::quiet_NaN();  // NaN: nothing remembered yet
  double h_ = std::numeric_limits<double>::quiet_NaN();
  Discretization d_ = Discretization::kExact;
  FilterStep s_;
};

}  // namespace ident
