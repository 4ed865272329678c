// The flight modes (app/flight/mode_machine.hpp) through the real flight step, in lock-step,
// with a kinematic vehicle that follows the step's own reference exactly (on a ground at
// z = 0): every mode transition, every refusal and its reason, every pre-arm check, every row of
// the failsafe table (docs/flight-modes.md), continuity when a reference is replaced, the
// trajectory slots in use, and no heap in any of it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "app/flight/flight_step.hpp"
#include "core/allocation/radial_geometry.hpp"
#include "core/control/pd_controller.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav::flight {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kAlloc = 5 * kMs;
constexpr double kPi = 3.14159265358979323846;

RigidBodyParams model() {
  RigidBodyParams m;
  m.mass_kg = 4.5;
  m.J_B_kg_m2 = Vec3(0.10, 0.10, 0.18).asDiagonal();
  return m;
}

PlatformGeometry geometry() {
  RadialLayout L;
  RotorModel r;
  return radial_geometry(L, r, 3.0);
}

// Plans the hover wrench; can be told to fail or to plan a non-finite wrench.
class ScriptedController final : public WrenchController {
 public:
  ControllerStatus compute(const ControllerInput& in, WrenchTrajectory& out) noexcept override {
    out.t0_s = in.t_s;
    out.w0 = hover_wrench(model(), in.x.q_WB);
    // Finite, so the control step passes it on, but beyond what the allocation can represent:
    // its rotor commands overflow (the output guard's case).
    if (huge_output) out.w0.f_B_N.x() = 1e308;
    out.wdot = Vec6::Zero();
    out.segment_s = 0.01;
    out.valid = true;
    return status;
  }
  const char* name() const noexcept override { return "scripted"; }
  ControllerStatus status{ControllerStatus::kOk};
  bool huge_output{false};
};

class RecordingOutput final : public hal::ActuatorOutput {
 public:
  hal::OutputStatus write(const hal::ActuatorCommand& cmd) noexcept override {
    last = cmd;
    return fail ? hal::OutputStatus::kBusError : hal::OutputStatus::kOk;
  }
  hal::ActuatorCommand last;
  bool fail{false};
};

// A scenario that stops being finite at t_bad (the "reference failed" row).
class BreakingReference final : public Reference {
 public:
  ReferencePoint evaluate(double t) const noexcept override {
    ReferencePoint r;
    r.p_W_m = Vec3(0.1 * t, 0.0, 1.0);
    r.v_W_m_s = Vec3(0.1, 0.0, 0.0);
    if (t >= t_bad) r.p_W_m.x() = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  const char* name() const noexcept override { return "breaking"; }
  double t_bad{std::numeric_limits<double>::infinity()};
};

FailsafeParams failsafe() {
  FailsafeParams p;  // as config/omav.yaml
  p.stale_state_periods = 3;
  p.nmpc_bad_cycles = 5;
  p.actuator_error_cycles = 10;
  p.actuator_disarm_cycles = 200;
  p.hold_timeout_s = 1.0;
  p.recovery_cycles = 100;
  return p;
}

ModeParams modes() {
  ModeParams p;  // as config/omav.yaml
  p.plan.margin = 0.8;
  p.plan.min_duration_s = 1.0;
  p.plan.max_duration_s = 20.0;
  p.bounds.f_min_B_N = Vec3(-40.0, -40.0, -20.0);
  p.bounds.f_max_B_N = Vec3(40.0, 40.0, 90.0);
  p.bounds.tau_max_B_Nm = Vec3::Constant(6.0);
  p.bounds.fdot_max_B_N_s = Vec3::Constant(200.0);
  p.bounds.taudot_max_B_Nm_s = Vec3::Constant(40.0);
  return p;
}

// A trajectory at z = 1 along x: p = A (1 − cos(π t / T)), from rest; `to_rest` ends at rest
// (t ∈ [0, T]), otherwise it ends at full speed (t ∈ [0, T/2]).
std::unique_ptr<SampledTrajectory> line(double A, double T, bool to_rest, double y = 0.0) {
  std::vector<TrajectorySample> s;
  const double end = to_rest ? T : T / 2.0;
  for (double t = 0.0; t <= end + 1e-9; t += 0.02) {
    TrajectorySample p;
    p.t_s = t;
    p.p_W_m = Vec3(A * (1.0 - std::cos(kPi * t / T)), y, 1.0);
    s.push_back(p);
  }
  auto tr = std::make_unique<SampledTrajectory>();
  EXPECT_TRUE(tr->assign(s.data(), s.size(), SampleColumns{}).ok());
  return tr;
}

OperatorCommand cmd(OperatorVerb v) {
  OperatorCommand c;
  c.verb = v;
  return c;
}
OperatorCommand takeoff(double h) {
  OperatorCommand c = cmd(OperatorVerb::kTakeoff);
  c.takeoff_height_m = h;
  return c;
}
OperatorCommand go_to(const Vec3& p, double yaw) {
  OperatorCommand c = cmd(OperatorVerb::kGoto);
  c.goto_p_W_m = p;
  c.goto_attitude = OperatorCommand::GotoAttitude::kYaw;
  c.goto_yaw_rad = yaw;
  return c;
}
OperatorCommand track(int slot) {
  OperatorCommand c = cmd(OperatorVerb::kTrack);
  c.track_slot = slot;
  std::strcpy(c.track_file, "/tmp/line.csv");
  return c;
}

// A kinematic vehicle on a ground at z = 0: it follows the flight step's reference exactly while
// flying (`follow`), stays where it is otherwise; samples every 5 ms, control every 10 ms.
struct Rig {
  Allocator allocator{geometry()};
  ScriptedController ctrl;
  PdController pd{model(), PdGains{}, WrenchLimits{}};
  RecordingOutput out;
  std::unique_ptr<SampledTrajectory> traj[3];
  TrajectorySlots slots;
  BreakingReference scenario;
  std::unique_ptr<FlightStep> step;
  std::int64_t now{0};
  std::uint32_t seq{0};
  RigidBodyState x;
  bool follow{true};
  bool ground{true};
  bool send_samples{true};
  int invalid_every{0};     // every n-th sample invalid (0: none)
  bool control_half{true};  // run the control half (acknowledges the reference)
  TrajectoryMsg msg;
  bool msg_new{false};
  AllocationOutput last;

  explicit Rig(ModeParams mp = modes(), bool with_scenario = false) {
    traj[0] = line(1.0, 4.0, true);
    traj[1] = line(1.0, 4.0, false, 0.5);
    traj[2] = line(0.5, 4.0, true, -0.5);
    for (int i = 0; i < 3; ++i) slots.slot[static_cast<std::size_t>(i)] = traj[i].get();
    slots.n = 3;
    FlightStepParams p;
    p.failsafe = failsafe();
    p.model = model();
    p.modes = mp;
    step = std::make_unique<FlightStep>(
        p, FlightParts{&ctrl, nullptr, &pd, &allocator, with_scenario ? &scenario : nullptr, &out, nullptr, &slots});
  }
  double t_flight() const {
    const StateEstimate e = step->estimate();
    return e.flying ? hal::flight_time_s(now, e.takeoff_ns) : 0.0;
  }
  const ModeReference& ref() const { return step->modes().reference(); }

  hal::StateMeasurement sample() {
    hal::StateMeasurement m;
    m.stamp_ns = now;
    m.seq = ++seq;
    m.valid = !(invalid_every > 0 && seq % static_cast<std::uint32_t>(invalid_every) == 0);
    m.x = x;
    return m;
  }
  void move() {
    if (!follow || !step->estimate().flying) return;
    const ReferencePoint r = ref().evaluate(t_flight());
    x.p_W_m = r.p_W_m;
    x.q_WB = r.q_WB;
    x.v_B_m_s = r.q_WB.conjugate() * r.v_W_m_s;
    x.w_B_rad_s = r.w_B_rad_s;
    if (ground && x.p_W_m.z() < 0.0) {
      x.p_W_m.z() = 0.0;
      x.v_B_m_s.setZero();
    }
  }
  AllocationOutput tick(const OperatorCommand* op = nullptr, Command c = Command::kNone, bool shutdown = false) {
    move();
    if (send_samples) step->observe(now, sample());
    if (control_half && (now / kAlloc) % 2 == 0) {
      msg = step->control(now, step->estimate()).msg;
      step->prepare_control();
      msg_new = true;
    }
    AllocationInput in;
    in.trajectory = msg_new ? &msg : nullptr;
    in.command = c;
    in.op = op;
    in.shutdown = shutdown;
    last = step->allocate(now, in);
    msg_new = false;
    now += kAlloc;
    return last;
  }
  CommandReply send(const OperatorCommand& c) {
    tick(&c);
    EXPECT_TRUE(last.replied);
    return last.reply;
  }
  void run_s(double s) {
    for (int k = 0; k < static_cast<int>(std::lround(s / 0.005)); ++k) tick();
  }
  // Until the flight mode is m (at most s seconds); true if reached.
  bool until(Mode m, double s) {
    for (int k = 0; k < static_cast<int>(std::lround(s / 0.005)); ++k)
      if (tick().status.flight_mode == m) return true;
    return last.status.flight_mode == m;
  }
  // Samples fill the pre-arm window, arm, take off 1 m, reach hold.
  void airborne() {
    run_s(1.1);
    ASSERT_TRUE(send(cmd(OperatorVerb::kArm)).accepted()) << last.reply.detail;
    ASSERT_TRUE(send(takeoff(1.0)).accepted()) << last.reply.detail;
    ASSERT_TRUE(until(Mode::kHold, 10.0));
  }
};

std::string detail(const CommandReply& r) { return r.detail; }

void expect_same_sample(const ReferencePoint& a, const ReferencePoint& b, const char* what) {
  EXPECT_LT((a.p_W_m - b.p_W_m).norm(), 1e-12) << what;
  EXPECT_LT((a.v_W_m_s - b.v_W_m_s).norm(), 1e-9) << what;
  EXPECT_LT((a.a_W_m_s2 - b.a_W_m_s2).norm(), 1e-8) << what;
  EXPECT_LT((a.j_W_m_s3 - b.j_W_m_s3).norm(), 1e-6) << what;
  EXPECT_LT(a.q_WB.angularDistance(b.q_WB), 1e-12) << what;
  EXPECT_LT((a.w_B_rad_s - b.w_B_rad_s).norm(), 1e-9) << what;
  EXPECT_LT((a.wdot_B_rad_s2 - b.wdot_B_rad_s2).norm(), 1e-8) << what;
}

// ---- transitions ---------------------------------------------------------------------------

TEST(FlightModes, ArmTakeoffHoldGotoTrackLandTouchdownIsTheWholeCycle) {
  Rig r;
  r.run_s(1.1);
  EXPECT_EQ(r.last.status.flight_mode, Mode::kDisarmed);
  EXPECT_EQ(r.last.source, ControlSource::kZero);
  CommandReply a = r.send(cmd(OperatorVerb::kArm));
  EXPECT_TRUE(a.accepted()) << a.detail;
  EXPECT_EQ(r.last.status.flight_mode, Mode::kArmed);
  EXPECT_EQ(r.last.source, ControlSource::kIdle);

  a = r.send(takeoff(1.5));
  ASSERT_TRUE(a.accepted()) << a.detail;
  EXPECT_EQ(r.last.status.flight_mode, Mode::kTakeoff);
  EXPECT_TRUE(r.last.took_off);
  EXPECT_EQ(r.last.source, ControlSource::kNmpc);
  ASSERT_TRUE(r.until(Mode::kHold, 10.0));
  EXPECT_NEAR(r.x.p_W_m.z(), 1.5, 1e-9) << "at the top of the climb";
  EXPECT_EQ(r.last.status.reference, ReferenceKind::kTakeoff) << "the climb holds at its top";

  a = r.send(go_to(Vec3(1.0, 0.5, 1.2), 0.5));
  ASSERT_TRUE(a.accepted()) << a.detail;
  EXPECT_EQ(r.last.status.flight_mode, Mode::kGoto);
  ASSERT_TRUE(r.until(Mode::kHold, 20.0));
  EXPECT_LT((r.x.p_W_m - Vec3(1.0, 0.5, 1.2)).norm(), 1e-9);
  EXPECT_NEAR(euler_zyx(r.x.q_WB).x(), 0.5, 1e-9);

  a = r.send(track(0));
  ASSERT_TRUE(a.accepted()) << a.detail;
  EXPECT_EQ(r.last.status.flight_mode, Mode::kTrack);
  EXPECT_EQ(r.last.status.reference, ReferenceKind::kTrack);
  ASSERT_TRUE(r.until(Mode::kHold, 20.0)) << "the trajectory ends and stops";
  EXPECT_LT((r.x.p_W_m - Vec3(2.0, 0.0, 1.0)).norm(), 1e-6) << "at rest at its last point";

  a = r.send(cmd(OperatorVerb::kLand));
  ASSERT_TRUE(a.accepted()) << a.detail;
  EXPECT_EQ(r.last.status.flight_mode, Mode::kLand);
  ASSERT_TRUE(r.until(Mode::kDisarmed, 20.0));
  EXPECT_EQ(r.last.status.mode_cause, ModeCause::kTouchdown);
  EXPECT_EQ(r.last.status.mode, FlightMode::kDisarmed);
  EXPECT_EQ(r.x.p_W_m.z(), 0.0);
  EXPECT_FALSE(r.out.last.armed);
  // Touchdown: about 3.3 s of descent from 1 m at 0.3 m/s, contact, then 0.5 s: not before.
  EXPECT_GE(r.last.status.mode_changes, 8u);

  // A second flight from where it landed.
  r.run_s(1.1);
  ASSERT_TRUE(r.send(cmd(OperatorVerb::kArm)).accepted()) << r.last.reply.detail;
  ASSERT_TRUE(r.send(takeoff(0.5)).accepted()) << r.last.reply.detail;
  ASSERT_TRUE(r.until(Mode::kHold, 10.0));
  EXPECT_LT((r.x.p_W_m - Vec3(2.0, 0.0, 0.5)).norm(), 1e-6);
}

TEST(FlightModes, DisarmFromArmedAndEveryFlyingSwitchAreAccepted) {
  Rig r;
  r.run_s(1.1);
  ASSERT_TRUE(r.send(cmd(OperatorVerb::kArm)).accepted());
  CommandReply a = r.send(cmd(OperatorVerb::kDisarm));
  EXPECT_TRUE(a.accepted()) << a.detail;
  EXPECT_EQ(r.last.status.flight_mode, Mode::kDisarmed);
  EXPECT_EQ(r.last.source, ControlSource::kZero);
  EXPECT_FALSE(r.out.last.armed);
  // takeoff → land → hold (an operator landing can be aborted) → track → goto → land.
  r.run_s(0.1);
  ASSERT_TRUE(r.send(cmd(OperatorVerb::kArm)).accepted());
  ASSERT_TRUE(r.send(takeoff(1.0)).accepted());
  r.run_s(1.0);
  a = r.send(cmd(OperatorVerb::kLand));
  EXPECT_TRUE(a.accepted()) << a.detail;
  EXPECT_EQ(r.last.status.flight_mode, Mode::kLand);
  r.run_s(0.5);
  a = r.send(cmd(OperatorVerb::kHold));
  EXPECT_TRUE(a.accepted()) << a.detail;
  EXPECT_EQ(r.last.status.flight_mode, Mode::kHold);
  a = r.send(track(0));
  EXPECT_TRUE(a.accepted()) << a.detail;
  EXPECT_EQ(r.last.status.flight_mode, Mode::kTrack);
  r.run_s(0.5);
  a = r.send(go_to(Vec3(0.5, 0.5, 1.5), 0.3));
  EXPECT_TRUE(a.accepted()) << a.detail;
  EXPECT_EQ(r.last.status.flight_mode, Mode::kGoto);
  r.run_s(0.5);
  a = r.send(cmd(OperatorVerb::kLand));
  EXPECT_TRUE(a.accepted()) << a.detail;
  EXPECT_EQ(r.last.status.flight_mode, Mode::kLand);
  ASSERT_TRUE(r.until(Mode::kDisarmed, 20.0));
  EXPECT_EQ(r.last.status.mode_cause, ModeCause::kTouchdown);
  EXPECT_EQ(r.last.status.commands_refused, 0u);
}

TEST(FlightModes, TouchdownNeedsContactForTheWholeTimeAndHoldsTheDescentMeanwhile) {
  Rig r;
  r.airborne();
  ASSERT_TRUE(r.send(cmd(OperatorVerb::kLand)).accepted());
  // Descend until the vehicle meets the ground and the reference passes it by min_lag.
  while (!r.step->modes().ground_contact() && r.t_flight() < 20.0) r.tick();
  ASSERT_TRUE(r.step->modes().ground_contact());
  const double t_contact = r.t_flight();
  const double z_held = r.ref().evaluate(r.t_flight()).p_W_m.z();
  EXPECT_LT(z_held, -0.05 + 1e-9);
  EXPECT_GT(z_held, -0.05 - 0.3 * 0.005 - 1e-9) << "held within one tick of the descent past min_lag";
  EXPECT_EQ(r.ref().kind(), ReferenceKind::kHold);
  (void)t_contact;
  int n = 1;
  while (r.tick().status.flight_mode != Mode::kDisarmed && n < 400) ++n;
  EXPECT_NEAR(n * 0.005, 0.5, 0.0051) << "touchdown.time_s of contact";
  EXPECT_EQ(r.last.status.mode_cause, ModeCause::kTouchdown);
}

TEST(FlightModes, AVehicleThatKeepsDescendingIsNeverTouchedDown) {
  Rig r;
  r.airborne();
  r.ground = false;  // no floor: it follows the descent for ever
  ASSERT_TRUE(r.send(cmd(OperatorVerb::kLand)).accepted());
  r.run_s(15.0);
  EXPECT_EQ(r.last.status.flight_mode, Mode::kLand);
  EXPECT_LT(r.x.p_W_m.z(), -2.0);
}

TEST(FlightModes, HoldStopsAMovingReferenceAtTheCommandsPose) {
  Rig r;
  r.airborne();
  ASSERT_TRUE(r.send(track(0)).accepted());
  r.run_s(2.0);  // mid-trajectory, moving at ~0.8 m/s
  const double ts = r.t_flight();
  const ReferencePoint before = r.ref().evaluate(ts);
  ASSERT_GT(before.v_W_m_s.norm(), 0.3);
  ASSERT_TRUE(r.send(cmd(OperatorVerb::kHold)).accepted()) << r.last.reply.detail;
  const ReferencePoint after = r.ref().evaluate(ts);
  EXPECT_LT((after.p_W_m - before.p_W_m).norm(), 1e-12);
  EXPECT_LT((after.v_W_m_s - before.v_W_m_s).norm(), 1e-9);
  ASSERT_TRUE(r.until(Mode::kHold, 0.01));
  r.run_s(25.0);
  EXPECT_LT((r.x.p_W_m - before.p_W_m).norm(), 1e-9) << "back at rest where hold was commanded";
  EXPECT_LT(r.x.v_B_m_s.norm(), 1e-9);
}

// ---- refusals ---------------------------------------------------------------------------------

TEST(FlightModes, EveryCommandTheModeDoesNotTakeIsRefusedWithItsReason) {
  Rig r;
  r.run_s(1.1);
  for (OperatorVerb v : {OperatorVerb::kTakeoff, OperatorVerb::kLand, OperatorVerb::kHold, OperatorVerb::kGoto,
                         OperatorVerb::kTrack, OperatorVerb::kDisarm}) {
    OperatorCommand c = v == OperatorVerb::kTrack ? track(0) : cmd(v);
    if (v == OperatorVerb::kTakeoff) c.takeoff_height_m = 1.0;
    const CommandReply a = r.send(c);
    EXPECT_EQ(a.refusal, CommandRefusal::kInvalidInMode) << static_cast<int>(v) << ": " << a.detail;
    EXPECT_NE(detail(a).find("disarmed"), std::string::npos) << a.detail;
    EXPECT_EQ(r.last.status.flight_mode, Mode::kDisarmed);
  }
  ASSERT_TRUE(r.send(cmd(OperatorVerb::kArm)).accepted());
  CommandReply a = r.send(cmd(OperatorVerb::kArm));
  EXPECT_EQ(a.refusal, CommandRefusal::kInvalidInMode);
  EXPECT_NE(detail(a).find("already armed"), std::string::npos) << a.detail;
  for (OperatorVerb v : {OperatorVerb::kLand, OperatorVerb::kHold, OperatorVerb::kGoto, OperatorVerb::kTrack}) {
    a = r.send(v == OperatorVerb::kTrack ? track(0) : cmd(v));
    EXPECT_EQ(a.refusal, CommandRefusal::kInvalidInMode) << a.detail;
    EXPECT_NE(detail(a).find("take off first"), std::string::npos) << a.detail;
  }
  a = r.send(takeoff(10.5));  // max_takeoff_height_m 10
  EXPECT_EQ(a.refusal, CommandRefusal::kBadArgument) << a.detail;
  EXPECT_NE(detail(a).find("flight.takeoff.max_height_m"), std::string::npos) << a.detail;
  EXPECT_EQ(r.last.status.flight_mode, Mode::kArmed);

  ASSERT_TRUE(r.send(takeoff(1.0)).accepted());
  a = r.send(takeoff(1.0));
  EXPECT_EQ(a.refusal, CommandRefusal::kInvalidInMode);
  EXPECT_NE(detail(a).find("already flying"), std::string::npos) << a.detail;
  a = r.send(cmd(OperatorVerb::kDisarm));
  EXPECT_EQ(a.refusal, CommandRefusal::kInvalidInMode);
  EXPECT_NE(detail(a).find("land first"), std::string::npos) << a.detail;
  a = r.send(cmd(OperatorVerb::kArm));
  EXPECT_EQ(a.refusal, CommandRefusal::kInvalidInMode);
  a = r.send(track(7));
  EXPECT_EQ(a.refusal, CommandRefusal::kBadArgument) << a.detail;
  EXPECT_NE(detail(a).find("slot 7"), std::string::npos) << a.detail;
  EXPECT_EQ(r.last.status.flight_mode, Mode::kTakeoff) << "refusals change nothing";
  ASSERT_TRUE(r.send(cmd(OperatorVerb::kLand)).accepted());
  a = r.send(cmd(OperatorVerb::kLand));
  EXPECT_EQ(a.refusal, CommandRefusal::kInvalidInMode);
  EXPECT_NE(detail(a).find("already landing"), std::string::npos) << a.detail;
  EXPECT_GE(r.last.status.commands_refused, 14u);
}

TEST(FlightModes, AGotoBeyondTheBoundsIsRefusedAsInfeasibleNamingTheBound) {
  ModeParams mp = modes();
  mp.plan.max_duration_s = 2.0;
  Rig r(mp);
  r.airborne();
  const Vec3 p0 = r.ref().evaluate(r.t_flight()).p_W_m;
  const CommandReply a = r.send(go_to(Vec3(50.0, 0.0, 1.0), 0.0));  // 50 m in 2 s
  EXPECT_EQ(a.refusal, CommandRefusal::kInfeasible) << a.detail;
  EXPECT_NE(detail(a).find("_B_N"), std::string::npos) << "names the bound: " << a.detail;
  EXPECT_NE(detail(a).find("beyond"), std::string::npos) << a.detail;
  EXPECT_EQ(r.last.status.flight_mode, Mode::kHold);
  r.run_s(1.0);
  EXPECT_LT((r.ref().evaluate(r.t_flight()).p_W_m - p0).norm(), 1e-12) << "the reference is unchanged";
  OperatorCommand nanc = go_to(Vec3(std::nan(""), 0.0, 1.0), 0.0);
  EXPECT_EQ(r.send(nanc).refusal, CommandRefusal::kBadArgument);
}

TEST(FlightModes, PrearmChecksNameEachFailingCheck) {
  // No state at all.
  {
    Rig r;
    r.send_samples = false;
    r.run_s(1.1);
    const CommandReply a = r.send(cmd(OperatorVerb::kArm));
    EXPECT_EQ(a.refusal, CommandRefusal::kPrearmFailed);
    EXPECT_EQ(a.prearm_failures & kPrearmNoState, kPrearmNoState);
    EXPECT_NE(detail(a).find("no_state"), std::string::npos) << a.detail;
    EXPECT_EQ(r.last.status.flight_mode, Mode::kDisarmed);
  }
  // The window is not full yet, then one withheld sample in it.
  {
    Rig r;
    r.run_s(0.5);
    CommandReply a = r.send(cmd(OperatorVerb::kArm));
    EXPECT_EQ(a.refusal, CommandRefusal::kPrearmFailed);
    EXPECT_EQ(a.prearm_failures, static_cast<std::uint32_t>(kPrearmStateStream)) << a.detail;
    EXPECT_NE(detail(a).find("state_stream"), std::string::npos) << a.detail;
    r.run_s(1.0);
    r.invalid_every = 1;
    r.tick();
    r.invalid_every = 0;
    r.run_s(0.5);
    a = r.send(cmd(OperatorVerb::kArm));
    EXPECT_EQ(a.prearm_failures, static_cast<std::uint32_t>(kPrearmStateStream)) << a.detail;
    r.run_s(0.6);  // the withheld sample has left the window
    EXPECT_TRUE(r.send(cmd(OperatorVerb::kArm)).accepted()) << r.last.reply.detail;
  }
  // Moving, rotating.
  {
    Rig r;
    r.x.v_B_m_s = Vec3(0.2, 0.0, 0.0);
    r.run_s(1.1);
    CommandReply a = r.send(cmd(OperatorVerb::kArm));
    EXPECT_EQ(a.prearm_failures, static_cast<std::uint32_t>(kPrearmNotAtRest)) << a.detail;
    EXPECT_NE(detail(a).find("not_at_rest"), std::string::npos);
    r.x.v_B_m_s.setZero();
    r.x.w_B_rad_s = Vec3(0.0, 0.0, 0.2);
    r.run_s(0.1);
    EXPECT_EQ(r.send(cmd(OperatorVerb::kArm)).prearm_failures, static_cast<std::uint32_t>(kPrearmNotAtRest));
    r.x.w_B_rad_s.setZero();
    r.run_s(0.1);  // at rest now, but not over the whole window (prearm.window_s 1 s)
    EXPECT_EQ(r.send(cmd(OperatorVerb::kArm)).prearm_failures, static_cast<std::uint32_t>(kPrearmNotAtRest));
    r.run_s(0.85);
    EXPECT_EQ(r.send(cmd(OperatorVerb::kArm)).prearm_failures, static_cast<std::uint32_t>(kPrearmNotAtRest));
    r.run_s(0.1);
    EXPECT_TRUE(r.send(cmd(OperatorVerb::kArm)).accepted()) << r.last.reply.detail;
  }
  // One fast sample in the window (a bump, or the first milliseconds of a fall): still refused.
  {
    Rig r;
    r.run_s(1.1);
    r.x.v_B_m_s = Vec3(0.0, 0.0, -0.5);
    r.tick();
    r.x.v_B_m_s.setZero();
    r.run_s(0.5);
    EXPECT_EQ(r.send(cmd(OperatorVerb::kArm)).prearm_failures, static_cast<std::uint32_t>(kPrearmNotAtRest));
    r.run_s(0.6);
    EXPECT_TRUE(r.send(cmd(OperatorVerb::kArm)).accepted()) << r.last.reply.detail;
  }
  // Actuators not taking commands.
  {
    Rig r;
    r.out.fail = true;
    r.run_s(1.1);
    const CommandReply a = r.send(cmd(OperatorVerb::kArm));
    EXPECT_EQ(a.prearm_failures, static_cast<std::uint32_t>(kPrearmActuators)) << a.detail;
    EXPECT_NE(detail(a).find("actuators"), std::string::npos);
  }
  // A scenario that is not finite, and a shutdown in progress.
  {
    Rig r(modes(), true);
    r.scenario.t_bad = 0.0;
    r.run_s(1.1);
    CommandReply a = r.send(cmd(OperatorVerb::kArm));
    EXPECT_EQ(a.prearm_failures, static_cast<std::uint32_t>(kPrearmReference)) << a.detail;
    r.scenario.t_bad = 1e9;
    OperatorCommand arm = cmd(OperatorVerb::kArm);
    r.tick(&arm, Command::kNone, true);
    EXPECT_EQ(r.last.reply.prearm_failures, static_cast<std::uint32_t>(kPrearmSupervisor)) << r.last.reply.detail;
    EXPECT_NE(detail(r.last.reply).find("shutting_down"), std::string::npos);
  }
}

// ---- kill, shutdown ---------------------------------------------------------------------------

TEST(FlightModes, KillGivesZeroRotorCommandsInTheSameTickFromEveryMode) {
  for (Mode m : {Mode::kArmed, Mode::kTakeoff, Mode::kHold, Mode::kGoto, Mode::kTrack, Mode::kLand}) {
    Rig r;
    r.run_s(1.1);
    ASSERT_TRUE(r.send(cmd(OperatorVerb::kArm)).accepted());
    if (m != Mode::kArmed) { ASSERT_TRUE(r.send(takeoff(1.0)).accepted()); }
    if (m != Mode::kArmed && m != Mode::kTakeoff) { ASSERT_TRUE(r.until(Mode::kHold, 10.0)); }
    if (m == Mode::kGoto) { ASSERT_TRUE(r.send(go_to(Vec3(1, 0, 1), 0)).accepted()); }
    if (m == Mode::kTrack) { ASSERT_TRUE(r.send(track(0)).accepted()); }
    if (m == Mode::kLand) { ASSERT_TRUE(r.send(cmd(OperatorVerb::kLand)).accepted()); }
    r.run_s(0.1);
    ASSERT_EQ(r.last.status.flight_mode, m);
    ASSERT_TRUE(r.out.last.armed);
    const CommandReply a = r.send(cmd(OperatorVerb::kKill));
    EXPECT_TRUE(a.accepted()) << a.detail;
    EXPECT_FALSE(r.out.last.armed) << to_string(m) << ": the kill tick's own HAL write is zero";
    for (double w : r.out.last.rotor_speed_rad_s) EXPECT_EQ(w, 0.0);
    EXPECT_EQ(r.last.source, ControlSource::kZero);
    EXPECT_EQ(r.last.status.flight_mode, Mode::kDisarmed);
    EXPECT_EQ(r.last.status.mode_cause, ModeCause::kKill);
  }
}

TEST(FlightModes, KillIsAcceptedInFailsafeWhereOtherCommandsAreRefused) {
  Rig r;
  r.airborne();
  r.ctrl.status = ControllerStatus::kFailed;
  r.run_s(0.2);
  ASSERT_EQ(r.last.status.mode, FlightMode::kFailsafe);
  CommandReply a = r.send(go_to(Vec3(1, 0, 1), 0));
  EXPECT_EQ(a.refusal, CommandRefusal::kInvalidInMode);
  EXPECT_NE(detail(a).find("failsafe active (nmpc_unhealthy)"), std::string::npos) << a.detail;
  EXPECT_TRUE(r.send(cmd(OperatorVerb::kKill)).accepted());
  EXPECT_FALSE(r.out.last.armed);
}

TEST(FlightModes, ShutdownInFlightGivesZeroAtOnce) {
  Rig r;
  r.airborne();
  r.tick(nullptr, Command::kNone, true);
  EXPECT_EQ(r.last.source, ControlSource::kZero);
  EXPECT_FALSE(r.out.last.armed);
  EXPECT_EQ(r.last.status.flight_mode, Mode::kDisarmed);
  EXPECT_EQ(r.last.status.mode_cause, ModeCause::kSupervisorDisarm);
}

// ---- the failsafe table (docs/flight-modes.md), one test per row -------------------------------

TEST(FailsafeTable, NmpcUnhealthyHoldsWithThePdAtTheReferencePoseThenRecoversToTheNmpcInHold) {
  Rig r;
  r.airborne();
  ASSERT_TRUE(r.send(track(0)).accepted());
  r.run_s(1.5);  // moving
  r.ctrl.status = ControllerStatus::kFailed;
  int k = 0;
  while (r.tick().status.mode != FlightMode::kFailsafe && k++ < 100) {
  }
  EXPECT_EQ(r.last.status.reason, FailsafeReason::kNmpcUnhealthy);
  EXPECT_EQ(r.last.status.flight_mode, Mode::kHold);
  EXPECT_EQ(r.last.status.mode_cause, ModeCause::kNmpcFailsafe);
  EXPECT_EQ(r.last.status.reference, ReferenceKind::kGoto) << "a stop, not a jump";
  EXPECT_EQ(r.last.source, ControlSource::kPd);
  const double t_fail = r.t_flight();
  const ReferencePoint at = r.ref().evaluate(t_fail);
  EXPECT_GT(at.v_W_m_s.norm(), 0.1) << "the stop starts at the moving reference's sample";
  EXPECT_GE(r.step->modes().reference().settled_s() - (t_fail - 0.005), 2.0 - 1e-9) << "failsafe_min_duration_s";
  r.run_s(1.0);
  EXPECT_EQ(r.last.source, ControlSource::kPd);
  r.ctrl.status = ControllerStatus::kOk;
  r.run_s(1.0);  // recovery_cycles = 100 healthy ticks
  EXPECT_EQ(r.last.status.mode, FlightMode::kTracking);
  EXPECT_EQ(r.last.source, ControlSource::kNmpc);
  EXPECT_EQ(r.last.status.flight_mode, Mode::kHold) << "recovered into the hold, not back onto the trajectory";
}

// The output guard's row: the allocation made a non-finite command (blocked before the HAL).
// The real chain cannot produce one without a broken allocator (the control step refuses
// non-finite plans, the PD and the hover hold are finite), so the supervisor's side is
// failsafe_test.cpp's NonFiniteOutputEntersFailsafeWithPd and the mode machine's reaction is
// driven here directly: a stop into hold, latched (no recovery in the supervisor).
TEST(FailsafeTable, NonFiniteOutputHoldsAtTheReferencePose) {
  ModeMachine mm(modes(), model(), nullptr);
  RigidBodyState x;
  x.p_W_m = Vec3(0.0, 0.0, 0.0);
  ModeInputs in;
  in.state_usable = true;
  in.x = &x;
  CommandReply rep;
  OperatorCommand c = cmd(OperatorVerb::kArm);
  ASSERT_EQ(mm.command(&c, in, &rep), Command::kArm);
  mm.update(in, FlightMode::kArmed, FailsafeReason::kNone);
  in.supervisor = FlightMode::kArmed;
  c = takeoff(1.0);
  ASSERT_EQ(mm.command(&c, in, &rep), Command::kTrack) << rep.detail;
  in.flying = true;
  in.t_s = 1.0;  // climbing
  mm.update(in, FlightMode::kTracking, FailsafeReason::kNone);
  in.supervisor = FlightMode::kTracking;
  const ReferencePoint at = mm.reference().evaluate(2.0);
  ASSERT_GT(at.v_W_m_s.z(), 0.1);
  in.t_s = 2.0;
  mm.update(in, FlightMode::kFailsafe, FailsafeReason::kOutputInvalid);
  EXPECT_EQ(mm.mode(), Mode::kHold);
  EXPECT_EQ(mm.cause(), ModeCause::kOutputFailsafe);
  EXPECT_EQ(mm.reference().kind(), ReferenceKind::kGoto);
  expect_same_sample(at, mm.reference().evaluate(2.0), "the stop starts at the reference");
  const ReferencePoint end = mm.reference().evaluate(100.0);
  EXPECT_LT((end.p_W_m - at.p_W_m).norm(), 1e-12) << "and comes back to rest at its pose";
  EXPECT_EQ(end.v_W_m_s.norm(), 0.0);
}

TEST(FailsafeTable, ActuatorErrorsLandWithOnlyKillAcceptedAndDisarmWhenTheyPersist) {
  Rig r;
  r.airborne();
  r.ground = false;  // no touchdown: the errors decide
  r.out.fail = true;
  r.run_s(0.1);
  EXPECT_EQ(r.last.status.reason, FailsafeReason::kActuatorError);
  EXPECT_EQ(r.last.status.flight_mode, Mode::kLand);
  EXPECT_EQ(r.last.status.mode_cause, ModeCause::kActuatorFailsafe);
  EXPECT_EQ(r.last.source, ControlSource::kPd);
  const CommandReply a = r.send(cmd(OperatorVerb::kHold));
  EXPECT_EQ(a.refusal, CommandRefusal::kInvalidInMode);
  EXPECT_NE(detail(a).find("failsafe landing"), std::string::npos) << a.detail;
  int k = 0;
  while (r.tick().status.mode != FlightMode::kDisarmed && k++ < 400) {
  }
  EXPECT_GE(r.last.status.output_errors, 200u) << "actuator_disarm_cycles";
  EXPECT_LE(r.last.status.output_errors, 202u);
  EXPECT_EQ(r.last.source, ControlSource::kZero);
}

TEST(FailsafeTable, ADegradedStateStreamLandsWithTheNmpc) {
  Rig r;
  r.airborne();
  r.invalid_every = 2;  // every other sample invalid: the controllers still fly on the rest
  r.run_s(0.55);        // 27.5 % of the 1 s window withheld: not yet degraded (30 %)
  EXPECT_EQ(r.last.status.flight_mode, Mode::kHold);
  r.run_s(0.1);
  EXPECT_EQ(r.last.status.flight_mode, Mode::kLand);
  EXPECT_EQ(r.last.status.mode_cause, ModeCause::kStateDegraded);
  EXPECT_TRUE(r.last.status.state_degraded);
  EXPECT_EQ(r.last.source, ControlSource::kNmpc) << "the state is still usable";
  EXPECT_EQ(r.send(go_to(Vec3(1, 0, 1), 0)).refusal, CommandRefusal::kInvalidInMode);
  ASSERT_TRUE(r.until(Mode::kDisarmed, 15.0));
  EXPECT_EQ(r.last.status.mode_cause, ModeCause::kTouchdown);
}

TEST(FailsafeTable, AFewWithheldSamplesAreNotDegraded) {
  Rig r;
  r.airborne();
  r.invalid_every = 10;  // 10 % < max_withheld_fraction 30 %
  r.run_s(3.0);
  EXPECT_EQ(r.last.status.flight_mode, Mode::kHold);
  EXPECT_FALSE(r.last.status.state_degraded);
}

TEST(FailsafeTable, AReferenceThatStopsBeingFiniteHoldsTheLastFinitePose) {
  Rig r(modes(), true);
  r.run_s(1.1);
  ASSERT_TRUE(r.send(cmd(OperatorVerb::kArm)).accepted());
  r.x.p_W_m = Vec3(0, 0, 1);
  r.scenario.t_bad = 2.0;
  r.tick(nullptr, Command::kTrack);  // the shell's "fly the scenario" (omav_sim, --arm auto)
  ASSERT_TRUE(r.last.took_off);
  ASSERT_EQ(r.last.status.flight_mode, Mode::kTrack);
  EXPECT_EQ(r.last.status.reference, ReferenceKind::kScenario);
  r.run_s(2.5);
  EXPECT_EQ(r.last.status.flight_mode, Mode::kHold);
  EXPECT_EQ(r.last.status.mode_cause, ModeCause::kReferenceInvalid);
  const ReferencePoint h = r.ref().evaluate(r.t_flight());
  EXPECT_NEAR(h.p_W_m.x(), 0.1 * 2.0, 0.1 * 0.0051) << "the last finite sample (one tick before t_bad)";
  EXPECT_TRUE(reference_point_valid(h));
  EXPECT_TRUE(r.x.p_W_m.allFinite());
}

TEST(FailsafeTable, LosingTheStateHoldsTheHoverWrenchAndTheModeResumesWhenItReturns) {
  Rig r;
  r.airborne();
  ASSERT_TRUE(r.send(track(0)).accepted());
  r.run_s(0.5);
  r.send_samples = false;
  r.run_s(0.2);
  EXPECT_EQ(r.last.status.mode, FlightMode::kFailsafe);
  EXPECT_EQ(r.last.status.reason, FailsafeReason::kStateStale);
  EXPECT_EQ(r.last.source, ControlSource::kHoverHold);
  EXPECT_EQ(r.last.status.flight_mode, Mode::kTrack) << "no reference change for a state gap";
  r.send_samples = true;
  r.run_s(0.1);
  EXPECT_EQ(r.last.source, ControlSource::kPd);
  r.run_s(0.6);
  EXPECT_EQ(r.last.source, ControlSource::kNmpc);
  EXPECT_EQ(r.last.status.flight_mode, Mode::kTrack);
}

TEST(FailsafeTable, NoStateForTheHoldTimeoutGivesZero) {
  Rig r;
  r.airborne();
  r.send_samples = false;
  int k = 0;
  while (r.tick().source != ControlSource::kZero && k++ < 400) {
  }
  EXPECT_NEAR(k * 0.005, 0.03 + 1.0, 0.0051) << "stale after 3 NMPC periods, then hold_timeout_s";
  EXPECT_EQ(r.last.status.flight_mode, Mode::kDisarmed);
  EXPECT_EQ(r.last.status.mode_cause, ModeCause::kSupervisorDisarm);
}

// ---- references ---------------------------------------------------------------------------------


TEST(FlightModes, ATrajectoryReplacedMidFlightLeavesNoJump) {
  Rig r;
  r.airborne();
  ASSERT_TRUE(r.send(track(0)).accepted());
  r.run_s(2.0);
  const double ts = r.t_flight();
  const ReferencePoint before = r.ref().evaluate(ts);
  ASSERT_GT(before.v_W_m_s.norm(), 0.3);
  ASSERT_TRUE(r.send(track(2)).accepted()) << r.last.reply.detail;
  expect_same_sample(before, r.ref().evaluate(ts), "at the switch");
  // ... and the new reference is trajectory 2 (its t = 0 at the switch) once the blend is over
  // ("on the trajectory after T s").
  const std::string d = detail(r.last.reply);
  const double blend_s = std::strtod(d.c_str() + d.find("after ") + 6, nullptr);
  EXPECT_GE(blend_s, 1.0);
  r.run_s(blend_s + 0.1);
  const double t = r.t_flight();
  const ReferencePoint want = r.traj[2]->evaluate(t - ts);
  EXPECT_LT((r.ref().evaluate(t).p_W_m - want.p_W_m).norm(), 1e-9);
  // The vehicle is where the reference was at the start of the last tick.
  EXPECT_LT((r.x.p_W_m - r.traj[2]->evaluate(t - 0.005 - ts).p_W_m).norm(), 1e-9);
}

// The streamed-trajectory interface (a planner's stamp): t = 0 at a given runtime time.
TEST(FlightModes, ATrajectoryStartsAtItsGivenTimeInTheFutureOrThePast) {
  for (double offset_s : {3.0, -1.0}) {
    Rig r;
    r.airborne();
    OperatorCommand c = track(2);  // from rest at (0, -0.5, 1) to (1, -0.5, 1) in 4 s
    const std::int64_t t0_ns = r.now + hal::s_to_ns(offset_s);
    c.track_t0_ns = t0_ns;
    ASSERT_TRUE(r.send(c).accepted()) << r.last.reply.detail;
    const double t0 = hal::flight_time_s(t0_ns, r.step->estimate().takeoff_ns);
    if (offset_s > 0.0) {  // brought to the first pose, held there until t0
      r.run_s(offset_s - 0.2);
      const ReferencePoint w = r.ref().evaluate(r.t_flight());
      EXPECT_LT((w.p_W_m - Vec3(0.0, -0.5, 1.0)).norm(), 1e-9) << w.p_W_m.transpose();
      EXPECT_LT(w.v_W_m_s.norm(), 1e-9);
    }
    r.run_s(offset_s > 0.0 ? 3.0 : 2.0);  // on it (blend over), before its end at t0 + 4 s
    const double t = r.t_flight();
    EXPECT_LT((r.ref().evaluate(t).p_W_m - r.traj[2]->evaluate(t - t0).p_W_m).norm(), 1e-9) << offset_s;
  }
  // A trajectory that is already over is refused.
  Rig r;
  r.airborne();
  OperatorCommand c = track(2);
  c.track_t0_ns = r.now - hal::s_to_ns(10.0);
  const CommandReply a = r.send(c);
  EXPECT_EQ(a.refusal, CommandRefusal::kBadArgument);
  EXPECT_NE(detail(a).find("has ended"), std::string::npos) << a.detail;
}

TEST(FlightModes, ATrajectoryEndingInMotionIsStoppedAtItsLastPoseInsideTheBounds) {
  Rig r;
  r.airborne();
  ASSERT_TRUE(r.send(track(1)).accepted());
  const double t0 = r.t_flight() - 0.005;
  const double t_end = t0 + r.traj[1]->end_s();
  const ReferencePoint end = r.traj[1]->evaluate(r.traj[1]->end_s());
  ASSERT_GT(end.v_W_m_s.norm(), 0.7) << "ends at full speed";
  const ModeReference& ref = r.ref();
  expect_same_sample(end, ref.evaluate(t_end), "the stop starts at the end sample");
  EXPECT_EQ(ref.evaluate(t_end - 0.5).p_W_m.y(), 0.5) << "before it: the trajectory";
  ASSERT_TRUE(r.until(Mode::kHold, 10.0));
  EXPECT_GE(r.t_flight(), t_end + 1.0 - 1e-9) << "min_duration_s";
  EXPECT_LT((r.x.p_W_m - end.p_W_m).norm(), 1e-6) << "at rest at the last point";
  EXPECT_LT(r.x.v_B_m_s.norm(), 1e-9);
  // Inside margin × bounds all along (the plan's own check, sampled again here).
  for (double t = t_end; t < t_end + 3.0; t += 0.01) {
    const BoundUse u = bound_use(wrench_demand(model(), ref.evaluate(t)), modes().bounds.scaled(0.8), t);
    EXPECT_LE(u.ratio, 1.0 + 1e-9) << t;
  }
}

TEST(FlightModes, ASlotStaysInUseUntilTheControlHalfHasLeftIt) {
  Rig r;
  r.airborne();
  ASSERT_TRUE(r.send(track(0)).accepted());
  r.run_s(0.1);
  EXPECT_EQ(r.last.status.slots_in_use, 1u);
  r.control_half = false;  // the control half is slow: has not seen the switch yet
  ASSERT_TRUE(r.send(track(2)).accepted());
  r.run_s(0.05);
  EXPECT_EQ(r.last.status.slots_in_use, 1u | 4u) << "slot 0 may still be read by the control half";
  r.control_half = true;
  r.run_s(0.05);
  EXPECT_EQ(r.last.status.slots_in_use, 4u);
  ASSERT_TRUE(r.send(cmd(OperatorVerb::kHold)).accepted());
  r.run_s(0.05);
  EXPECT_EQ(r.last.status.slots_in_use, 0u);
}

TEST(FlightModes, EveryModeCommandPlanAndFailsafeIsHeapFree) {
  Rig r;
  r.run_s(1.1);
  omav::test::HeapGuard g;
  r.send(cmd(OperatorVerb::kTakeoff));  // refused
  r.send(cmd(OperatorVerb::kArm));
  r.send(takeoff(1.0));
  r.until(Mode::kHold, 10.0);
  r.send(go_to(Vec3(1, 1, 1), 1.0));
  r.run_s(1.0);
  r.send(track(1));
  r.run_s(1.0);
  r.send(track(2));
  r.run_s(0.5);
  r.ctrl.status = ControllerStatus::kFailed;
  r.run_s(0.3);
  r.ctrl.status = ControllerStatus::kOk;
  r.run_s(1.0);
  r.send(cmd(OperatorVerb::kLand));
  r.until(Mode::kDisarmed, 20.0);
  EXPECT_EQ(r.last.status.mode_cause, ModeCause::kTouchdown);
  EXPECT_EQ(g.count(), 0u);
}

}  // namespace
}  // namespace omav::flight
