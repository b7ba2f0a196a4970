#include "ident/io/column_names.hpp"

#include <array>
#include <charconv>
#include <utility>

namespace ident {

namespace {

// The joint number is split off first, so each prefix is compared whole.
constexpr std::array<std::pair<std::string_view, ColumnKind>, 8> kPerJoint{{
    {"q", ColumnKind::kQ},
    {"dq", ColumnKind::kDq},
    {"tau", ColumnKind::kTau},
    {"i", ColumnKind::kCurrent},
    {"dq_des", ColumnKind::kDqDes},
    {"q_des", ColumnKind::kQDes},
    {"tau_j", ColumnKind::kTauJ},
    {"temp", ColumnKind::kTemp},
}};

}  // namespace

std::optional<ColumnName> parse_column_name(std::string_view name) {
  if (name == "t") return ColumnName{ColumnKind::kTime, 0};
  if (name == "contact") return ColumnName{ColumnKind::kContact, 0};
  std::size_t d = name.size();
  while (d > 0 && name[d - 1] >= '0' && name[d - 1] <= '9') --d;
  if (d == 0 || d == name.size() || name[d] == '0') return std::nullopt;
  const std::string_view prefix = name.substr(0, d);
  const std::string_view digits = name.substr(d);
  if (digits.size() > 6) return std::nullopt;
  int joint = 0;
  std::from_chars(digits.data(), digits.data() + digits.size(), joint);
  for (const auto& [p, kind] : kPerJoint) {
    if (p == prefix) return ColumnName{kind, joint};
  }
  return std::nullopt;
}

std::string_view column_prefix(ColumnKind kind) {
  switch (kind) {
    case ColumnKind::kTime:
      return "t";
    case ColumnKind::kQ:
      return "q";
    case ColumnKind::kDq:
      return "dq";
    case ColumnKind::kTau:
      return "tau";
    case ColumnKind::kCurrent:
      return "i";
    case ColumnKind::kDqDes:
      return "dq_des";
    case ColumnKind::kQDes:
      return "q_des";
    case ColumnKind::kTauJ:
      return "tau_j";
    case ColumnKind::kContact:
      return "contact";
    case ColumnKind::kTemp:
      return "temp";
  }
  return "?";
}

std::string column_name(ColumnKind kind, int joint) {
  std::string s(column_prefix(kind));
  if (is_per_joint(kind)) s += std::to_string(joint);
  return s;
}

}  // namespace ident
