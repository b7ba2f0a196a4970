#pragma once
// How a fit weighs residuals: ls (least squares), huber or cauchy (robust, from the LS solution).

#include <array>
#include <utility>

#include "ident/core/enum_text.hpp"

namespace ident {

enum class FitMethod { kLeastSquares, kHuber, kCauchy };

template <>
struct EnumNames<FitMethod> {
  static constexpr std::array<std::pair<FitMethod, const char*>, 3> kNames{{
      {FitMethod::kLeastSquares, "ls"},
      {FitMethod::kHuber, "huber"},
      {FitMethod::kCauchy, "cauchy"},
  }};
};

[[nodiscard]] constexpr const char* to_string(FitMethod value) { return enum_name(value); }

}  // namespace ident
