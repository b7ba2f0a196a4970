#pragma once
// The payload regressor filtered exactly as the momentum observer filters u (docs/theory.md §9,
// docs/payload.md §2). With pi = [m, m c_x, m c_y, m c_z, I_xx, I_yy, I_zz, I_xy, I_xz, I_yz]
// (c in the tip frame, I about the tip frame's ORIGIN; model/payload_regressor.hpp), the
// payload's share of the unexplained torque u is
//
//   u_pi = d/dt (P pi) + (Yg pi_4 - Ct pi)          (no joint acceleration needed)
//
// and the observer r' = K (u - r) sees it through the same discrete filter as everything else
// (filter.hpp): a beta-like input enters as b0 x_k + b1 x_{k+1}, a momentum-like one as an
// increment times `slope`. Per joint j, one step from sample k to k+1:
//
//   kDynamic (10 columns):  Phi_j <- a Phi_j + b0 B_j(k) + b1 B_j(k+1) + slope (P_j(k+1) - P_j(k)),
//                           B = [Yg, 0] - Ct
//   kStatic  (4 columns):   Phi_j <- a Phi_j + b0 Yg_j(k) + b1 Yg_j(k+1)
//                           (gravity only: the quasi-static model of slow motion)
//
// so that Phi pi is, to rounding, what the observer adds to r when the payload pi is on the tip:
// r(model) - r(model.with_payload(pi)) = Phi pi on any log
// (tests/payload/test_regressor_filter.cpp). Rows restart independently (restart(j): Phi_j = 0 at
// the current sample), which the fit uses to begin a new filter at the start of every slip segment
// of joint j.

#include <Eigen/Core>
#include <array>
#include <string>

#include "ident/model/payload_regressor.hpp"
#include "ident/observe/filter.hpp"
#include "ident/payload/payload_method.hpp"

namespace ident {

/// Symbols of pi's entries in column order: "m", "m c_x", "m c_y", "m c_z", "I_xx", "I_yy",
/// "I_zz", "I_xy", "I_xz", "I_yz" (inertia about the tip origin).
[[nodiscard]] const std::array<const char*, 10>& payload_parameter_symbols();

class PayloadRegressorFilter {
 public:
  /// n = dof rows; 4 columns (kStatic) or 10 (kDynamic). All rows start at zero.
  PayloadRegressorFilter(int dof, PayloadMethod method);

  [[nodiscard]] int dof() const { return static_cast<int>(phi_.rows()); }
  [[nodiscard]] int columns() const { return static_cast<int>(phi_.cols()); }
  [[nodiscard]] PayloadMethod method() const { return method_; }

  /// Phi row `joint` (0-based) = 0: its filter starts at the current sample. No heap allocation.
  void restart(int joint);
  void restart_all();

  /// Advances row `joint` over one step with coefficients `s` (filter_step(K_j, h)), from the
  /// regressor at sample k (`prev`) to the one at k+1 (`cur`); kStatic reads only Yg. No heap
  /// allocation. @pre 0 <= joint < dof, regressors of this dof (unchecked in release builds).
  void step(int joint, const FilterStep& s, const PayloadRegressor& prev,
            const PayloadRegressor& cur);

  /// n × columns(): F[regressor] such that Phi pi = F[u_pi] (N·m per unit of pi).
  [[nodiscard]] const Eigen::MatrixXd& phi() const { return phi_; }

 private:
  PayloadMethod method_;
  Eigen::MatrixXd phi_;
};

}  // namespace ident
