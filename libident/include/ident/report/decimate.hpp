#pragma once
// Reducing long signals to what a plot can show, deterministically.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace ident::report {

/// Min/max per pixel column: [t0, t1] is cut into `columns` equal bins; each bin with samples
/// gives its centre time and the min and max of y over it (non-finite y skipped). Drawn as a band
/// (min..max), a signal of any length keeps every peak at O(columns) points.
struct MinMaxSeries {
  std::vector<double> t, lo, hi;
};

/// `y` has one value per entry of `t` (std::invalid_argument "expected N, got M"). t ascending.
[[nodiscard]] MinMaxSeries minmax_decimate(const std::vector<double>& t,
                                           const Eigen::Ref<const Eigen::RowVectorXd>& y, double t0,
                                           double t1, int columns);

/// Grid thinning for scatter plots: of the points (x[i], y[i]) with `keep[i]` (or all when `keep`
/// is empty), the first one in each of nx × ny cells over [x0, x1] × [y0, y1]. Returns indices in
/// ascending order. Points outside the box or non-finite are dropped.
[[nodiscard]] std::vector<std::size_t> grid_thin(const Eigen::Ref<const Eigen::RowVectorXd>& x,
                                                 const Eigen::Ref<const Eigen::RowVectorXd>& y,
                                                 const std::vector<bool>& keep, double x0,
                                                 double x1, double y0, double y1, int nx, int ny);

}  // namespace ident::report
