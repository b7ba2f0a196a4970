// The filtered payload regressor (header: the equations).

#include "ident/payload/regressor_filter.hpp"

#include <cassert>

namespace ident {

const std::array<const char*, 10>& payload_parameter_symbols() {
  static const std::array<const char*, 10> names = {"m",    "m c_x", "m c_y", "m c_z", "I_xx",
                                                    "I_yy", "I_zz",  "I_xy",  "I_xz",  "I_yz"};
  return names;
}

PayloadRegressorFilter::PayloadRegressorFilter(int dof, PayloadMethod method)
    : method_(method),
      phi_(Eigen::MatrixXd::Zero(dof, method == PayloadMethod::kStatic ? 4 : 10)) {}

void PayloadRegressorFilter::restart(int joint) { phi_.row(joint).setZero(); }

void PayloadRegressorFilter::restart_all() { phi_.setZero(); }

void PayloadRegressorFilter::step(int j, const FilterStep& s, const PayloadRegressor& prev,
                                  const PayloadRegressor& cur) {
  assert(j >= 0 && j < dof());
  if (method_ == PayloadMethod::kStatic) {
    for (int c = 0; c < 4; ++c)
      phi_(j, c) = s.a * phi_(j, c) + s.b0 * prev.Yg(j, c) + s.b1 * cur.Yg(j, c);
    return;
  }
  // u_pi = P' pi + (Yg pi_4 - Ct pi): the beta-like part B = [Yg 0] - Ct, the momentum-like part
  // +P (u = beta - p' for the observer, so the payload's +P' enters with +slope).
  for (int c = 0; c < 10; ++c) {
    const double b_prev = (c < 4 ? prev.Yg(j, c) : 0.0) - prev.Ct(j, c);
    const double b_cur = (c < 4 ? cur.Yg(j, c) : 0.0) - cur.Ct(j, c);
    phi_(j, c) =
        s.a * phi_(j, c) + s.b0 * b_prev + s.b1 * b_cur + s.slope * (cur.P(j, c) - prev.P(j, c));
  }
}

}  // namespace ident
