#pragma once
// The column names of the trajectory log contract (docs/formats.md):
//
//   t            time, s (strictly increasing)
//   q<j>         joint position, rad            (required, every joint)
//   dq<j>        joint velocity, rad/s          (optional: differentiated from q<j> when absent)
//   tau<j>       joint-side drive torque, N·m   (required: either tau<j> or i<j>, every joint)
//   i<j>         motor current, A               (converted with the drive gain, N·m/A)
//   dq_des<j>    desired velocity, rad/s        (optional)
//   q_des<j>     desired position, rad          (optional)
//   tau_j<j>     joint torque sensor, N·m       (optional)
//   temp<j>      joint temperature, °C          (optional; NaN or empty cells allowed)
//   contact      0/1 ground-truth label         (optional; never used for fitting)
//
// j is the 1-based joint number written in decimal without leading zeros ("q1", "dq_des12").

#include <optional>
#include <string>
#include <string_view>

namespace ident {

enum class ColumnKind { kTime, kQ, kDq, kTau, kCurrent, kDqDes, kQDes, kTauJ, kContact, kTemp };

/// One of our column names, split: `kind` and the 1-based `joint` (0 for t and contact).
struct ColumnName {
  ColumnKind kind = ColumnKind::kTime;
  int joint = 0;
};

/// Splits "dq_des3" into {kDqDes, 3}. Returns nullopt for a name that is not ours (including a
/// per-joint name without a joint number, with joint 0 or with leading zeros: "q", "q0", "q01").
[[nodiscard]] std::optional<ColumnName> parse_column_name(std::string_view name);

/// The name of `kind` for `joint` ("tau_j2"); `joint` is ignored for kTime and kContact.
[[nodiscard]] std::string column_name(ColumnKind kind, int joint = 0);

/// The prefix of `kind` ("q", "dq_des", ...; "t" and "contact" for the two scalar columns).
[[nodiscard]] std::string_view column_prefix(ColumnKind kind);

/// False for kTime and kContact, true for every per-joint kind.
[[nodiscard]] constexpr bool is_per_joint(ColumnKind kind) {
  return kind != ColumnKind::kTime && kind != ColumnKind::kContact;
}

}  // namespace ident
