#pragma once
// Periodic Fourier joint trajectories (Swevers et al., IEEE T-RA 1997; docs/excite.md), per joint
// j = 1..n with base angular frequency w = 2 pi f and harmonics l = 1..N:
//
//   q_j(t)   = s_j + sum_l [ a_jl/(w l) sin(w l t) + b_jl/(w l) (1 - cos(w l t)) ]
//   q'_j(t)  =       sum_l [ a_jl cos(w l t) + b_jl sin(w l t) ]
//   q''_j(t) =       sum_l [ w l (-a_jl sin(w l t) + b_jl cos(w l t)) ]
//
// i.e. Swevers's q_j0 + sum [a/(wl) sin - b/(wl) cos] with q_j0 = s_j + sum_l b_jl/(w l), so that
// q_j(0) = s_j (the start pose). At rest at t = 0 and at every multiple of the period 1/f iff
//
//   sum_l a_jl = 0      (q' = 0)        sum_l l b_jl = 0      (q'' = 0).
//
// The optimizer works on the 2N - 2 FREE coefficients per joint, x_j = [a_j1..a_j(N-1),
// b_j2..b_jN]; a_jN and b_j1 follow from the two rest conditions (fourier_from_free), so every x
// gives a trajectory at rest at both ends. Units: a, b in rad/s, w in rad/s, q in rad.

#include <Eigen/Core>

namespace ident::excite {

struct FourierTrajectory {
  double base_frequency = 0.1;  ///< f, Hz (period 1/f)
  Eigen::VectorXd start;        ///< s: start (and end) pose, rad (size n)
  Eigen::MatrixXd a;            ///< n×N cosine-velocity coefficients, rad/s
  Eigen::MatrixXd b;            ///< n×N sine-velocity coefficients, rad/s

  [[nodiscard]] int dof() const { return static_cast<int>(a.rows()); }
  [[nodiscard]] int harmonics() const { return static_cast<int>(a.cols()); }
  /// Swevers's offset q_j0 = s_j + sum_l b_jl/(w l), rad.
  [[nodiscard]] Eigen::VectorXd offset() const;
};

/// Free coefficients per joint: 2N - 2. @pre harmonics >= 2.
[[nodiscard]] int fourier_free_count(int harmonics);

/// a, b from the free coefficients x (size n (2N-2), joint-major: x[j (2N-2) + i]). Sizes of
/// traj.a and traj.b must be n×N already (std::invalid_argument otherwise).
void fourier_from_free(const Eigen::VectorXd& x, FourierTrajectory& traj);
/// The free coefficients of a trajectory (inverse of fourier_from_free for one at rest).
[[nodiscard]] Eigen::VectorXd fourier_free(const FourierTrajectory& traj);

/// q, dq, ddq at time t (s, any real: the motion is periodic). Sizes n. No heap allocation.
void evaluate(const FourierTrajectory& traj, double t, Eigen::Ref<Eigen::VectorXd> q,
              Eigen::Ref<Eigen::VectorXd> dq, Eigen::Ref<Eigen::VectorXd> ddq);

/// The free-coefficient basis on a time grid: for every joint j and sample k,
///   q_j(t_k) = s_j + Q.row(k) x_j,   q'_j = D.row(k) x_j,   q''_j = A.row(k) x_j
/// (the same K×(2N-2) matrices for every joint). Used for the linear constraints and the chain
/// rule of the optimizer's gradients.
struct FourierBasis {
  Eigen::MatrixXd Q, D, A;
};
[[nodiscard]] FourierBasis fourier_basis(double base_frequency, int harmonics,
                                         const Eigen::VectorXd& times);

}  // namespace ident::excite
