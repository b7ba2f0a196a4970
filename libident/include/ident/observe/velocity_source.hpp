#pragma once
// Which velocity the friction fit uses where (docs/identification.md "Time alignment").

#include <array>
#include <utility>

#include "ident/core/enum_text.hpp"

namespace ident {

/// Velocity the observer's momentum p = M dq uses: the logged dq, the zero-phase central
/// difference of q (offline only; removes the lag of a causally filtered velocity from r), or
/// the logged dq advanced by its own lag, measured per joint against the central difference of
/// q (dq + lag * q'': keeps the logged velocity's low noise, removes most of its lag).
enum class ObserverVelocity { kLogged, kFromPositions, kLagCorrected };

/// Velocity the regions (stick/slip) and the friction regressor use: the logged dq, or the
/// zero-phase difference of q over FrictionFitOptions::velocity_window.
enum class RegressorVelocity { kLogged, kFromPositions };

template <>
struct EnumNames<ObserverVelocity> {
  static constexpr std::array<std::pair<ObserverVelocity, const char*>, 3> kNames{{
      {ObserverVelocity::kLogged, "logged"},
      {ObserverVelocity::kFromPositions, "from_positions"},
      {ObserverVelocity::kLagCorrected, "lag_corrected"},
  }};
};

template <>
struct EnumNames<RegressorVelocity> {
  static constexpr std::array<std::pair<RegressorVelocity, const char*>, 2> kNames{{
      {RegressorVelocity::kLogged, "logged"},
      {RegressorVelocity::kFromPositions, "from_positions"},
  }};
};

[[nodiscard]] constexpr const char* to_string(ObserverVelocity value) { return enum_name(value); }
[[nodiscard]] constexpr const char* to_string(RegressorVelocity value) { return enum_name(value); }

}  // namespace ident
