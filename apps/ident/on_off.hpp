#pragma once
// An on/off switch flag (`--despike on|off`) as an enum, with the spellings of flag_enum.hpp.

#include <array>
#include <utility>

#include "ident/core/enum_text.hpp"

namespace ident {

enum class OnOff { kOn, kOff };

template <>
struct EnumNames<OnOff> {
  static constexpr std::array<std::pair<OnOff, const char*>, 2> kNames{{
      {OnOff::kOn, "on"},
      {OnOff::kOff, "off"},
  }};
};

[[nodiscard]] constexpr const char* to_string(OnOff value) { return enum_name(value); }

}  // namespace ident
