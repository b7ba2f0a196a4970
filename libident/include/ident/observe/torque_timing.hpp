#pragma once
// How a logged drive torque relates to the torque between samples (momentum_observer.hpp).

#include <array>
#include <utility>

#include "ident/core/enum_text.hpp"

namespace ident {

enum class TorqueTiming { kSampled, kHeld };

template <>
struct EnumNames<TorqueTiming> {
  static constexpr std::array<std::pair<TorqueTiming, const char*>, 2> kNames{{
      {TorqueTiming::kSampled, "sampled"},
      {TorqueTiming::kHeld, "held"},
  }};
};

[[nodiscard]] constexpr const char* to_string(TorqueTiming value) { return enum_name(value); }

}  // namespace ident
