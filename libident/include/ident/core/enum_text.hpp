#pragma once
// Enum <-> text. Each option enum's own header specialises EnumNames<E> with its one list of
// names, the spelling files write (docs/formats.md "Enum spellings"); to_string and parse<E>
// derive from that list. parse<E> takes '-' and '_' as the same character, so the hyphenated
// command-line spellings of earlier versions (`from-positions`) still read; names are written
// with '_' only (`from_positions`).

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "ident/core/error.hpp"

namespace ident {

/// Specialised per enum: `static constexpr std::array<std::pair<E, const char*>, N> kNames`.
template <typename E>
struct EnumNames;

namespace detail {
[[nodiscard]] constexpr bool same_enum_spelling(std::string_view text, std::string_view name) {
  if (text.size() != name.size()) return false;
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char a = text[k] == '-' ? '_' : text[k];
    if (a != name[k]) return false;
  }
  return true;
}
}  // namespace detail

/// The name of `value` (the spelling files write); "?" for a value outside the list.
template <typename E>
[[nodiscard]] constexpr const char* enum_name(E value) {
  for (const auto& [v, name] : EnumNames<E>::kNames) {
    if (v == value) return name;
  }
  return "?";
}

/// The value named `text` ('-' read as '_'), or nullopt for any other text (case matters).
template <typename E>
[[nodiscard]] constexpr std::optional<E> parse(std::string_view text) {
  for (const auto& [v, name] : EnumNames<E>::kNames) {
    if (detail::same_enum_spelling(text, name)) return v;
  }
  return std::nullopt;
}

/// "a, b or c": the allowed names, for messages.
template <typename E>
[[nodiscard]] std::string enum_choices() {
  std::string out;
  const auto& names = EnumNames<E>::kNames;
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (k > 0) out += k + 1 == names.size() ? " or " : ", ";
    out += names[k].second;
  }
  return out;
}

/// parse<E>(text), or InputError "<what> '<text>': expected a, b or c".
template <typename E>
[[nodiscard]] E parse_or_throw(std::string_view text, std::string_view what) {
  if (const std::optional<E> v = parse<E>(text)) return *v;
  throw InputError(std::string(what) + " '" + std::string(text) + "': expected " +
                   enum_choices<E>());
}

}  // namespace ident
