// Reassembler session table (issue 15): sized for a full OMAV bus plus margin, recycled by
// age (least recently used among sessions idle for longer than the timeout), no_session
// counted only when every session was heard within the timeout.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "drivers/dronecan/messages.hpp"
#include "drivers/dronecan/reassembler.hpp"
#include "drivers/dronecan/transfer.hpp"

namespace dc = omav::drivers::dronecan;

namespace {
constexpr std::int64_t kMs = 1'000'000;

struct Transfer {
  dc::CanFrame f[dc::kMaxFramesPerTransfer];
  std::size_t n{0};
};

// One transfer of type k (0 esc-raw 12 ESCs: 4 frames, 1 actuator-array 6 servos: 4 frames,
// 2 node-status: 1 frame, 3 esc-status: 3 frames, 4 actuator-status: 2 frames).
Transfer make(int k, std::uint8_t node, std::uint8_t tid) {
  std::uint8_t buf[dc::kMaxPayloadBytes];
  std::size_t n = 0;
  const dc::DataType* t = nullptr;
  switch (k) {
    case 0: {
      dc::RawCommand m;
      m.n = 12;
      for (int i = 0; i < 12; ++i) m.cmd[static_cast<std::size_t>(i)] = static_cast<std::int16_t>(100 * i + node);
      n = dc::encode(m, buf, sizeof buf);
      t = &dc::kEscRawCommand;
      break;
    }
    case 1: {
      dc::ArrayCommand m;
      m.n = 6;
      for (int i = 0; i < 6; ++i) m.commands[static_cast<std::size_t>(i)] = {static_cast<std::uint8_t>(i), 1, 0.25f};
      n = dc::encode(m, buf, sizeof buf);
      t = &dc::kActuatorArrayCommand;
      break;
    }
    case 2: {
      dc::NodeStatus m;
      m.uptime_sec = node;
      n = dc::encode(m, buf, sizeof buf);
      t = &dc::kNodeStatus;
      break;
    }
    case 3: {
      dc::EscStatus m;
      m.rpm = 1000 + node;
      m.voltage_V = 16.0f;
      n = dc::encode(m, buf, sizeof buf);
      t = &dc::kEscStatus;
      break;
    }
    default: {
      dc::ActuatorStatus m;
      m.actuator_id = node;
      m.position = 0.5f;
      n = dc::encode(m, buf, sizeof buf);
      t = &dc::kActuatorStatus;
      break;
    }
  }
  Transfer tr;
  tr.n = dc::make_frames({t, 16, node, tid}, buf, n, 0, tr.f, dc::kMaxFramesPerTransfer);
  return tr;
}

std::uint64_t errors(const dc::RxCounters& c) {
  return c.crc_errors + c.toggle_errors + c.malformed + c.missed_start + c.interrupted + c.timeouts + c.duplicates;
}
}  // namespace

// The case of issue 15: 127 nodes × 5 types, one transfer every 1 ms (all frames of a transfer
// at its millisecond), 3 rounds = 1905 transfers, 100 ms timeout. Measured with this test: 48
// slots recycled after 10 timeouts (the old table) 144 decoded, 4929 no_session; 48 slots
// recycled by age 912. 128 slots recycled by age: all 1905 decode, no no_session.
TEST(ReassemblerSessions, AHundredTwentySevenNodesTimesFiveTypesAtOneMsAllDecode) {
  dc::Reassembler rx(100 * kMs);
  std::int64_t t = 0;
  std::uint64_t decoded = 0;
  for (std::uint8_t round = 0; round < 3; ++round)
    for (int node = 1; node <= 127; ++node)
      for (int k = 0; k < 5; ++k) {
        const Transfer tr = make(k, static_cast<std::uint8_t>(node), round);
        dc::RxTransfer out;
        for (std::size_t i = 0; i < tr.n; ++i) decoded += rx.accept(tr.f[i], t, out) ? 1u : 0u;
        t += kMs;
      }
  EXPECT_EQ(decoded, 1905u);
  EXPECT_EQ(rx.counters().no_session, 0u);
  EXPECT_EQ(errors(rx.counters()), 0u);
}

// Every subject of a full OMAV bus plus 17 more nodes sending all 5 types (124 subjects), all
// multi-frame transfers in progress at once (frames interleaved round-robin), 200 cycles
// 5 ms apart: everything decodes (the old 48-slot table: 9600 of 24800).
TEST(ReassemblerSessions, EveryConcurrentSessionOfAFullOmavBusDecodes) {
  struct Subject {
    int k;
    std::uint8_t node;
  };
  std::vector<Subject> subjects;
  for (int k : {0, 1, 2}) subjects.push_back({k, 100});  // our node: RawCommand, ArrayCommand, NodeStatus
  for (std::uint8_t e = 10; e < 22; ++e) {                // 12 ESCs
    subjects.push_back({3, e});
    subjects.push_back({2, e});
  }
  for (std::uint8_t s = 40; s < 46; ++s) {  // 6 servos
    subjects.push_back({4, s});
    subjects.push_back({2, s});
  }
  for (std::uint8_t o = 60; o < 77; ++o)  // 17 other nodes, every type
    for (int k = 0; k < 5; ++k) subjects.push_back({k, o});
  ASSERT_EQ(subjects.size(), 124u);
  dc::Reassembler rx(100 * kMs);
  std::uint64_t decoded = 0;
  for (int cycle = 0; cycle < 200; ++cycle) {
    std::vector<Transfer> trs;
    for (const auto& s : subjects) trs.push_back(make(s.k, s.node, static_cast<std::uint8_t>(cycle & 31)));
    const std::int64_t t = cycle * 5 * kMs;
    dc::RxTransfer out;
    for (std::size_t i = 0; i < dc::kMaxFramesPerTransfer; ++i)
      for (const auto& tr : trs)
        if (i < tr.n) decoded += rx.accept(tr.f[i], t + static_cast<std::int64_t>(i), out) ? 1u : 0u;
  }
  EXPECT_EQ(decoded, 124u * 200u);
  EXPECT_EQ(rx.counters().no_session, 0u);
  EXPECT_EQ(errors(rx.counters()), 0u);
  EXPECT_EQ(rx.counters().tid_gaps, 0u);
}

// A full table of sessions all heard within the timeout: a new subject is dropped and counted;
// once the oldest has been idle for longer than the timeout, the new subject takes its slot.
TEST(ReassemblerSessions, AFullTableOfFreshSessionsCountsNoSessionUntilOneIsIdle) {
  dc::Reassembler rx(100 * kMs);
  dc::RxTransfer out;
  std::size_t filled = 0;
  for (int node = 1; node <= 127 && filled < dc::Reassembler::kMaxSessions; ++node, ++filled)
    ASSERT_TRUE(rx.accept(make(2, static_cast<std::uint8_t>(node), 0).f[0], static_cast<std::int64_t>(filled) * kMs, out));
  for (int node = 1; filled < dc::Reassembler::kMaxSessions; ++node, ++filled) {  // esc-status: 3 frames
    const Transfer tr = make(3, static_cast<std::uint8_t>(node), 0);
    for (std::size_t i = 0; i < tr.n; ++i) (void)rx.accept(tr.f[i], static_cast<std::int64_t>(filled) * kMs, out);
  }
  ASSERT_EQ(rx.counters().transfers, dc::Reassembler::kMaxSessions);
  const Transfer fresh = make(4, 99, 0);  // actuator-status of node 99: a new subject
  const std::int64_t t_first = 0;          // node 1's node-status, the oldest session
  std::uint64_t done = 0;
  for (std::size_t i = 0; i < fresh.n; ++i) done += rx.accept(fresh.f[i], t_first + 100 * kMs, out) ? 1u : 0u;
  EXPECT_EQ(done, 0u);
  EXPECT_EQ(rx.counters().no_session, fresh.n) << "oldest idle exactly the timeout: not yet recyclable";
  for (std::size_t i = 0; i < fresh.n; ++i) done += rx.accept(fresh.f[i], t_first + 100 * kMs + 1, out) ? 1u : 0u;
  EXPECT_EQ(done, 1u);
  EXPECT_EQ(rx.counters().no_session, fresh.n);
}

// Recycling takes the least recently heard idle session, not the first one in the table:
// node-status sessions are created in table order newest-first (node 1 last heard at 12.6 ms,
// node 127 at 0), the last slot by node 1's esc-status at 50 ms. A new subject at 150 ms must
// take node 127's slot: node 1's node-status session then still exists (a skipped transfer id
// counts a gap) and node 127's history is gone (no gap).
TEST(ReassemblerSessions, RecyclingTakesTheLeastRecentlyUsedIdleSession) {
  static_assert(dc::Reassembler::kMaxSessions == 128, "127 node-status sessions + 1 esc-status fill the table");
  dc::Reassembler rx(100 * kMs);
  dc::RxTransfer out;
  for (int node = 1; node <= 127; ++node)
    ASSERT_TRUE(rx.accept(make(2, static_cast<std::uint8_t>(node), 0).f[0], (127 - node) * kMs / 10, out));
  const auto feed = [&](const Transfer& tr, std::int64_t t) {
    bool done = false;
    for (std::size_t i = 0; i < tr.n; ++i) done = rx.accept(tr.f[i], t, out) || done;
    return done;
  };
  ASSERT_TRUE(feed(make(3, 1, 0), 50 * kMs));
  EXPECT_TRUE(feed(make(4, 99, 0), 150 * kMs)) << "a session idle > 100 ms is recycled";
  EXPECT_EQ(rx.counters().no_session, 0u);
  EXPECT_TRUE(feed(make(2, 1, 2), 151 * kMs));
  EXPECT_EQ(rx.counters().tid_gaps, 1u) << "node 1 (not the least recently used) kept its session";
  EXPECT_TRUE(feed(make(2, 127, 2), 152 * kMs));
  EXPECT_EQ(rx.counters().tid_gaps, 1u) << "node 127 (least recently used) was recycled";
  EXPECT_TRUE(feed(make(3, 1, 2), 153 * kMs));
  EXPECT_EQ(rx.counters().tid_gaps, 2u) << "node 1's esc-status (heard at 50 ms) kept its session";
  EXPECT_EQ(rx.counters().no_session, 0u);
}
