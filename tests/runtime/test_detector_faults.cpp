// Fault injection into the runtime detector (ident::runtime alone): every kind
// of glitch a drive or a controller's clock delivers, stamped over two robots'
// states (UR10e model at rest in a gravity-loaded pose, and in smooth motion),
// 1 kHz. Each case checks what docs/detector.md "Faults" promises:
//   - every injected sample is flagged, with the fault's own bit;
//   - at most kMaxLost cycles after the fault ends are not usable (faulted or
//   not yet valid), and
//     from the first usable one on every cycle is usable;
//   - no collision is reported before the contact;
//   - a 40 N·m contact on joint 2, kMaxLost cycles after the fault ends, is
//   detected (isolated on
//     joint 2) no later than one cycle after the same contact on the same run
//     without the fault;
//   - no heap allocation in any of it (update() is noexcept: checked at compile
//   time).
// Set IDENT_FAULT_TABLE=1 to print the measured recovery per case
// (docs/detector.md's table).

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "../support/alloc_counter.hpp"
#include "../support/paths.hpp"
#include "ident/model/dynamics.hpp"
#include "ident/runtime/detector.hpp"

using namespace ident;
using namespace ident::runtime;
using Eigen::VectorXd;

namespace {

constexpr double kH = 0.001;       // s, 1 kHz
constexpr double kT0 = 100.0;      // s, the clock at sample 0 (room for a clock set back)
constexpr int kFault = 1000;       // index of the first faulty sample: the observer has settled
constexpr int kMaxLost = 5;        // the bound the suite asserts (cycles after the fault ends)
constexpr double kContact = 40.0;  // N·m on joint 2
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Sample {
  int k = 0;            // nominal index (the contact is defined on it)
  bool faulty = false;  // injected: must be flagged
  double t = 0.0;
  VectorXd q, dq, drive, dq_des;
};

using Stream = std::vector<Sample>;

/// Samples 0..N-1 of the robot holding q0 (moving = false) or following q0 +
/// 0.3 sin(2 t + j), with the drive torque of the inverse dynamics (no
/// friction, no contact).
Stream nominal(const RobotModel& model, bool moving, int N) {
  const int n = model.dof();
  DynamicsWorkspace ws(model);
  const VectorXd q0 = (VectorXd(6) << 0.0, -1.2, 1.1, -1.4, -1.57, 0.0).finished();
  Stream s(static_cast<std::size_t>(N));
  for (int k = 0; k < N; ++k) {
    const double tk = k * kH;
    VectorXd q = q0, dq = VectorXd::Zero(n), ddq = VectorXd::Zero(n);
    if (moving) {
      for (int j = 0; j < n; ++j) {
        q[j] += 0.3 * std::sin(2.0 * tk + j);
        dq[j] = 0.6 * std::cos(2.0 * tk + j);
        ddq[j] = -1.2 * std::sin(2.0 * tk + j);
      }
    }
    compute_inverse_dynamics(model, ws, q, dq, ddq);
    Sample& x = s[static_cast<std::size_t>(k)];
    x.k = k;
    x.t = kT0 + tk;
    x.q = q;
    x.dq = dq;
    x.drive = ws.tau;
    x.dq_des = dq;
  }
  return s;
}

struct Case {
  std::string name;
  std::uint32_t bit;                    // the fault bit every injected sample must carry
  std::function<void(Stream&)> inject;  // edits the nominal stream (from index kFault on)
};

Sample& at(Stream& s, int k) { return s[static_cast<std::size_t>(k)]; }

/// `len` samples from kFault on edited by `f`, marked faulty.
Case edit(std::string name, std::uint32_t bit, int len, std::function<void(Sample&, int)> f) {
  return {std::move(name), bit, [len, f](Stream& s) {
            for (int i = 0; i < len; ++i) {
              Sample& x = at(s, kFault + i);
              f(x, i);
              x.faulty = true;
            }
          }};
}

std::vector<Case> cases() {
  std::vector<Case> c;
  for (int len : {1, 10}) {
    const std::string l = " x" + std::to_string(len);
    c.push_back(edit("NaN t" + l, kFaultNonFinite, len, [](Sample& x, int) { x.t = kNaN; }));
    c.push_back(edit("NaN q" + l, kFaultNonFinite, len, [](Sample& x, int) { x.q[2] = kNaN; }));
    c.push_back(edit("NaN dq" + l, kFaultNonFinite, len, [](Sample& x, int) { x.dq[1] = kNaN; }));
    c.push_back(edit("inf dq" + l, kFaultNonFinite, len,
                     [](Sample& x, int) { x.dq[1] = std::numeric_limits<double>::infinity(); }));
    c.push_back(
        edit("NaN drive" + l, kFaultNonFinite, len, [](Sample& x, int) { x.drive[1] = kNaN; }));
    c.push_back(
        edit("NaN dq_des" + l, kFaultNonFinite, len, [](Sample& x, int) { x.dq_des[4] = kNaN; }));
  }
  for (int len : {50, 100}) {  // a drive dropout reported as NaN
    c.push_back(edit("NaN drive dropout x" + std::to_string(len), kFaultNonFinite, len,
                     [](Sample& x, int) { x.drive.setConstant(kNaN); }));
  }
  for (int len : {1, 10, 40, 60, 100}) {  // samples never delivered: a gap in time
    c.push_back({"dropout " + std::to_string(len) + " samples", kFaultNone,
                 [len](Stream& s) { s.erase(s.begin() + kFault, s.begin() + kFault + len); }});
  }
  c.push_back(
      edit("time back 0.5 s x1", kFaultTimeBackwards, 1, [](Sample& x, int) { x.t -= 0.5; }));
  c.push_back(
      edit("time back 0.5 s x2", kFaultTimeBackwards, 2, [](Sample& x, int) { x.t -= 0.5; }));
  c.push_back(edit("time forward 1 s x1", kFaultTimeJump, 1, [](Sample& x, int) { x.t += 1.0; }));
  c.push_back(edit("time forward 1 s x2", kFaultTimeJump, 2, [](Sample& x, int) { x.t += 1.0; }));
  c.push_back(edit("time forward 10 s x1", kFaultTimeJump, 1, [](Sample& x, int) { x.t += 10.0; }));
  c.push_back(edit("time repeated x1", kFaultTimeBackwards, 1,
                   [](Sample& x, int i) { x.t = kT0 + (kFault - 1) * kH + 0.0 * i; }));
  c.push_back(edit("time frozen x3", kFaultTimeBackwards, 3,
                   [](Sample& x, int) { x.t = kT0 + (kFault - 1) * kH; }));
  // A clock that was really set (the samples after it continue from the new
  // time): the first sample is flagged, then the observer restarts.
  c.push_back(edit("clock set forward 1 s", kFaultTimeJump, 1, [](Sample& x, int) { x.t += 1.0; }));
  c.back().inject = [inner = c.back().inject](Stream& s) {
    inner(s);
    for (std::size_t i = kFault + 1; i < s.size(); ++i) s[i].t += 1.0;
  };
  c.push_back(
      edit("clock set back 0.5 s", kFaultTimeBackwards, 1, [](Sample& x, int) { x.t -= 0.5; }));
  c.back().inject = [inner = c.back().inject](Stream& s) {
    inner(s);
    for (std::size_t i = kFault + 1; i < s.size(); ++i) s[i].t -= 0.5;
  };
  for (int j = 0; j < 6; ++j) {  // a differentiator spike, on every joint
    c.push_back(edit("dq spike 50 rad/s j" + std::to_string(j + 1), kFaultVelocity, 1,
                     [j](Sample& x, int) { x.dq[j] = 50.0; }));
  }
  c.push_back(
      edit("dq spike -50 rad/s j2 x5", kFaultVelocity, 5, [](Sample& x, int) { x.dq[1] = -50.0; }));
  c.push_back(
      edit("dq spike 10 rad/s j2 x1", kFaultVelocity, 1, [](Sample& x, int) { x.dq[1] = 10.0; }));
  c.push_back(
      edit("q glitch +1 rad j3 x1", kFaultPosition, 1, [](Sample& x, int) { x.q[2] += 1.0; }));
  c.push_back(
      edit("q glitch +0.2 rad j2 x2", kFaultPosition, 2, [](Sample& x, int) { x.q[1] += 0.2; }));
  c.push_back(edit("q reads zero x1", kFaultPosition, 1, [](Sample& x, int) { x.q.setZero(); }));
  c.push_back(edit("q reads zero x2", kFaultPosition, 2, [](Sample& x, int) { x.q.setZero(); }));
  // An encoder re-homed by +0.5 rad on the base joint (vertical axis: gravity
  // does not change).
  c.push_back(
      edit("q offset 0.5 rad j1 (kept)", kFaultPosition, 1, [](Sample& x, int) { x.q[0] += 0.5; }));
  c.back().inject = [inner = c.back().inject](Stream& s) {
    inner(s);
    for (std::size_t i = kFault + 1; i < s.size(); ++i) s[i].q[0] += 0.5;
  };
  c.push_back(
      edit("saturated j2 x1", kFaultSaturated, 1, [](Sample& x, int) { x.drive[1] = 330.0; }));
  c.push_back(
      edit("saturated j4 x20", kFaultSaturated, 20, [](Sample& x, int) { x.drive[3] = -54.0; }));
  return c;
}

struct Run {
  int flagged_wrong = 0;     // injected samples without their bit
  int lost = 0;              // unusable cycles after the fault ended
  bool relapse = false;      // an unusable cycle after a usable one (after the fault)
  int false_collisions = 0;  // collision before the contact
  int delay = -1;            // cycles from the contact's onset to its detection; -1: missed
  int isolated = 0;
  int restarts = 0;  // after the first sample
  std::size_t allocations = 0;
};

/// Feeds `s` to a fresh detector; the contact starts at nominal index kc.
Run run(const RobotModel& model, const DetectorConfig& cfg, const Stream& s, std::uint32_t bit,
        int kc) {
  FrictionSet f;
  f.joints.assign(6, JointFrictionParameters{});
  f.velocity_deadband = VectorXd::Constant(6, 0.01);
  Detector det(model, f, cfg);
  VectorXd drive = VectorXd::Zero(6);
  Run r;
  std::size_t end = 0;  // first delivered sample after the last injected one
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i].faulty) end = i + 1;
  }
  if (end == 0) {  // a gap: the first sample delivered after it
    while (end < s.size() && s[end].k < kFault) ++end;
  }
  bool usable_seen = false;
  test::AllocationCounter counter;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Sample& x = s[i];
    drive = x.drive;
    if (x.k >= kc) drive[1] += kContact;
    const DetectorOutput& o = det.update(x.t, x.q, x.dq, drive, x.dq_des);
    if (x.faulty && (o.faults & bit) == 0) ++r.flagged_wrong;
    if (i > 0 && o.restarted) ++r.restarts;
    const bool usable = o.faults == kFaultNone && o.valid;
    if (i >= end) {
      if (!usable && usable_seen) r.relapse = true;
      if (!usable && !usable_seen) ++r.lost;
      usable_seen = usable_seen || usable;
    }
    if (o.collision && x.k < kc) ++r.false_collisions;
    if (o.collision && x.k >= kc && r.delay < 0) {
      r.delay = x.k - kc;
      r.isolated = o.isolated;
    }
  }
  r.allocations = counter.count();
  return r;
}

}  // namespace

static_assert(noexcept(std::declval<Detector&>().update(0.0, std::declval<const VectorCRef&>(),
                                                        std::declval<const VectorCRef&>(),
                                                        std::declval<const VectorCRef&>(),
                                                        std::declval<const VectorCRef&>())),
              "Detector::update must be noexcept");

TEST_CASE(
    "every injected fault is flagged, costs at most 5 cycles, never a "
    "collision, and the next contact is seen as usual",
    "[runtime][faults][injection]") {
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  DetectorConfig cfg;
  cfg.thresholds = {VectorXd::Constant(6, 5.0), VectorXd::Constant(6, 5.0), VectorXd::Zero(6)};
  cfg.drive_limit =
      (VectorXd(6) << 330, 330, 150, 54, 54, 54).finished();  // robot.yaml torque_limit
  const bool table = std::getenv("IDENT_FAULT_TABLE") != nullptr;
  const int N = kFault + 400;
  for (const bool moving : {false, true}) {
    const Stream clean = nominal(model, moving, N);
    for (const Case& c : cases()) {
      Stream s = clean;
      c.inject(s);
      // The contact starts kMaxLost cycles after the fault ends (nominal
      // index).
      int k_end = kFault;
      for (const Sample& x : s) {
        if (x.faulty) k_end = x.k + 1;
      }
      if (c.bit == kFaultNone) {
        for (const Sample& x : s) {
          if (x.k >= kFault) {
            k_end = x.k;
            break;
          }
        }
      }
      const int kc = k_end + kMaxLost;
      const Run base = run(model, cfg, clean, kFaultNone, kc);
      const Run r = run(model, cfg, s, c.bit, kc);
      INFO((moving ? "moving: " : "at rest: ") << c.name << ": lost " << r.lost << ", delay "
                                               << r.delay << " (clean " << base.delay << ")");
      CHECK(r.flagged_wrong == 0);
      CHECK(r.lost <= kMaxLost);
      CHECK_FALSE(r.relapse);
      CHECK(r.false_collisions == 0);
      CHECK(base.delay >= 0);
      CHECK(r.delay >= 0);
      CHECK(r.delay <= base.delay + 1);
      CHECK(r.isolated == 2);
      CHECK(r.allocations == 0);
      CHECK(base.false_collisions == 0);
      if (table) {
        std::printf("%-8s %-28s lost %d  restarts %d  delay %d (clean %d)\n",
                    moving ? "moving" : "rest", c.name.c_str(), r.lost, r.restarts, r.delay,
                    base.delay);
      }
    }
  }
}

TEST_CASE(
    "without the plausibility checks a velocity spike is a false "
    "collision (the check is what prevents it)",
    "[runtime][faults]") {
  // The issue the checks fix, shown on the same run: one 50 rad/s sample on
  // joint 2 at rest.
  const RobotModel model = RobotModel::load(test::source_path("models/ur10e/robot.yaml"));
  DetectorConfig cfg;
  cfg.thresholds = {VectorXd::Constant(6, 5.0), VectorXd::Constant(6, 5.0), VectorXd::Zero(6)};
  Stream s = nominal(model, false, kFault + 100);
  at(s, kFault).dq[1] = 50.0;
  at(s, kFault).faulty = true;
  const int kc = kFault + 1000;  // no contact
  CHECK(run(model, cfg, s, kFaultVelocity, kc).false_collisions == 0);
  cfg.velocity_margin = 0.0;  // checks off
  CHECK(run(model, cfg, s, kFaultNone, kc).false_collisions > 0);
}

TEST_CASE(
    "a glitched time stamp is not adopted: the samples after it are used "
    "at once",
    "[runtime][faults]") {
  const RobotModel model = RobotModel::load(test::source_path("models/planar2/robot.yaml"));
  FrictionSet f;
  f.joints.assign(2, JointFrictionParameters{});
  f.velocity_deadband = VectorXd::Constant(2, 0.01);
  DetectorConfig c;
  c.thresholds = {VectorXd::Constant(2, 1.0), VectorXd::Constant(2, 1.0), VectorXd::Zero(2)};
  Detector det(model, f, c);
  const VectorXd z = VectorXd::Zero(2), g = (VectorXd(2) << -30.411, -5.886).finished();
  for (int k = 0; k < 10; ++k) det.update(0.001 * k, z, z, g, z);
  CHECK(det.update(1.010, z, z, g, z).faults == kFaultTimeJump);  // 1 s ahead, once
  const auto& o = det.update(0.011, z, z, g, z);                  // continues from 0.009
  CHECK(o.faults == kFaultNone);
  CHECK(o.valid);
  CHECK_FALSE(o.restarted);
  // A position 1 rad off, once, then back: flagged, then used.
  CHECK(det.update(0.012, (VectorXd(2) << 1.0, 0.0).finished(), z, g, z).faults == kFaultPosition);
  CHECK(det.update(0.013, z, z, g, z).valid);
  // Bad settings are refused.
  c.velocity_margin = 0.5;
  CHECK_THROWS_AS(Detector(model, f, c), std::invalid_argument);
  c.velocity_margin = 1.5;
  c.velocity_limit = VectorXd::Constant(3, 1.0);
  CHECK_THROWS_AS(Detector(model, f, c), std::invalid_argument);
}
