#include "app/flight/failsafe.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/alloc_counter.hpp"

namespace omav::flight {
namespace {

constexpr double kNmpcPeriod = 0.01;  // 100 Hz

FailsafeParams params() {
  FailsafeParams p;
  p.stale_state_periods = 3;
  p.nmpc_bad_cycles = 5;
  p.actuator_error_cycles = 10;
  p.actuator_disarm_cycles = 50;
  p.hold_timeout_s = 0.5;
  p.recovery_cycles = 0;  // latched unless a test says otherwise
  return p;
}

// The age class of a sample age_s old by the step's rule for these params (app/flight/state_age.hpp):
// stale after 3 NMPC periods, future beyond one allocation period.
SampleAge age_of(double age_s) {
  StateAgeRule r;
  r.stale_after_ns = 30'000'000;  // 3 NMPC periods of 10 ms
  r.future_tolerance_ns = 5'000'000;
  return classify_age(0, -static_cast<std::int64_t>(std::llround(age_s * 1e9)), r);
}

FailsafeInputs healthy(double t) {
  FailsafeInputs in;
  in.t_s = t;
  in.state_received = true;
  in.state_age = age_of(0.004);
  in.state_valid = true;
  return in;
}

struct Fixture : ::testing::Test {
  FailsafeMachine m{params()};
  double t = 0.0;
  ControlSource tick(FailsafeInputs in) {
    t += 0.005;
    in.t_s = t;
    return m.step(in);
  }
  void fly() {
    FailsafeInputs in = healthy(0);
    in.command = Command::kArm;
    ASSERT_EQ(tick(in), ControlSource::kIdle);
    in.command = Command::kTrack;
    ASSERT_EQ(tick(in), ControlSource::kNmpc);
    ASSERT_EQ(m.mode(), FlightMode::kTracking);
  }
};

using Failsafe = Fixture;

TEST_F(Failsafe, StartsDisarmedAndOutputsZeroRotors) {
  EXPECT_EQ(m.mode(), FlightMode::kDisarmed);
  EXPECT_EQ(tick(healthy(0)), ControlSource::kZero);
}

TEST_F(Failsafe, ArmWithFreshValidStateGoesArmedAtIdle) {
  FailsafeInputs in = healthy(0);
  in.command = Command::kArm;
  EXPECT_EQ(tick(in), ControlSource::kIdle);
  EXPECT_EQ(m.mode(), FlightMode::kArmed);
}

TEST_F(Failsafe, ArmWithoutStateIsRejected) {
  FailsafeInputs in;
  in.command = Command::kArm;
  EXPECT_EQ(tick(in), ControlSource::kZero);
  EXPECT_EQ(m.mode(), FlightMode::kDisarmed);
  EXPECT_EQ(m.rejected_commands(), 1u);
}

TEST_F(Failsafe, TrackWhileDisarmedIsRejected) {
  FailsafeInputs in = healthy(0);
  in.command = Command::kTrack;
  EXPECT_EQ(tick(in), ControlSource::kZero);
  EXPECT_EQ(m.rejected_commands(), 1u);
}

TEST_F(Failsafe, ArmedThenTrackGivesNmpcControl) { fly(); }

TEST_F(Failsafe, ArmedLosingTheStateDisarms) {
  FailsafeInputs in = healthy(0);
  in.command = Command::kArm;
  tick(in);
  FailsafeInputs bad = healthy(0);
  bad.state_valid = false;
  EXPECT_EQ(tick(bad), ControlSource::kZero);
  EXPECT_EQ(m.mode(), FlightMode::kDisarmed);
}

// Stale: older than 3 NMPC periods (30 ms). Exactly 30 ms is still fresh.
TEST_F(Failsafe, StateOlderThanThreeNmpcPeriodsEntersFailsafe) {
  fly();
  FailsafeInputs in = healthy(0);
  in.state_age = age_of(0.030);
  EXPECT_EQ(tick(in), ControlSource::kNmpc);
  in.state_age = age_of(0.0301);
  EXPECT_EQ(tick(in), ControlSource::kHoverHold);  // no usable state: hold hover
  EXPECT_EQ(m.mode(), FlightMode::kFailsafe);
  EXPECT_EQ(m.reason(), FailsafeReason::kStateStale);
}

// An invalid newest sample is withheld by the step: while the sample the controllers fly on
// is fresh, tracking goes on; once it is not, the failsafe names the invalid input.
TEST_F(Failsafe, InvalidStateEntersFailsafeOnceTheLastGoodSampleIsNoLongerFresh) {
  fly();
  FailsafeInputs in = healthy(0);
  in.state_valid = false;  // the step computes this from the valid flag and isfinite()
  EXPECT_EQ(tick(in), ControlSource::kNmpc);
  EXPECT_EQ(m.mode(), FlightMode::kTracking);
  in.state_age = age_of(0.0301);
  EXPECT_EQ(tick(in), ControlSource::kHoverHold);
  EXPECT_EQ(m.reason(), FailsafeReason::kStateInvalid);
}

// Issue 15: a sample stamped in the future is not fresh for ever: it is refused like a stale
// one (reason state_stale), so a forged or clock-jumped stamp cannot switch the failsafe off.
TEST_F(Failsafe, FutureStampedStateEntersTheStaleFailsafe) {
  fly();
  FailsafeInputs in = healthy(0);
  in.state_age = age_of(-0.005);  // one allocation period ahead: tolerated
  EXPECT_EQ(tick(in), ControlSource::kNmpc);
  in.state_age = age_of(-3600.0);  // an hour ahead
  EXPECT_EQ(tick(in), ControlSource::kHoverHold);
  EXPECT_EQ(m.reason(), FailsafeReason::kStateStale);
}

TEST_F(Failsafe, ArmWithAnInvalidNewestSampleIsRejected) {
  FailsafeInputs in = healthy(0);
  in.state_valid = false;
  in.command = Command::kArm;
  EXPECT_EQ(tick(in), ControlSource::kZero);
  EXPECT_EQ(m.mode(), FlightMode::kDisarmed);
  EXPECT_EQ(m.rejected_commands(), 1u);
}

TEST_F(Failsafe, StateReturningInFailsafeHandsControlToPd) {
  fly();
  FailsafeInputs in = healthy(0);
  in.state_age = age_of(0.05);
  EXPECT_EQ(tick(in), ControlSource::kHoverHold);
  EXPECT_EQ(tick(healthy(0)), ControlSource::kPd);
  EXPECT_EQ(m.mode(), FlightMode::kFailsafe);  // latched: not back to NMPC
}

TEST_F(Failsafe, NoUsableStateForTheHoldTimeoutDisarms) {
  fly();
  FailsafeInputs in = healthy(0);
  in.state_age = age_of(1.0);
  ControlSource s = tick(in);  // enters failsafe at this tick
  int ticks = 1;
  while (s == ControlSource::kHoverHold && ticks < 1000) {
    s = tick(in);
    ++ticks;
  }
  EXPECT_EQ(s, ControlSource::kZero);
  EXPECT_EQ(m.mode(), FlightMode::kDisarmed);
  EXPECT_EQ(m.reason(), FailsafeReason::kStateStale);  // kept for the log
  EXPECT_EQ(ticks, 101);  // 0.5 s / 5 ms = 100 ticks after entering
}

TEST_F(Failsafe, NmpcBadForMoreThanKCyclesHandsControlToPd) {
  fly();
  FailsafeInputs in = healthy(0);
  in.nmpc_bad_streak = 5;  // K = 5: not yet
  EXPECT_EQ(tick(in), ControlSource::kNmpc);
  in.nmpc_bad_streak = 6;
  EXPECT_EQ(tick(in), ControlSource::kPd);
  EXPECT_EQ(m.mode(), FlightMode::kFailsafe);
  EXPECT_EQ(m.reason(), FailsafeReason::kNmpcUnhealthy);
  in.nmpc_bad_streak = 0;  // NMPC recovers: PD keeps control until disarm
  EXPECT_EQ(tick(in), ControlSource::kPd);
}

TEST_F(Failsafe, ActuatorErrorsEnterFailsafeThenDisarmWhenTheyPersist) {
  fly();
  FailsafeInputs in = healthy(0);
  in.actuator_error_streak = 9;
  EXPECT_EQ(tick(in), ControlSource::kNmpc);
  in.actuator_error_streak = 10;
  EXPECT_EQ(tick(in), ControlSource::kPd);
  EXPECT_EQ(m.reason(), FailsafeReason::kActuatorError);
  in.actuator_error_streak = 49;
  EXPECT_EQ(tick(in), ControlSource::kPd);
  in.actuator_error_streak = 50;
  EXPECT_EQ(tick(in), ControlSource::kZero);
  EXPECT_EQ(m.mode(), FlightMode::kDisarmed);
}

TEST_F(Failsafe, NonFiniteOutputEntersFailsafeWithPd) {
  fly();
  FailsafeInputs in = healthy(0);
  in.output_invalid = true;
  EXPECT_EQ(tick(in), ControlSource::kPd);
  EXPECT_EQ(m.reason(), FailsafeReason::kOutputInvalid);
}

TEST_F(Failsafe, ShutdownSignalDisarmsFromEveryModeAndStaysDisarmed) {
  for (int start = 0; start < 4; ++start) {
    FailsafeMachine mm{params()};
    FailsafeInputs in = healthy(0.1);
    if (start >= 1) { in.command = Command::kArm; mm.step(in); }
    if (start >= 2) { in.command = Command::kTrack; mm.step(in); }
    if (start >= 3) { in.command = Command::kNone; in.nmpc_bad_streak = 100; mm.step(in); }
    ASSERT_EQ(static_cast<int>(mm.mode()), start);
    FailsafeInputs sig = healthy(0.2);
    sig.shutdown = true;
    EXPECT_EQ(mm.step(sig), ControlSource::kZero);
    EXPECT_EQ(mm.mode(), FlightMode::kDisarmed);
    FailsafeInputs rearm = healthy(0.3);
    rearm.command = Command::kArm;  // after a shutdown signal, arming is refused
    EXPECT_EQ(mm.step(rearm), ControlSource::kZero);
  }
}

TEST_F(Failsafe, DisarmCommandFromFailsafeDisarmsAndRearmClearsTheReason) {
  fly();
  FailsafeInputs in = healthy(0);
  in.nmpc_bad_streak = 10;
  tick(in);
  ASSERT_EQ(m.mode(), FlightMode::kFailsafe);
  FailsafeInputs d = healthy(0);
  d.command = Command::kDisarm;
  EXPECT_EQ(tick(d), ControlSource::kZero);
  EXPECT_EQ(m.mode(), FlightMode::kDisarmed);
  FailsafeInputs a = healthy(0);
  a.command = Command::kArm;
  EXPECT_EQ(tick(a), ControlSource::kIdle);
  EXPECT_EQ(m.reason(), FailsafeReason::kNone);
}

TEST_F(Failsafe, StateOrNmpcFailsafeRecoversAfterEnoughHealthyTicks) {
  FailsafeParams p = params();
  p.recovery_cycles = 4;
  for (int which = 0; which < 2; ++which) {
    FailsafeMachine mm{p};
    FailsafeInputs in = healthy(0.0);
    in.command = Command::kArm;
    mm.step(in);
    in.command = Command::kTrack;
    mm.step(in);
    FailsafeInputs bad = healthy(0.01);
    if (which == 0) bad.state_age = age_of(0.1);
    else bad.nmpc_bad_streak = 6;
    mm.step(bad);
    ASSERT_EQ(mm.mode(), FlightMode::kFailsafe);
    FailsafeInputs ok = healthy(0.02);
    EXPECT_EQ(mm.step(ok), ControlSource::kPd);
    EXPECT_EQ(mm.step(ok), ControlSource::kPd);
    mm.step(bad);  // a relapse restarts the count
    EXPECT_EQ(mm.step(ok), ControlSource::kPd);
    EXPECT_EQ(mm.step(ok), ControlSource::kPd);
    EXPECT_EQ(mm.step(ok), ControlSource::kPd);
    EXPECT_EQ(mm.step(ok), ControlSource::kNmpc);  // 4th consecutive healthy tick
    EXPECT_EQ(mm.mode(), FlightMode::kTracking);
    EXPECT_EQ(mm.recoveries(), 1u);
    EXPECT_EQ(mm.reason(), which == 0 ? FailsafeReason::kStateStale : FailsafeReason::kNmpcUnhealthy);
  }
}

TEST_F(Failsafe, ActuatorFailsafeIsLatchedEvenWithRecoveryEnabled) {
  FailsafeParams p = params();
  p.recovery_cycles = 2;
  FailsafeMachine mm{p};
  FailsafeInputs in = healthy(0.0);
  in.command = Command::kArm;
  mm.step(in);
  in.command = Command::kTrack;
  mm.step(in);
  FailsafeInputs bad = healthy(0.01);
  bad.actuator_error_streak = 10;
  mm.step(bad);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(mm.step(healthy(0.02)), ControlSource::kPd);
  EXPECT_EQ(mm.mode(), FlightMode::kFailsafe);
}

TEST_F(Failsafe, StepNeverAllocates) {
  test::HeapGuard g;
  fly();
  FailsafeInputs in = healthy(0);
  in.nmpc_bad_streak = 10;
  for (int i = 0; i < 100; ++i) tick(in);
  EXPECT_EQ(g.count(), 0u);
}

}  // namespace
}  // namespace omav::flight
