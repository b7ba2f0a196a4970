#pragma once
// Which regressor the payload fit uses (payload_fit.hpp).

#include <array>
#include <utility>

#include "ident/core/enum_text.hpp"

namespace ident {

enum class PayloadMethod {
  kStatic,   ///< gravity regressor only, slow slip samples (4 parameters)
  kDynamic,  ///< full acceleration-free regressor, every slip sample (4 or 10 parameters)
};

template <>
struct EnumNames<PayloadMethod> {
  static constexpr std::array<std::pair<PayloadMethod, const char*>, 2> kNames{{
      {PayloadMethod::kStatic, "static"},
      {PayloadMethod::kDynamic, "dynamic"},
  }};
};

[[nodiscard]] constexpr const char* to_string(PayloadMethod value) { return enum_name(value); }

}  // namespace ident
