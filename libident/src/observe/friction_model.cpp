// Friction models and regressors (header: the equations, the column order).

#include "ident/observe/friction_model.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "ident/core/error.hpp"

namespace ident {

FrictionTerms parse_friction_terms(std::string_view text) {
  FrictionTerms t;
  if (text.empty() || text == "none") return t;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    const std::string_view word = text.substr(at, comma - at);
    bool* flag = word == "stribeck"      ? &t.stribeck
                 : word == "temperature" ? &t.temperature
                 : word == "load"        ? &t.load
                                         : nullptr;
    if (flag == nullptr)
      throw InputError(
          fmt::format("--terms '{}': unknown term '{}' (expected a comma-separated "
                      "list of stribeck, temperature, load)",
                      text, word));
    if (*flag) throw InputError(fmt::format("--terms '{}': term '{}' given twice", text, word));
    *flag = true;
    at = comma + 1;
  }
  return t;
}

std::vector<std::string> friction_term_names(const FrictionTerms& terms) {
  std::vector<std::string> out;
  if (terms.stribeck) out.emplace_back("stribeck");
  if (terms.temperature) out.emplace_back("temperature");
  if (terms.load) out.emplace_back("load");
  return out;
}

namespace {

/// Entries of one side's block of theta.
int side_count(const FrictionTerms& terms) {
  return 5 + (terms.temperature ? 5 : 0) + (terms.load ? 1 : 0);
}

}  // namespace

int friction_parameter_count(FrictionModelType type, const FrictionTerms& terms, bool with_offset) {
  return (type == FrictionModelType::kAsymmetric ? 2 : 1) * side_count(terms) +
         (with_offset ? 1 : 0);
}

std::vector<std::string> friction_parameter_names(FrictionModelType type,
                                                  const FrictionTerms& terms, bool with_offset) {
  const std::vector<std::string> base = {"coulomb", "static", "b1", "b2", "b3"};
  std::vector<std::string> side;
  side = base;
  if (terms.temperature)
    for (const auto& b : base) side.push_back("temperature." + b);
  if (terms.load) side.emplace_back("load");
  std::vector<std::string> out;
  if (type == FrictionModelType::kAsymmetric) {
    for (const auto& b : side) out.push_back("positive." + b);
    for (const auto& b : side) out.push_back("negative." + b);
  } else {
    out = side;
  }
  if (with_offset) out.emplace_back("offset");
  return out;
}

double stribeck_weight(double dq, double v_s, double delta) {
  if (!(v_s > 0.0) || !std::isfinite(v_s)) return 0.0;
  return std::exp(-std::pow(std::abs(dq) / v_s, delta));
}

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

namespace ident {
namespace {

double temperature_delta(const FrictionTerms& terms, const JointFrictionParameters& p,
                         const FrictionInput& in) {
  if (!terms.temperature || !std::isfinite(in.temperature)) return 0.0;
  return in.temperature - p.reference_temperature;
}

double side_torque_terms(FrictionModelType type, const FrictionTerms& terms, const FrictionSide& s,
                         double dT, const FrictionInput& in) {
  const FrictionCoefficients& c = s.temperature;
  const bool temp = terms.temperature;
  const double tc = s.coulomb + (temp ? c.coulomb * dT : 0.0) +
                    (terms.load ? s.load * std::abs(in.load_torque) : 0.0);
  const double ts = s.static_friction + (temp ? c.static_friction * dT : 0.0);
  switch (in.region) {
    case Region::kStick:
      return tc * in.hold_sign;
    case Region::kBreakaway:
      return ts * in.hold_sign;
    case Region::kSlip: {
      const double dq = in.dq;
      const double e =
          terms.stribeck ? stribeck_weight(dq, s.stribeck_velocity, s.stribeck_exponent) : 0.0;
      double tau = sign_of(dq) * (tc + (ts - tc) * e);
      for (int i = 0; i < 3; ++i) {
        const double b = s.viscous[static_cast<std::size_t>(i)] +
                         (temp ? c.viscous[static_cast<std::size_t>(i)] * dT : 0.0);
        const double x = i == 0 ? dq * dq * dq : (i == 1 ? quadratic(type, dq) : dq);
        tau += b * x;
      }
      return tau;
    }
  }
  return 0.0;
}

// One side's block (side_count(terms) entries) at row[0..].
void side_row_terms(FrictionModelType type, const FrictionTerms& terms, const FrictionSide& shape,
                    double dT, const FrictionInput& in, double* row) {
  side_row(type, in.region, in.dq, in.hold_sign, row);
  if (terms.stribeck && in.region == Region::kSlip) {
    const double e = stribeck_weight(in.dq, shape.stribeck_velocity, shape.stribeck_exponent);
    row[0] = sign_of(in.dq) * (1.0 - e);
    row[1] = sign_of(in.dq) * e;
  }
  int at = 5;
  if (terms.temperature) {
    for (int i = 0; i < 5; ++i) row[at + i] = row[i] * dT;
    at += 5;
  }
  if (terms.load) row[at] = row[0] * std::abs(in.load_torque);
}

}  // namespace

double friction_torque(FrictionModelType type, const FrictionTerms& terms,
                       const JointFrictionParameters& params, bool with_offset,
                       const FrictionInput& in) {
  const double dT = temperature_delta(terms, params, in);
  double tau = 0.0;
  if (type == FrictionModelType::kAsymmetric) {
    const double dir = in.region == Region::kSlip ? sign_of(in.dq) : in.hold_sign;
    if (dir != 0.0) {
      const bool pos = on_positive_side(in.region, in.dq, in.hold_sign);
      tau = side_torque_terms(type, terms, pos ? params.positive : params.negative, dT, in);
    }
  } else {
    tau = side_torque_terms(type, terms, params.positive, dT, in);
  }
  return with_offset ? tau + params.offset : tau;
}

void friction_regressor(FrictionModelType type, const FrictionTerms& terms, bool with_offset,
                        const JointFrictionParameters& shape, const FrictionInput& in,
                        Eigen::Ref<Eigen::VectorXd> row) {
  const int m = friction_parameter_count(type, terms, with_offset);
  if (row.size() != m)
    throw_size_mismatch("friction_regressor: row", static_cast<std::size_t>(m),
                        static_cast<std::size_t>(row.size()));
  row.setZero();
  const double dT = temperature_delta(terms, shape, in);
  const int block = side_count(terms);
  if (type == FrictionModelType::kAsymmetric) {
    const double dir = in.region == Region::kSlip ? sign_of(in.dq) : in.hold_sign;
    if (dir != 0.0) {
      const bool pos = on_positive_side(in.region, in.dq, in.hold_sign);
      side_row_terms(type, terms, pos ? shape.positive : shape.negative, dT, in,
                     row.data() + (pos ? 0 : block));
    }
  } else {
    side_row_terms(type, terms, shape.positive, dT, in, row.data());
  }
  if (with_offset) row[m - 1] = 1.0;
}

Eigen::VectorXd friction_theta(FrictionModelType type, const FrictionTerms& terms,
                               const JointFrictionParameters& p, bool with_offset) {
  Eigen::VectorXd theta(friction_parameter_count(type, terms, with_offset));
  const int block = side_count(terms);
  auto put = [&](const FrictionSide& s, Eigen::Index at) {
    theta.segment(at, 5) << s.coulomb, s.static_friction, s.viscous[0], s.viscous[1], s.viscous[2];
    at += 5;
    if (terms.temperature) {
      const FrictionCoefficients& c = s.temperature;
      theta.segment(at, 5) << c.coulomb, c.static_friction, c.viscous[0], c.viscous[1],
          c.viscous[2];
      at += 5;
    }
    if (terms.load) theta[at] = s.load;
  };
  put(p.positive, 0);
  if (type == FrictionModelType::kAsymmetric) put(p.negative, block);
  if (with_offset) theta[theta.size() - 1] = p.offset;
  return theta;
}

JointFrictionParameters friction_parameters(FrictionModelType type, const FrictionTerms& terms,
                                            const Eigen::VectorXd& theta, bool with_offset,
                                            const JointFrictionParameters& shape) {
  const int m = friction_parameter_count(type, terms, with_offset);
  if (theta.size() != m)
    throw_size_mismatch("friction_parameters: theta", static_cast<std::size_t>(m),
                        static_cast<std::size_t>(theta.size()));
  const int block = side_count(terms);
  auto get = [&](Eigen::Index at, const FrictionSide& sh) {
    FrictionSide s = sh;
    s.coulomb = theta[at];
    s.static_friction = theta[at + 1];
    s.viscous = {theta[at + 2], theta[at + 3], theta[at + 4]};
    at += 5;
    if (terms.temperature) {
      s.temperature.coulomb = theta[at];
      s.temperature.static_friction = theta[at + 1];
      s.temperature.viscous = {theta[at + 2], theta[at + 3], theta[at + 4]};
      at += 5;
    }
    if (terms.load) s.load = theta[at];
    return s;
  };
  JointFrictionParameters p = shape;
  p.positive = get(0, shape.positive);
  p.negative = type == FrictionModelType::kAsymmetric ? get(block, shape.negative) : p.positive;
  p.offset = with_offset ? theta[m - 1] : shape.offset;
  return p;
}

}  // namespace ident
