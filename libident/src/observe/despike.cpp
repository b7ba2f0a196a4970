// Hampel despiking (header: the rule).

#include "ident/observe/despike.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace ident {
namespace {

/// The median of v[0..6] (v is reordered): a 16-comparator sorting network (checked on every 0/1
/// input, which proves it sorts every input), branch-free, ~10x faster than std::nth_element on 7
/// values; the same value, since a median does not depend on how it is found. No NaN (the log
/// reader keeps none).
inline double median_of_7(double* v) {
  constexpr int kNet[16][2] = {{0, 6}, {2, 3}, {4, 5}, {0, 2}, {1, 4}, {3, 6}, {0, 1}, {2, 5},
                               {3, 4}, {1, 2}, {4, 6}, {2, 3}, {4, 5}, {1, 2}, {3, 4}, {5, 6}};
  for (const auto& c : kNet) {
    const double a = v[c[0]], b = v[c[1]];
    v[c[0]] = std::min(a, b);
    v[c[1]] = std::max(a, b);
  }
  return v[3];
}

}  // namespace

Eigen::MatrixXd despike(const Eigen::MatrixXd& x, double threshold, std::size_t* replaced) {
  constexpr Eigen::Index W = 3;
  Eigen::MatrixXd out = x;
  std::size_t count = 0;
  const Eigen::Index N = x.cols();
  if (N < 2 * W + 1) {
    if (replaced) *replaced = 0;
    return out;
  }
  std::vector<double> med(static_cast<std::size_t>(N)), dev(static_cast<std::size_t>(N)),
      mad(static_cast<std::size_t>(N));
  double window[2 * W + 1], spread[2 * W + 1];
  for (Eigen::Index j = 0; j < x.rows(); ++j) {
    for (Eigen::Index k = 0; k < N; ++k) {
      const Eigen::Index a = std::clamp<Eigen::Index>(k - W, 0, N - (2 * W + 1));
      for (Eigen::Index i = 0; i < 2 * W + 1; ++i) window[i] = x(j, a + i);
      static_assert(2 * W + 1 == 7, "median_of_7");
      const double m = median_of_7(window);
      for (Eigen::Index i = 0; i < 2 * W + 1; ++i) spread[i] = std::abs(x(j, a + i) - m);
      const auto ks = static_cast<std::size_t>(k);
      med[ks] = m;
      dev[ks] = std::abs(x(j, k) - m);
      mad[ks] = 1.4826 * median_of_7(spread);
    }
    // The signal's own high-frequency noise (median over the log) is the floor of the local scale:
    // a flat stretch (MAD 0) must not turn every small step into a spike.
    std::vector<double> d = dev;
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    const double noise = 1.4826 * d[d.size() / 2];
    for (Eigen::Index k = 0; k < N; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      const double scale = std::max(mad[ks], noise);
      if (scale > 0.0 && dev[ks] > threshold * scale) {
        out(j, k) = med[ks];
        ++count;
      }
    }
  }
  if (replaced) *replaced = count;
  return out;
}

}  // namespace ident
