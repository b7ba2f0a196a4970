#include "ident/report/decimate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ident::report {

MinMaxSeries minmax_decimate(const std::vector<double>& t,
                             const Eigen::Ref<const Eigen::RowVectorXd>& y, double t0, double t1,
                             int columns) {
  if (static_cast<std::size_t>(y.size()) != t.size()) {
    throw std::invalid_argument(
        fmt::format("minmax_decimate: expected {} values, got {}", t.size(), y.size()));
  }
  MinMaxSeries out;
  if (columns < 1 || !(t1 > t0)) return out;
  const double w = (t1 - t0) / columns;
  int current = -1;
  double lo = 0.0, hi = 0.0;
  auto flush = [&] {
    if (current < 0) return;
    out.t.push_back(t0 + (current + 0.5) * w);
    out.lo.push_back(lo);
    out.hi.push_back(hi);
  };
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double v = y[static_cast<Eigen::Index>(k)];
    if (!std::isfinite(v) || t[k] < t0 || t[k] > t1) continue;
    const int c = std::min(columns - 1, static_cast<int>((t[k] - t0) / w));
    if (c != current) {
      flush();
      current = c;
      lo = hi = v;
    } else {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  flush();
  return out;
}

std::vector<std::size_t> grid_thin(const Eigen::Ref<const Eigen::RowVectorXd>& x,
                                   const Eigen::Ref<const Eigen::RowVectorXd>& y,
                                   const std::vector<bool>& keep, double x0, double x1, double y0,
                                   double y1, int nx, int ny) {
  if (x.size() != y.size())
    throw std::invalid_argument(
        fmt::format("grid_thin: expected {} y values, got {}", x.size(), y.size()));
  if (!keep.empty() && keep.size() != static_cast<std::size_t>(x.size())) {
    throw std::invalid_argument(
        fmt::format("grid_thin: expected {} keep flags, got {}", x.size(), keep.size()));
  }
  std::vector<std::size_t> out;
  if (nx < 1 || ny < 1 || !(x1 > x0) || !(y1 > y0)) return out;
  std::vector<bool> used(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny), false);
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    if (!keep.empty() && !keep[static_cast<std::size_t>(k)]) continue;
    const double a = x[k], b = y[k];
    if (!(a >= x0 && a <= x1 && b >= y0 && b <= y1)) continue;
    const auto i =
        static_cast<std::size_t>(std::min(nx - 1, static_cast<int>((a - x0) / (x1 - x0) * nx)));
    const auto j =
        static_cast<std::size_t>(std::min(ny - 1, static_cast<int>((b - y0) / (y1 - y0) * ny)));
    const std::size_t cell = j * static_cast<std::size_t>(nx) + i;
    if (used[cell]) continue;
    used[cell] = true;
    out.push_back(static_cast<std::size_t>(k));
  }
  return out;
}

}  // namespace ident::report
