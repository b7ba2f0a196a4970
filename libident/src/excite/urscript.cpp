// URScript export of a designed trajectory (urscript.hpp).

#include "ident/excite/urscript.hpp"

#include <fmt/format.h>

#include <cmath>

#include "ident/core/error.hpp"

namespace ident::excite {
namespace {

// Always with a decimal point or exponent: URScript keeps a list's element type, and a pose list
// written [0, 0, ...] would be a list of integers.
std::string num(double v) {
  std::string s = fmt::format("{:.12g}", v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// " + c * x" or " - |c| * x".
std::string term(double c, const std::string& x) {
  return fmt::format(" {} {} * {}", c < 0.0 ? '-' : '+', num(std::abs(c)), x);
}

std::string pose(const Eigen::VectorXd& q) {
  std::string s = "[";
  for (Eigen::Index j = 0; j < q.size(); ++j) s += (j ? ", " : "") + num(q[j]);
  return s + "]";
}

}  // namespace

std::string format_urscript(const Excitation& e, const UrscriptOptions& o) {
  if (e.dof() != 6)
    throw InputError(
        fmt::format("--urscript: a UR arm has 6 joints, the trajectory has {}", e.dof()));
  const int nh = e.fourier.harmonics();
  const double w = 2.0 * M_PI * e.fourier.base_frequency;
  const std::string servo = fmt::format("servoj(q, t={}, lookahead_time={}, gain={})",
                                        num(o.period), num(o.lookahead_time), num(o.gain));
  std::string s = "def ident_excite():\n";
  if (!o.comment.empty()) s += "  # " + o.comment + "\n";
  s += fmt::format(
      "  # {:g} s: {} periods of {:.6g} Hz ({} harmonics), then {} rest-to-motion moves;\n"
      "  # q(t) = start + sum_l [a_l/(w l) sin(w l t) + b_l/(w l) (1 - cos(w l t))] "
      "(docs/excite.md)\n",
      e.duration, e.periods, e.fourier.base_frequency, nh, e.moves.size());
  s += fmt::format("  textmsg(\"ident excite: moving to the start pose\")\n");
  s += fmt::format("  movej({}, a=0.5, v={})\n", pose(e.fourier.start), num(o.approach_speed));
  s += fmt::format("  dt = {}\n  t = 0.0\n  q = {}\n", num(o.period), pose(e.fourier.start));
  // Fourier part: per cycle one sin/cos per harmonic, then one line per joint.
  s += fmt::format("  while t < {}:\n", num(e.fourier_duration()));
  for (int l = 1; l <= nh; ++l)
    s += fmt::format("    s{0} = sin({1} * t)\n    c{0} = 1.0 - cos({1} * t)\n", l, num(w * l));
  for (int j = 0; j < 6; ++j) {
    std::string line = fmt::format("    q[{}] = {}", j, num(e.fourier.start[j]));
    for (int l = 1; l <= nh; ++l) {
      const double wl = w * l;
      line += term(e.fourier.a(j, l - 1) / wl, fmt::format("s{}", l)) +
              term(e.fourier.b(j, l - 1) / wl, fmt::format("c{}", l));
    }
    s += line + "\n";
  }
  s += "    " + servo + "\n    t = t + dt\n  end\n";
  // Rest-to-motion moves: hold at the move's start until t0, then the minimum-jerk profile.
  for (const RestToMotionMove& m : e.moves) {
    s += fmt::format("  q = {}\n  while t < {}:\n    {}\n    t = t + dt\n  end\n", pose(m.from),
                     num(m.t0), servo);
    s += fmt::format("  while t < {}:\n    x = (t - {}) / {}\n", num(m.t0 + m.duration), num(m.t0),
                     num(m.duration));
    s += "    r = x * x * x * (10.0 - 15.0 * x + 6.0 * x * x)\n";
    std::string q = "    q = [";
    for (int j = 0; j < 6; ++j)
      q += (j ? ", " : "") + num(m.from[j]) + term(m.displacement[j], "r");
    s += q + "]\n    " + servo + "\n    t = t + dt\n  end\n";
  }
  s += fmt::format("  q = {}\n  while t < {}:\n    {}\n    t = t + dt\n  end\n",
                   pose(e.fourier.start), num(e.duration), servo);
  s += "  stopj(2.0)\n  textmsg(\"ident excite: done\")\nend\nident_excite()\n";
  return s;
}

}  // namespace ident::excite
