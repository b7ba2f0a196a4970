// Hampel despiking (header: the rule).

#include "ident/observe/despike.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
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

std::size_t despike_row(const double* x, Eigen::Index N, Eigen::Index stride, double threshold,
                        const std::function<void(Eigen::Index, double)>& replace) {
  constexpr Eigen::Index W = 3;
  if (N < 2 * W + 1) return 0;
  static_assert(2 * W + 1 == 7, "median_of_7");
  double window[2 * W + 1], spread[2 * W + 1];
  auto at = [&](Eigen::Index k) { return x[k * stride]; };
  // The median of k's neighbourhood (its first sample a), into `window` reordered.
  auto median_at = [&](Eigen::Index k, Eigen::Index& a) {
    a = std::clamp<Eigen::Index>(k - W, 0, N - (2 * W + 1));
    for (Eigen::Index i = 0; i < 2 * W + 1; ++i) window[i] = at(a + i);
    return median_of_7(window);
  };
  // The signal's own high-frequency noise (median over the log) is the floor of the local scale:
  // a flat stretch (MAD 0) must not turn every small step into a spike.
  double noise = 0.0;
  {
    std::vector<double> d(static_cast<std::size_t>(N));
    for (Eigen::Index k = 0; k < N; ++k) {
      Eigen::Index a = 0;
      d[static_cast<std::size_t>(k)] = std::abs(at(k) - median_at(k, a));
    }
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    noise = 1.4826 * d[d.size() / 2];
  }
  // The local scale only where the deviation can exceed threshold x scale >= threshold x noise.
  std::size_t count = 0;
  for (Eigen::Index k = 0; k < N; ++k) {
    Eigen::Index a = 0;
    const double m = median_at(k, a);
    const double dev = std::abs(at(k) - m);
    if (threshold >= 0.0 && !(dev > threshold * noise)) continue;
    for (Eigen::Index i = 0; i < 2 * W + 1; ++i) spread[i] = std::abs(at(a + i) - m);
    const double scale = std::max(1.4826 * median_of_7(spread), noise);
    if (scale > 0.0 && dev > threshold * scale) {
      replace(k, m);
      ++count;
    }
  }
  return count;
}

Eigen::MatrixXd despike(const Eigen::MatrixXd& x, double threshold, std::size_t* replaced) {
  Eigen::MatrixXd out = x;
  std::size_t count = 0;
  for (Eigen::Index j = 0; j < x.rows(); ++j)
    count += despike_row(x.data() + j, x.cols(), x.rows(), threshold,
                         [&](Eigen::Index k, double m) { out(j, k) = m; });
  if (replaced) *replaced = count;
  return out;
}

}  // namespace ident
