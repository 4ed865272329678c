// CAN actuator HAL: frames per tick, mapping from config, drop policy, NaN rejection,
// heartbeat, telemetry health (silence, ESC errors, tilt tracking), heap freedom.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "drivers/can_hal/actuator_telemetry.hpp"
#include "drivers/can_hal/can_actuator_output.hpp"
#include "drivers/dronecan/can_id.hpp"
#include "drivers/dronecan/messages.hpp"
#include "drivers/dronecan/reassembler.hpp"
#include "tests/support/alloc_counter.hpp"

namespace dc = omav::drivers::dronecan;
namespace ch = omav::drivers::can_hal;
using omav::hal::OutputStatus;

namespace {

struct FakeClock : omav::hal::Clock {
  std::int64_t t{1'000'000'000};
  std::int64_t now_ns() const noexcept override { return t; }
};

struct CaptureSink : ch::FrameSink {
  std::vector<dc::CanFrame> frames;
  int refuse_after{-1};  // accept this many frames, then refuse
  ch::TxResult refusal{ch::TxResult::kQueueFull};
  CaptureSink() { frames.reserve(10000); }
  ch::TxResult send(const dc::CanFrame& f) noexcept override {
    if (refuse_after == 0) return refusal;
    if (refuse_after > 0) --refuse_after;
    frames.push_back(f);
    return ch::TxResult::kSent;
  }
};

ch::CanActuatorParams params() {
  ch::CanActuatorParams p;
  p.node_id = 100;
  p.n_rotors = 12;
  p.n_esc_slots = 12;
  for (int r = 0; r < 12; ++r) {
    p.esc_index[static_cast<std::size_t>(r)] = 11 - r;             // reversed wiring
    p.direction[static_cast<std::size_t>(r)] = (r % 2 == 0) ? 1 : -1;
  }
  p.speed_min_rad_s = 100.0;
  p.speed_max_rad_s = 1100.0;
  p.raw_min = 1000;
  p.raw_max = 8000;
  p.n_servos = 6;
  for (int u = 0; u < 6; ++u) {
    p.actuator_id[static_cast<std::size_t>(u)] = 20 + u;
    p.servo_sign[static_cast<std::size_t>(u)] = u == 5 ? -1 : 1;
    p.servo_offset_rad[static_cast<std::size_t>(u)] = u == 4 ? 0.5 : 0.0;
  }
  p.telemetry_required = false;
  return p;
}

omav::hal::ActuatorCommand command(double base) {
  omav::hal::ActuatorCommand c;
  c.armed = true;
  c.n_units = 6;
  c.n_rotors = 12;
  for (int r = 0; r < 12; ++r) c.rotor_speed_rad_s[static_cast<std::size_t>(r)] = base + 50.0 * r;
  for (int u = 0; u < 6; ++u) c.tilt_rad[static_cast<std::size_t>(u)] = 0.25 * (u - 2);
  return c;
}

struct Decoded {
  std::vector<dc::RawCommand> raw;
  std::vector<dc::ArrayCommand> arr;
  std::vector<dc::NodeStatus> status;
};

Decoded decode_all(const std::vector<dc::CanFrame>& frames) {
  Decoded d;
  dc::Reassembler rx;
  dc::RxTransfer t;
  std::int64_t now = 0;
  for (const auto& f : frames) {
    now += 1000;
    if (!rx.accept(f, now, t)) continue;
    EXPECT_EQ(t.source_node, 100);
    if (t.type->id == dc::kEscRawCommand.id) {
      dc::RawCommand m;
      EXPECT_TRUE(dc::decode(t.payload, t.length, m));
      d.raw.push_back(m);
    } else if (t.type->id == dc::kActuatorArrayCommand.id) {
      dc::ArrayCommand m;
      EXPECT_TRUE(dc::decode(t.payload, t.length, m));
      d.arr.push_back(m);
    } else if (t.type->id == dc::kNodeStatus.id) {
      dc::NodeStatus m;
      EXPECT_TRUE(dc::decode(t.payload, t.length, m));
      d.status.push_back(m);
    }
  }
  return d;
}

}  // namespace

TEST(CanActuatorOutput, OneTickIsOneRawCommandAndOneArrayCommandOfFourFramesEach) {
  FakeClock clk;
  CaptureSink sink;
  ch::CanActuatorOutput out(params(), sink, clk, nullptr);
  ASSERT_EQ(out.write(command(300)), OutputStatus::kOk);
  // 4 RawCommand + 4 ArrayCommand + 1 NodeStatus (first heartbeat at the first tick).
  ASSERT_EQ(sink.frames.size(), 9u);
  int raw = 0, arr = 0;
  for (const auto& f : sink.frames) {
    raw += dc::parse_id(f.id).data_type_id == 1030;
    arr += dc::parse_id(f.id).data_type_id == 1010;
  }
  EXPECT_EQ(raw, 4);
  EXPECT_EQ(arr, 4);
  EXPECT_EQ(dc::parse_id(sink.frames[0].id).priority, 4);
  EXPECT_EQ(dc::parse_id(sink.frames[4].id).priority, 5);
}

TEST(CanActuatorOutput, RotorSpeedsMapToRawCommandsThroughConfiguredSlotsAndDirections) {
  FakeClock clk;
  CaptureSink sink;
  const auto p = params();
  ch::CanActuatorOutput out(p, sink, clk, nullptr);
  auto c = command(300);
  c.rotor_speed_rad_s[0] = 0.0;     // stopped -> 0
  c.rotor_speed_rad_s[1] = 50.0;    // below min -> raw_min
  c.rotor_speed_rad_s[2] = 2000.0;  // above max -> raw_max
  ASSERT_EQ(out.write(c), OutputStatus::kOk);
  const Decoded d = decode_all(sink.frames);
  ASSERT_EQ(d.raw.size(), 1u);
  ASSERT_EQ(d.raw[0].n, 12);
  for (int r = 0; r < 12; ++r) {
    const double w = c.rotor_speed_rad_s[static_cast<std::size_t>(r)];
    // Independent expectation: linear map (100 rad/s -> 1000, 1100 rad/s -> 8000) = 1000 + 7 (w - 100).
    double expect = w <= 0 ? 0 : 1000 + 7.0 * (std::min(std::max(w, 100.0), 1100.0) - 100.0);
    expect *= (r % 2 == 0) ? 1 : -1;
    EXPECT_EQ(d.raw[0].cmd[static_cast<std::size_t>(11 - r)], static_cast<int>(std::lround(expect))) << "rotor " << r;
  }
}

TEST(CanActuatorOutput, TiltsBecomePositionCommandsWithIdsSignsAndOffsets) {
  FakeClock clk;
  CaptureSink sink;
  ch::CanActuatorOutput out(params(), sink, clk, nullptr);
  const auto c = command(300);
  ASSERT_EQ(out.write(c), OutputStatus::kOk);
  const Decoded d = decode_all(sink.frames);
  ASSERT_EQ(d.arr.size(), 1u);
  ASSERT_EQ(d.arr[0].n, 6);
  for (int u = 0; u < 6; ++u) {
    const auto& cm = d.arr[0].commands[static_cast<std::size_t>(u)];
    EXPECT_EQ(cm.actuator_id, 20 + u);
    EXPECT_EQ(cm.command_type, 1);  // POSITION
    const double a = 0.25 * (u - 2);
    const double expect = (u == 5 ? -a : a) + (u == 4 ? 0.5 : 0.0);
    EXPECT_NEAR(cm.command_value, expect, 1e-3);  // float16: 11-bit mantissa
  }
}

TEST(CanActuatorOutput, DisarmedZerosEveryEscAndServosHold) {
  FakeClock clk;
  CaptureSink sink;
  ch::CanActuatorOutput out(params(), sink, clk, nullptr);
  ASSERT_EQ(out.write(command(300)), OutputStatus::kOk);
  auto c = command(600);
  c.armed = false;
  for (int u = 0; u < 6; ++u) c.tilt_rad[static_cast<std::size_t>(u)] = 1.0;  // ignored
  ASSERT_EQ(out.write(c), OutputStatus::kOk);
  const Decoded d = decode_all(sink.frames);
  ASSERT_EQ(d.raw.size(), 2u);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(d.raw[1].cmd[static_cast<std::size_t>(i)], 0);
  for (int u = 0; u < 6; ++u)
    EXPECT_EQ(d.arr[1].commands[static_cast<std::size_t>(u)].command_value,
              d.arr[0].commands[static_cast<std::size_t>(u)].command_value);
}

TEST(CanActuatorOutput, NonFiniteOrMissizedCommandsSendNothing) {
  FakeClock clk;
  CaptureSink sink;
  ch::CanActuatorOutput out(params(), sink, clk, nullptr);
  auto c = command(300);
  c.rotor_speed_rad_s[7] = std::nan("");
  EXPECT_EQ(out.write(c), OutputStatus::kDropped);
  c = command(300);
  c.tilt_rad[3] = INFINITY;
  EXPECT_EQ(out.write(c), OutputStatus::kDropped);
  c = command(300);
  c.n_rotors = 8;
  EXPECT_EQ(out.write(c), OutputStatus::kDropped);
  EXPECT_TRUE(sink.frames.empty());
  EXPECT_EQ(out.counters().invalid_commands.load(), 3u);
}

TEST(CanActuatorOutput, FullQueueDropsTheRestOfThatTransferOnly) {
  FakeClock clk;
  CaptureSink sink;
  sink.refuse_after = 2;  // two RawCommand frames pass, then the queue is full
  ch::CanActuatorOutput out(params(), sink, clk, nullptr);
  EXPECT_EQ(out.write(command(300)), OutputStatus::kDropped);
  EXPECT_EQ(sink.frames.size(), 2u);  // nothing after the refused frame in this tick
  EXPECT_EQ(out.counters().transfers_dropped.load(), 3u);  // raw, array, node status
  sink.refuse_after = -1;
  clk.t += 5'000'000;
  EXPECT_EQ(out.write(command(300)), OutputStatus::kOk);  // next tick recovers
  const Decoded d = decode_all(sink.frames);
  EXPECT_EQ(d.raw.size(), 1u);  // the partial transfer never completes
  EXPECT_EQ(d.arr.size(), 1u);
}

// A sink that records each send_batch() call (what SocketCanSink turns into one sendmmsg)
// and may refuse from a given frame index of the batch on.
struct BatchSink : ch::FrameSink {
  std::vector<std::size_t> batch_sizes;
  std::vector<dc::CanFrame> frames;
  int single_sends{0};
  long refuse_from{-1};  // index within a batch of the first refused frame (-1: none)
  ch::TxResult refusal{ch::TxResult::kQueueFull};
  BatchSink() {
    batch_sizes.reserve(1000);
    frames.reserve(10000);
  }
  ch::TxResult send(const dc::CanFrame& f) noexcept override {
    ++single_sends;
    frames.push_back(f);
    return ch::TxResult::kSent;
  }
  std::size_t send_batch(const dc::CanFrame* f, std::size_t n, ch::TxResult* why) noexcept override {
    batch_sizes.push_back(n);
    std::size_t k = n;
    if (refuse_from >= 0 && static_cast<std::size_t>(refuse_from) < n) k = static_cast<std::size_t>(refuse_from);
    for (std::size_t i = 0; i < k; ++i) frames.push_back(f[i]);
    *why = k == n ? ch::TxResult::kSent : refusal;
    return k;
  }
};

struct CountingClock : omav::hal::Clock {
  mutable int reads{0};
  std::int64_t t{1'000'000'000};
  std::int64_t now_ns() const noexcept override {
    ++reads;
    return t;
  }
};

struct StampPlusOffset : ch::CommandClock {
  std::int64_t offset{0};
  std::int64_t now_ns(const omav::hal::ActuatorCommand& c) const noexcept override {
    return c.stamp_ns > 0 ? c.stamp_ns + offset : -1;
  }
};

TEST(CanActuatorOutput, EachTickIsOneBatchOfRawArrayAndDueHeartbeatFrames) {
  FakeClock clk;
  BatchSink sink;
  ch::CanActuatorOutput out(params(), sink, clk, nullptr);
  ASSERT_EQ(out.write(command(300)), OutputStatus::kOk);  // t = 0: heartbeat due
  clk.t += 5'000'000;
  ASSERT_EQ(out.write(command(300)), OutputStatus::kOk);
  EXPECT_EQ(sink.single_sends, 0);
  // RawCommand (12 slots) 4 frames + ArrayCommand (6 servos) 4 frames + NodeStatus 1 frame.
  ASSERT_EQ(sink.batch_sizes.size(), 2u);
  EXPECT_EQ(sink.batch_sizes[0], 9u);
  EXPECT_EQ(sink.batch_sizes[1], 8u);
  const Decoded d = decode_all(sink.frames);
  EXPECT_EQ(d.raw.size(), 2u);
  EXPECT_EQ(d.arr.size(), 2u);
  EXPECT_EQ(d.status.size(), 1u);
  EXPECT_EQ(out.counters().frames_sent.load(), 17u);
  EXPECT_EQ(out.counters().transfers_sent.load(), 5u);
  EXPECT_EQ(out.counters().node_status_sent.load(), 1u);
}

TEST(CanActuatorOutput, RefusalInsideTheBatchDropsThatTransferAndTheLaterOnes) {
  FakeClock clk;
  BatchSink sink;
  sink.refuse_from = 5;  // RawCommand's 4 frames + the first ArrayCommand frame pass
  ch::CanActuatorOutput out(params(), sink, clk, nullptr);
  EXPECT_EQ(out.write(command(300)), OutputStatus::kDropped);
  EXPECT_EQ(out.counters().frames_sent.load(), 5u);
  EXPECT_EQ(out.counters().transfers_sent.load(), 1u);     // RawCommand
  EXPECT_EQ(out.counters().transfers_dropped.load(), 2u);  // ArrayCommand (partial), NodeStatus
  EXPECT_EQ(out.counters().node_status_sent.load(), 0u);
  sink.refusal = ch::TxResult::kLinkDown;
  sink.refuse_from = 0;
  clk.t += 5'000'000;
  EXPECT_EQ(out.write(command(300)), OutputStatus::kBusError);
  EXPECT_EQ(out.counters().transfers_dropped.load(), 4u);
  sink.refuse_from = -1;
  clk.t += 5'000'000;
  EXPECT_EQ(out.write(command(300)), OutputStatus::kOk);
  const Decoded d = decode_all(sink.frames);
  EXPECT_EQ(d.raw.size(), 2u);  // tick 1 and tick 3
  EXPECT_EQ(d.arr.size(), 1u);  // tick 1's partial ArrayCommand never completes
}

TEST(CanActuatorOutput, CommandClockReplacesTheClockRead) {
  CountingClock clk;
  BatchSink sink;
  StampPlusOffset cc;
  cc.offset = 7'000'000'000;
  ch::CanActuatorOutput out(params(), sink, clk, nullptr);
  out.set_command_clock(&cc);
  auto c = command(300);
  c.stamp_ns = 1'000'000'000;  // runtime time 1 s → 8 s on the clock's base
  ASSERT_EQ(out.write(c), OutputStatus::kOk);
  c.stamp_ns += 1'000'000'000;  // one heartbeat period later
  ASSERT_EQ(out.write(c), OutputStatus::kOk);
  EXPECT_EQ(clk.reads, 0);
  const Decoded d = decode_all(sink.frames);
  ASSERT_EQ(d.status.size(), 2u);  // the heartbeat schedule runs on the command's time
  EXPECT_EQ(d.status[1].uptime_sec, 1u);
  c.stamp_ns = 0;  // unstamped: the clock is read
  ASSERT_EQ(out.write(c), OutputStatus::kOk);
  EXPECT_EQ(clk.reads, 1);
}

TEST(CanActuatorOutput, LinkDownIsABusError) {
  FakeClock clk;
  CaptureSink sink;
  sink.refuse_after = 0;
  sink.refusal = ch::TxResult::kLinkDown;
  ch::CanActuatorOutput out(params(), sink, clk, nullptr);
  EXPECT_EQ(out.write(command(300)), OutputStatus::kBusError);
}

TEST(CanActuatorOutput, HeartbeatOncePerPeriodWithUptime) {
  FakeClock clk;
  CaptureSink sink;
  ch::CanActuatorOutput out(params(), sink, clk, nullptr);
  for (int k = 0; k < 601; ++k) {  // 3 s at 200 Hz
    ASSERT_EQ(out.write(command(300)), OutputStatus::kOk);
    clk.t += 5'000'000;
  }
  const Decoded d = decode_all(sink.frames);
  EXPECT_EQ(d.raw.size(), 601u);
  ASSERT_EQ(d.status.size(), 4u);  // t = 0, 1, 2, 3 s
  EXPECT_EQ(d.status[3].uptime_sec, 3u);
  EXPECT_EQ(d.status[0].health, 0);
}

TEST(CanActuatorOutput, WriteNeverTouchesTheHeap) {
  FakeClock clk;
  CaptureSink sink;
  auto p = params();
  ch::ActuatorTelemetry tel(p);
  ch::CanActuatorOutput out(p, sink, clk, &tel);
  const auto c = command(300);
  omav::test::HeapGuard g;
  for (int k = 0; k < 200; ++k) {
    (void)out.write(c);
    clk.t += 5'000'000;
  }
  EXPECT_EQ(g.count(), 0u);
}

// ---- telemetry health ----

namespace {
dc::RxTransfer esc_status_transfer(std::uint8_t index, std::uint32_t errors, std::uint8_t* buf) {
  dc::EscStatus m;
  m.esc_index = index;
  m.error_count = errors;
  m.rpm = 5000;
  const std::size_t n = dc::encode(m, buf, dc::kMaxPayloadBytes);
  return dc::RxTransfer{&dc::kEscStatus, 16, static_cast<std::uint8_t>(10 + index), 0, 0, n, buf};
}
dc::RxTransfer servo_status_transfer(std::uint8_t id, float pos, std::uint8_t* buf) {
  dc::ActuatorStatus m;
  m.actuator_id = id;
  m.position = pos;
  const std::size_t n = dc::encode(m, buf, dc::kMaxPayloadBytes);
  return dc::RxTransfer{&dc::kActuatorStatus, 16, 40, 0, 0, n, buf};
}
void report_all(ch::ActuatorTelemetry& tel, std::int64_t t, std::uint32_t errors = 0, float pos = 0.0f) {
  std::uint8_t buf[dc::kMaxPayloadBytes];
  for (std::uint8_t i = 0; i < 12; ++i) tel.on_transfer(esc_status_transfer(i, errors, buf), t);
  for (std::uint8_t u = 0; u < 6; ++u) tel.on_transfer(servo_status_transfer(static_cast<std::uint8_t>(20 + u), pos, buf), t);
}
}  // namespace

TEST(ActuatorTelemetry, AllReportingIsHealthyAndSilenceTimesOut) {
  auto p = params();
  p.telemetry_required = true;
  ch::ActuatorTelemetry tel(p);
  EXPECT_FALSE(tel.health(0).ok);  // never heard from anyone
  report_all(tel, 1'000'000'000);
  EXPECT_TRUE(tel.health(1'050'000'000).ok);
  const auto h = tel.health(1'200'000'000);  // 200 ms > 100 ms timeout
  EXPECT_FALSE(h.ok);
  EXPECT_EQ(h.escs_silent, 12);
  EXPECT_EQ(h.servos_silent, 6);
  EXPECT_NE(h.faults & ch::kEscSilent, 0u);
}

TEST(ActuatorTelemetry, OneSilentEscIsAFault) {
  auto p = params();
  p.telemetry_required = true;
  ch::ActuatorTelemetry tel(p);
  report_all(tel, 1'000'000'000);
  std::uint8_t buf[dc::kMaxPayloadBytes];
  for (std::uint8_t i = 0; i < 12; ++i)
    if (i != 7) tel.on_transfer(esc_status_transfer(i, 0, buf), 1'150'000'000);
  for (std::uint8_t u = 0; u < 6; ++u) tel.on_transfer(servo_status_transfer(static_cast<std::uint8_t>(20 + u), 0, buf), 1'150'000'000);
  const auto h = tel.health(1'160'000'000);
  EXPECT_EQ(h.escs_silent, 1);
  EXPECT_EQ(h.faults, static_cast<std::uint32_t>(ch::kEscSilent));
}

TEST(ActuatorTelemetry, RisingEscErrorCountIsAFault) {
  auto p = params();
  ch::ActuatorTelemetry tel(p);
  report_all(tel, 1'000'000'000, 100);  // baseline 100
  EXPECT_TRUE(tel.health(1'000'000'000).ok);
  report_all(tel, 1'010'000'000, 110);  // +10 = limit: still ok
  EXPECT_TRUE(tel.health(1'010'000'000).ok);
  report_all(tel, 1'020'000'000, 111);
  const auto h = tel.health(1'020'000'000);
  EXPECT_EQ(h.escs_erroring, 12);
  EXPECT_NE(h.faults & ch::kEscErrors, 0u);
}

TEST(ActuatorTelemetry, TiltOffTrackLongerThanAllowedIsAFault) {
  auto p = params();
  ch::ActuatorTelemetry tel(p);
  for (int u = 0; u < 6; ++u) tel.note_commanded_tilt(u, 1.0);
  report_all(tel, 1'000'000'000, 0, 0.5f);  // 0.5 rad off (> 0.2)
  EXPECT_TRUE(tel.health(1'010'000'000).ok);  // servo may still be slewing
  EXPECT_NEAR(tel.health(1'010'000'000).max_tilt_error_rad, 0.5, 1e-6);
  report_all(tel, 1'600'000'000, 0, 0.5f);
  const auto h = tel.health(1'600'000'000);
  EXPECT_EQ(h.servos_off_track, 6);
  EXPECT_NE(h.faults & ch::kTiltTracking, 0u);
  report_all(tel, 1'610'000'000, 0, 0.95f);  // back on track
  EXPECT_TRUE(tel.health(1'610'000'000).ok);
  EXPECT_NEAR(tel.reported_tilt_rad(2), 0.95, 1e-3);
}

TEST(ActuatorTelemetry, HealthFaultMakesWriteReportABusErrorButStillSends) {
  FakeClock clk;
  CaptureSink sink;
  auto p = params();
  p.telemetry_required = true;
  ch::ActuatorTelemetry tel(p);
  ch::CanActuatorOutput out(p, sink, clk, &tel);
  EXPECT_EQ(out.write(command(300)), OutputStatus::kBusError);  // nobody reported yet
  EXPECT_EQ(sink.frames.size(), 9u);                             // ... frames still went out
  report_all(tel, clk.t);
  clk.t += 5'000'000;
  EXPECT_EQ(out.write(command(300)), OutputStatus::kOk);
}

TEST(ActuatorTelemetry, MalformedStatusIsCounted) {
  ch::ActuatorTelemetry tel(params());
  std::uint8_t buf[3] = {1, 2, 3};
  EXPECT_FALSE(tel.on_transfer(dc::RxTransfer{&dc::kEscStatus, 16, 10, 0, 0, 3, buf}, 0));
  EXPECT_EQ(tel.malformed(), 1u);
}
