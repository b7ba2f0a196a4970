#pragma once
// The observer's and filter's time step: exact (first-order hold) or euler (needs K*dt < 1).

#include <array>
#include <utility>

#include "ident/core/enum_text.hpp"

namespace ident {

enum class Discretization { kExact, kEuler };

template <>
struct EnumNames<Discretization> {
  static constexpr std::array<std::pair<Discretization, const char*>, 2> kNames{{
      {Discretization::kExact, "exact"},
      {Discretization::kEuler, "euler"},
  }};
};

[[nodiscard]] constexpr const char* to_string(Discretization value) { return enum_name(value); }

}  // namespace ident
