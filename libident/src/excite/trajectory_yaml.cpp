// traj.yaml read back (format ident-excite/1, written by format_trajectory_yaml).

#include <fmt/format.h>

#include <cmath>

#include "ident/excite/excitation.hpp"
#include "yaml/strict_yaml.hpp"

namespace ident::excite {

Excitation read_trajectory_yaml(const std::string& path, int dof) {
  const yaml::Node root = yaml::load_file(path);
  if (!root.is_map()) root.fail("expected a mapping (format: ident-excite/1)");
  root.check_keys({"format", "duration", "base_frequency", "periods", "harmonics", "start", "q0",
                   "joints", "moves", "design"});
  const yaml::Node format = root.get("format");
  if (format.as_string() != "ident-excite/1")
    format.fail(fmt::format("expected ident-excite/1, got '{}'", format.scalar()));
  Excitation e;
  const yaml::Node f = root.get("base_frequency");
  e.fourier.base_frequency = f.as_finite();
  if (!(e.fourier.base_frequency > 0.0)) f.fail("must be positive");
  const yaml::Node periods = root.get("periods");
  e.periods = static_cast<int>(periods.as_count());
  if (e.periods < 1) periods.fail("must be at least 1");
  const yaml::Node harmonics = root.get("harmonics");
  const std::size_t nh = harmonics.as_count();
  if (nh < 1) harmonics.fail("must be at least 1");
  e.fourier.start = root.get("start").as_vector();
  const std::size_t n = static_cast<std::size_t>(e.fourier.start.size());
  if (n == 0) root.get("start").fail("expected a list of joint positions");
  if (dof > 0 && n != static_cast<std::size_t>(dof))
    root.get("start").fail(fmt::format("the trajectory has {} joints, the robot has {}", n, dof));
  const yaml::Node joints = root.get("joints");
  joints.require_list(n, " (one entry per joint of 'start')");
  const Eigen::Index ni = static_cast<Eigen::Index>(n), nhi = static_cast<Eigen::Index>(nh);
  e.fourier.a.resize(ni, nhi);
  e.fourier.b.resize(ni, nhi);
  for (std::size_t j = 0; j < n; ++j) {
    const yaml::Node jn = joints.at(j);
    if (!jn.is_map()) jn.fail("expected a mapping with a and b");
    jn.check_keys({"a", "b"});
    const Eigen::Index ji = static_cast<Eigen::Index>(j);
    e.fourier.a.row(ji) = jn.get("a").as_vector(nh, " (one per harmonic)").transpose();
    e.fourier.b.row(ji) = jn.get("b").as_vector(nh, " (one per harmonic)").transpose();
  }
  if (const auto q0 = root.find("q0")) {
    const Eigen::VectorXd v = q0->as_vector(n, " (one per joint)");
    const Eigen::VectorXd expect = e.fourier.offset();
    for (Eigen::Index j = 0; j < ni; ++j)
      if (std::abs(v[j] - expect[j]) > 1e-6 * (1.0 + std::abs(expect[j])))
        q0->fail(
            fmt::format("joint {}: {} does not follow from start, b and base_frequency "
                        "(expected {:.9g})",
                        j + 1, v[j], expect[j]));
  }
  const yaml::Node duration = root.get("duration");
  e.duration = duration.as_finite();
  const double t_fourier = e.fourier_duration();
  if (e.duration < t_fourier - 1e-9)
    duration.fail(fmt::format("{} s is shorter than the Fourier part ({} periods of {} Hz)",
                              e.duration, e.periods, e.fourier.base_frequency));
  const yaml::Node moves = root.get("moves");
  if (!moves.is_sequence()) moves.fail("expected a list (may be empty: [])");
  double t_prev = t_fourier;
  for (std::size_t k = 0; k < moves.size(); ++k) {
    const yaml::Node m = moves.at(k);
    if (!m.is_map()) m.fail("expected a mapping with t0, duration, from, displacement");
    m.check_keys({"t0", "duration", "from", "displacement"});
    RestToMotionMove mv;
    const yaml::Node t0 = m.get("t0");
    mv.t0 = t0.as_finite();
    const yaml::Node md = m.get("duration");
    mv.duration = md.as_finite();
    if (!(mv.duration > 0.0)) md.fail("must be positive");
    if (mv.t0 < t_prev - 1e-9)
      t0.fail(fmt::format("{} s starts before the previous part ends ({} s)", mv.t0, t_prev));
    t_prev = mv.t0 + mv.duration;
    if (t_prev > e.duration + 1e-9)
      md.fail(fmt::format("the move ends at {} s, after the duration {} s", t_prev, e.duration));
    mv.from = m.get("from").as_vector(n, " (one per joint)");
    mv.displacement = m.get("displacement").as_vector(n, " (one per joint)");
    e.moves.push_back(std::move(mv));
  }
  return e;
}

}  // namespace ident::excite
