#pragma once
// A URScript program that plays a designed trajectory on a Universal Robots arm with servoj
// (`ident excite --urscript out.script`, docs/excite.md). The program moves to the start pose
// with movej, then evaluates the closed form (excitation.hpp) every `period` s (unrolled: one
// line per joint, one sin and one cos per harmonic and cycle) and streams it with
// servoj(q, t=period, lookahead_time, gain), then each rest-to-motion move as its minimum-jerk
// polynomial, and ends with stopj. Nothing is sampled into the script: it stays a few kB.

#include <string>

#include "ident/excite/excitation.hpp"

namespace ident::excite {

struct UrscriptOptions {
  double period = 0.002;         ///< s between servoj calls (e-Series: 500 Hz)
  double lookahead_time = 0.1;   ///< s, servoj's smoothing
  double gain = 300.0;           ///< servoj's proportional gain
  double approach_speed = 0.25;  ///< rad/s of the movej to the start pose
  std::string comment;           ///< a line written at the top (e.g. the command)
};

/// The program. @throws InputError when the trajectory is not for 6 joints (a UR arm).
[[nodiscard]] std::string format_urscript(const Excitation& traj, const UrscriptOptions& options);

}  // namespace ident::excite
