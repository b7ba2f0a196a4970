#pragma once
// Joint velocity estimated offline from a log: the zero-phase difference of the positions, the
// velocity resolution it implies (how far above zero a resting joint on an encoder edge reads),
// and the logged velocity advanced by its own lag. Why each: docs/identification.md, "Time
// alignment".

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "ident/io/log.hpp"

namespace ident {

/// Zero-phase velocity from positions over the samples k-w, k, k+w: the three-point derivative
/// (exact for a parabola on any grid; (q[k+w] - q[k-w]) / (t[k+w] - t[k-w]) on a uniform one),
/// w = max(1, floor(window / 2h)), h the median step; one-sided at the ends.
/// Averaging over 2w steps divides the encoder quantization's step in the velocity by 2w.
/// @pre t.size() == q.cols() >= 2.
[[nodiscard]] Eigen::MatrixXd smoothed_velocity(const std::vector<double>& t,
                                                const Eigen::MatrixXd& q, double window);
/// smoothed_velocity's w for `window` on the grid t. @pre t.size() >= 2.
[[nodiscard]] std::size_t smoothing_half_width(const std::vector<double>& t, double window);
/// Columns [k0, k0 + nb) of smoothed_velocity with half width w into v (resized to q.rows() x nb):
/// the same numbers without the whole matrix.
void smoothed_velocity_columns(const std::vector<double>& t, const Eigen::MatrixXd& q,
                               std::size_t w, Eigen::Index k0, Eigen::Index nb, Eigen::MatrixXd& v);

/// Per joint, 1.5 x the smallest position step of the log over the span of smoothed_velocity's
/// difference (2 w h): a resting joint on an encoder edge reads that much velocity, so a deadband
/// for the from-positions velocity must lie above it. 0 where q never changes.
[[nodiscard]] Eigen::VectorXd velocity_resolution(const Log& log, double window);

/// A Log with log's t, dq_des and n_joints and dq = smoothed_velocity(t, q, window) (no q or tau):
/// what the regions and the friction regressor read when their velocity comes from the positions.
[[nodiscard]] Log velocity_log(const Log& log, double window);

/// The logged dq advanced by its own lag, per joint: dq_cd(t) ~ dq(t + lag) with dq_cd the
/// central difference of q (differentiate()), so dq_cd - dq ~ lag q''; lag by least squares over
/// the log (clamped to [0, 0.1] s), then dq + lag q''. *note (when not null) gets the lags in ms.
/// @pre log.n_samples() >= 3.
[[nodiscard]] Eigen::MatrixXd lag_corrected_velocity(const Log& log, std::string* note = nullptr);

}  // namespace ident
