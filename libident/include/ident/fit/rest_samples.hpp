#pragma once
// Samples at rest: measured (holding torque from the data) or model (the paper's stick/breakaway
// columns).

#include <array>
#include <utility>

#include "ident/core/enum_text.hpp"

namespace ident {

enum class RestSamples { kMeasured, kModel };

template <>
struct EnumNames<RestSamples> {
  static constexpr std::array<std::pair<RestSamples, const char*>, 2> kNames{{
      {RestSamples::kMeasured, "measured"},
      {RestSamples::kModel, "model"},
  }};
};

[[nodiscard]] constexpr const char* to_string(RestSamples value) { return enum_name(value); }

}  // namespace ident
