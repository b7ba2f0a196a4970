// Friction models and regressors (header: the equations, the column order).

#include "ident/observe/friction_model.hpp"

#include <cmath>

#include "ident/core/error.hpp"

namespace ident {

int friction_parameter_count(FrictionModelType type, bool with_offset) {
  return (type == FrictionModelType::kAsymmetric ? 10 : 5) + (with_offset ? 1 : 0);
}

std::vector<std::string> friction_parameter_names(FrictionModelType type, bool with_offset) {
  const std::vector<std::string> base = {"coulomb", "static", "b1", "b2", "b3"};
  std::vector<std::string> out;
  if (type == FrictionModelType::kAsymmetric) {
    for (const auto& b : base) out.push_back("positive." + b);
    for (const auto& b : base) out.push_back("negative." + b);
  } else {
    out = base;
  }
  if (with_offset) out.emplace_back("offset");
  return out;
}

namespace {

// The even-or-odd quadratic term of each model.
double quadratic(FrictionModelType type, double dq) {
  return type == FrictionModelType::kPaper ? dq * dq : dq * std::abs(dq);
}

double side_torque(FrictionModelType type, const FrictionSide& s, Region region, double dq,
                   double hold_sign) {
  switch (region) {
    case Region::kStick:
      return s.coulomb * hold_sign;
    case Region::kBreakaway:
      return s.static_friction * hold_sign;
    case Region::kSlip:
      return s.coulomb * sign_of(dq) + s.viscous[0] * dq * dq * dq +
             s.viscous[1] * quadratic(type, dq) + s.viscous[2] * dq;
  }
  return 0.0;
}

// Writes one side's five columns at `row[offset..offset+4]`.
void side_row(FrictionModelType type, Region region, double dq, double hold_sign, double* row) {
  const double w1 = region == Region::kStick ? 1.0 : 0.0;
  const double w2 = region == Region::kBreakaway ? 1.0 : 0.0;
  const double w3 = region == Region::kSlip ? 1.0 : 0.0;
  row[0] = w1 * hold_sign + w3 * sign_of(dq);
  row[1] = w2 * hold_sign;
  row[2] = w3 * dq * dq * dq;
  row[3] = w3 * quadratic(type, dq);
  row[4] = w3 * dq;
}

// Which side of an asymmetric model applies: the motion's direction in slip, the holding
// torque's at rest.
bool on_positive_side(Region region, double dq, double hold_sign) {
  return region == Region::kSlip ? dq > 0.0 : hold_sign > 0.0;
}

}  // namespace

double friction_torque(FrictionModelType type, const JointFrictionParameters& params,
                       bool with_offset, Region region, double dq, double hold_sign) {
  double tau = 0.0;
  if (type == FrictionModelType::kAsymmetric) {
    const bool pos = on_positive_side(region, dq, hold_sign);
    const double dir = region == Region::kSlip ? sign_of(dq) : hold_sign;
    if (dir != 0.0)
      tau = side_torque(type, pos ? params.positive : params.negative, region, dq, hold_sign);
  } else {
    tau = side_torque(type, params.positive, region, dq, hold_sign);
  }
  return with_offset ? tau + params.offset : tau;
}

void friction_regressor(FrictionModelType type, bool with_offset, Region region, double dq,
                        double hold_sign, Eigen::Ref<Eigen::VectorXd> row) {
  const int m = friction_parameter_count(type, with_offset);
  if (row.size() != m)
    throw_size_mismatch("friction_regressor: row", static_cast<std::size_t>(m),
                        static_cast<std::size_t>(row.size()));
  row.setZero();
  if (type == FrictionModelType::kAsymmetric) {
    const double dir = region == Region::kSlip ? sign_of(dq) : hold_sign;
    if (dir != 0.0)
      side_row(type, region, dq, hold_sign,
               row.data() + (on_positive_side(region, dq, hold_sign) ? 0 : 5));
  } else {
    side_row(type, region, dq, hold_sign, row.data());
  }
  if (with_offset) row[m - 1] = 1.0;
}

Eigen::VectorXd friction_theta(FrictionModelType type, const JointFrictionParameters& p,
                               bool with_offset) {
  Eigen::VectorXd theta(friction_parameter_count(type, with_offset));
  auto put = [&](const FrictionSide& s, Eigen::Index at) {
    theta[at] = s.coulomb;
    theta[at + 1] = s.static_friction;
    theta[at + 2] = s.viscous[0];
    theta[at + 3] = s.viscous[1];
    theta[at + 4] = s.viscous[2];
  };
  put(p.positive, 0);
  if (type == FrictionModelType::kAsymmetric) put(p.negative, 5);
  if (with_offset) theta[theta.size() - 1] = p.offset;
  return theta;
}

JointFrictionParameters friction_parameters(FrictionModelType type, const Eigen::VectorXd& theta,
                                            bool with_offset) {
  const int m = friction_parameter_count(type, with_offset);
  if (theta.size() != m)
    throw_size_mismatch("friction_parameters: theta", static_cast<std::size_t>(m),
                        static_cast<std::size_t>(theta.size()));
  auto get = [&](Eigen::Index at) {
    FrictionSide s;
    s.coulomb = theta[at];
    s.static_friction = theta[at + 1];
    s.viscous = {theta[at + 2], theta[at + 3], theta[at + 4]};
    return s;
  };
  JointFrictionParameters p;
  p.positive = get(0);
  p.negative = type == FrictionModelType::kAsymmetric ? get(5) : p.positive;
  if (with_offset) p.offset = theta[m - 1];
  return p;
}

}  // namespace ident
