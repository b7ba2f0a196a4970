#pragma once
// The friction regressor: filtered with the observer's own filter (no lag bias), or plain (W theta
// = r).

#include <array>
#include <utility>

#include "ident/core/enum_text.hpp"

namespace ident {

enum class RegressorKind { kFiltered, kPlain };

template <>
struct EnumNames<RegressorKind> {
  static constexpr std::array<std::pair<RegressorKind, const char*>, 2> kNames{{
      {RegressorKind::kFiltered, "filtered"},
      {RegressorKind::kPlain, "plain"},
  }};
};

[[nodiscard]] constexpr const char* to_string(RegressorKind value) { return enum_name(value); }

}  // namespace ident
