#pragma once
// The friction law's form (friction_model.hpp): paper, odd or asymmetric.

#include <array>
#include <utility>

#include "ident/core/enum_text.hpp"

namespace ident {

enum class FrictionModelType { kPaper, kOdd, kAsymmetric };

template <>
struct EnumNames<FrictionModelType> {
  static constexpr std::array<std::pair<FrictionModelType, const char*>, 3> kNames{{
      {FrictionModelType::kPaper, "paper"},
      {FrictionModelType::kOdd, "odd"},
      {FrictionModelType::kAsymmetric, "asymmetric"},
  }};
};

[[nodiscard]] constexpr const char* to_string(FrictionModelType value) { return enum_name(value); }

}  // namespace ident
