#pragma once
// The command line's vocabulary and its mistakes (docs/guide.md "One vocabulary"): typo
// suggestions ("did you mean --robot?") and the deprecated spellings of options, replaced by the
// current ones before parsing with a one-line note on stderr. No CLI11 here: main.cpp holds it and
// passes the names it knows.

#include <fmt/format.h>

#include <algorithm>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ident::app {

/// Optimal string alignment distance: insertions, deletions, substitutions and swaps of two
/// adjacent characters each count 1 ("robto" -> "robot" is 1).
inline std::size_t edit_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1, 0));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

/// The name in `names` that `typed` is most likely a typo of: the closest by edit_distance when
/// that is at most 1 (names up to 4 characters), 2 (up to 8) or 3, the first of equals in `names`'
/// order; else the one name `typed` is a prefix of; else nullopt.
inline std::optional<std::string> closest_name(std::string_view typed,
                                               const std::vector<std::string>& names) {
  const std::size_t allowed = typed.size() <= 4 ? 1 : typed.size() <= 8 ? 2 : 3;
  std::optional<std::string> best;
  std::size_t best_distance = allowed + 1;
  for (const std::string& name : names) {
    const std::size_t d = edit_distance(typed, name);
    if (d < best_distance) {
      best_distance = d;
      best = name;
    }
  }
  if (best) return best;
  std::vector<std::string> prefixed;
  for (const std::string& name : names)
    if (name.size() > typed.size() && name.compare(0, typed.size(), typed) == 0)
      prefixed.push_back(name);
  if (prefixed.size() == 1 && typed.size() >= 3) return prefixed.front();
  return std::nullopt;
}

/// An old spelling of one subcommand's option, still accepted: `old_name` is read as `new_name`,
/// and a value listed in `values` as its new spelling (other values pass unchanged).
struct DeprecatedSpelling {
  const char* command;
  const char* old_name;
  const char* new_name;
  std::vector<std::pair<const char*, const char*>> values;
};

/// The table behind docs/guide.md "One vocabulary".
inline const std::vector<DeprecatedSpelling>& deprecated_spellings() {
  static const std::vector<DeprecatedSpelling> table = {
      {"friction", "--method", "--loss", {}},
      {"payload", "--solver", "--loss", {}},
      {"friction", "--model", "--friction-model", {}},
      {"dynamics", "--model", "--friction-model", {}},
      {"detect", "--config", "--detector", {}},
      {"detect", "--write-config", "--write-detector", {}},
      {"detect",
       "--mode",
       "--source",
       {{"motor", "sensorless"},
        {"joint-torque", "torque_sensor"},
        {"joint_torque", "torque_sensor"}}},
      {"friction", "--min-rest", "--min-breakaway-rest", {}},
      {"payload", "--min-rest", "--min-pose-rest", {}},
  };
  return table;
}

/// `args` (the words after the subcommand `command`) with every deprecated spelling of its options
/// replaced (`--old v`, `--old=v`); for each one replaced, a note "--old is deprecated: use --new"
/// in `notes` (once per spelling). Words after a lone "--" are left alone.
inline std::vector<std::string> replace_deprecated(const std::vector<std::string>& args,
                                                   const std::string& command,
                                                   std::vector<std::string>& notes) {
  std::vector<std::string> out;
  bool options_ended = false;
  for (std::size_t k = 0; k < args.size(); ++k) {
    const std::string& word = args[k];
    if (word == "--") options_ended = true;
    const DeprecatedSpelling* hit = nullptr;
    std::string name = word, value;
    bool inline_value = false;
    if (const std::size_t eq = word.find('=');
        eq != std::string::npos && word.rfind("--", 0) == 0) {
      name = word.substr(0, eq);
      value = word.substr(eq + 1);
      inline_value = true;
    }
    if (!options_ended) {
      for (const DeprecatedSpelling& d : deprecated_spellings())
        if (command == d.command && name == d.old_name) hit = &d;
    }
    if (!hit) {
      out.push_back(word);
      continue;
    }
    const std::string note =
        fmt::format("{} is deprecated: use {} (docs/guide.md \"One vocabulary\")", hit->old_name,
                    hit->new_name);
    if (std::find(notes.begin(), notes.end(), note) == notes.end()) notes.push_back(note);
    auto renamed = [hit](const std::string& v) {
      for (const auto& [from, to] : hit->values)
        if (v == from) return std::string(to);
      return v;
    };
    if (inline_value) {
      out.push_back(std::string(hit->new_name) + "=" + renamed(value));
    } else {
      out.push_back(hit->new_name);
      if (!hit->values.empty() && k + 1 < args.size()) out.push_back(renamed(args[++k]));
    }
  }
  return out;
}

}  // namespace ident::app
