#pragma once
// Where the observed friction torque comes from (docs/theory.md §11); see friction_fit.hpp.

#include <array>
#include <utility>

#include "ident/core/enum_text.hpp"

namespace ident {

enum class FrictionSource { kSensorless, kTorqueSensor };

template <>
struct EnumNames<FrictionSource> {
  static constexpr std::array<std::pair<FrictionSource, const char*>, 2> kNames{{
      {FrictionSource::kSensorless, "sensorless"},
      {FrictionSource::kTorqueSensor, "torque_sensor"},
  }};
};

[[nodiscard]] constexpr const char* to_string(FrictionSource value) { return enum_name(value); }

}  // namespace ident
