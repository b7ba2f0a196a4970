#pragma once
// An enum flag's value -> the enum (the spellings of docs/formats.md "Enum spellings"; '-' reads
// as '_'), or InputError "--flag 'value': expected a, b or c".

#include <string>

#include "ident/core/enum_text.hpp"

namespace ident::app {

template <typename E>
[[nodiscard]] E flag_enum(const char* flag, const std::string& value) {
  return parse_or_throw<E>(value, flag);
}

}  // namespace ident::app
