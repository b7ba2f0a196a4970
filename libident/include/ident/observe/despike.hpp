#pragma once
// Removal of single-sample spikes (current-sensor glitches) from a signal before it is observed.

#include <Eigen/Core>
#include <cstddef>
#include <functional>

namespace ident {

/// Hampel filter along each row of x (n x N, one signal per row): a sample further than
/// `threshold` x scale from the median of its 7-sample neighbourhood (k-3..k+3, shifted inside at
/// the ends) is replaced by that median; scale = max(1.4826 MAD of the neighbourhood, the row's
/// median deviation x 1.4826). Removes single-sample glitches (current sensor spikes) and keeps
/// steps and ramps. *replaced (when not null) gets the number of samples replaced.
[[nodiscard]] Eigen::MatrixXd despike(const Eigen::MatrixXd& x, double threshold,
                                      std::size_t* replaced = nullptr);

/// despike() of one signal without a copy: x[0], x[stride], ..., x[(N - 1) stride]; calls
/// replace(k, median) for every sample despike() would replace, in sample order, and returns
/// their number (the same samples and values as despike()'s row).
std::size_t despike_row(const double* x, Eigen::Index N, Eigen::Index stride, double threshold,
                        const std::function<void(Eigen::Index, double)>& replace);

}  // namespace ident
