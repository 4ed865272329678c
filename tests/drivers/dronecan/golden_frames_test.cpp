// Golden frames for every DroneCAN message type omav speaks, derived BY HAND from the
// specification (not from this codec), checked byte for byte in both directions.
//
// Derivation rules used (DroneCAN / UAVCAN v0 specification):
//  * CAN id (message frame): priority<<24 | data_type_id<<8 | 0<<7 | source_node.
//  * Tail byte: start<<7 | end<<6 | toggle<<5 | transfer_id; toggle 0 in the first frame.
//  * Payload bits: fields concatenated, most significant bit of a byte first; an N-bit scalar
//    is its little-endian bytes with the final partial byte carrying the top N mod 8 bits.
//  * float16 = IEEE binary16, little-endian like any 16-bit scalar.
//  * Tail-array optimisation: RawCommand's int14[<=20] and ArrayCommand's Command[<=15] are
//    the last field, elements ≥ 8 bits: no length prefix.
//  * Payload > 7 bytes: multi-frame; byte stream = CRC (low byte first) + payload, cut in 7s;
//    CRC-16-CCITT-FALSE over signature (8 bytes, little-endian) + payload.
// The five CRC values below were computed with an independent bit-serial Python reference
// (register shifted one input bit at a time, poly 0x1021, init 0xFFFF), whose check value for
// "123456789" is 0x29B1; the CRC unit test checks the same check value here.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "drivers/dronecan/can_id.hpp"
#include "drivers/dronecan/messages.hpp"
#include "drivers/dronecan/reassembler.hpp"
#include "drivers/dronecan/transfer.hpp"
#include "drivers/dronecan/transfer_crc.hpp"
#include "tests/support/alloc_counter.hpp"

namespace dc = omav::drivers::dronecan;

namespace {

struct Golden {
  std::uint32_t id;
  std::vector<std::uint8_t> data;
};

std::vector<std::uint8_t> payload_of(const Golden* frames, std::size_t n) {
  // Reassemble the golden frames by hand rules: drop tail bytes, drop CRC if multi-frame.
  std::vector<std::uint8_t> s;
  for (std::size_t i = 0; i < n; ++i)
    s.insert(s.end(), frames[i].data.begin(), frames[i].data.end() - 1);
  if (n > 1) s.erase(s.begin(), s.begin() + 2);
  return s;
}

template <typename Msg>
void expect_frames(const Msg& m, const dc::DataType& type, std::uint8_t prio, std::uint8_t node,
                   std::uint8_t tid, const std::vector<Golden>& golden) {
  std::uint8_t buf[dc::kMaxPayloadBytes];
  const std::size_t n = dc::encode(m, buf, sizeof buf);
  ASSERT_GT(n, 0u);
  dc::CanFrame frames[dc::kMaxFramesPerTransfer];
  const std::size_t k =
      dc::make_frames(dc::TransferHeader{&type, prio, node, tid}, buf, n, 0, frames, dc::kMaxFramesPerTransfer);
  ASSERT_EQ(k, golden.size());
  for (std::size_t i = 0; i < k; ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    EXPECT_EQ(frames[i].id, golden[i].id);
    ASSERT_EQ(frames[i].dlc, golden[i].data.size());
    for (std::size_t j = 0; j < golden[i].data.size(); ++j)
      EXPECT_EQ(frames[i].data[j], golden[i].data[j]) << "byte " << j;
  }
  // And the reassembler turns the golden frames back into the payload.
  dc::Reassembler rx;
  dc::RxTransfer t;
  bool done = false;
  for (std::size_t i = 0; i < golden.size(); ++i) {
    dc::CanFrame f;
    f.id = golden[i].id;
    f.dlc = static_cast<std::uint8_t>(golden[i].data.size());
    for (std::size_t j = 0; j < golden[i].data.size(); ++j) f.data[j] = golden[i].data[j];
    done = rx.accept(f, 1000 + static_cast<std::int64_t>(i), t);
    EXPECT_EQ(done, i + 1 == golden.size());
  }
  ASSERT_TRUE(done);
  EXPECT_EQ(t.type->id, type.id);
  EXPECT_EQ(t.source_node, node);
  EXPECT_EQ(t.priority, prio);
  EXPECT_EQ(t.transfer_id, tid);
  const auto expect_payload = payload_of(golden.data(), golden.size());
  ASSERT_EQ(t.length, expect_payload.size());
  for (std::size_t j = 0; j < t.length; ++j) EXPECT_EQ(t.payload[j], expect_payload[j]);
  EXPECT_EQ(rx.counters().crc_errors, 0u);
}

}  // namespace

TEST(TransferCrc, MatchesTheCcittFalseCheckValue) {
  const char* s = "123456789";
  dc::TransferCrc c;
  c.add(reinterpret_cast<const std::uint8_t*>(s), 9);
  EXPECT_EQ(c.get(), 0x29B1);
}

TEST(CanId, PacksPriorityTypeAndSourceNode) {
  // 24<<24 = 0x18000000, 341 = 0x155 -> 0x15500, node 42 = 0x2A.
  EXPECT_EQ(dc::message_id(24, 341, 42), 0x1801552Au);
  const dc::FrameId f = dc::parse_id(0x1801552Au);
  EXPECT_EQ(f.priority, 24);
  EXPECT_EQ(f.data_type_id, 341);
  EXPECT_EQ(f.source_node, 42);
  EXPECT_FALSE(f.service);
  EXPECT_EQ(dc::make_tail(true, true, false, 5), 0xC5);
}

// NodeStatus {uptime 258 s, health WARNING(1), mode MAINTENANCE(2), sub_mode 3, vendor 0xABCD},
// priority 24, node 42, tid 5. uptime uint32 LE: 02 01 00 00; then health 01, mode 010,
// sub_mode 011 -> 0101_0011 = 0x53; vendor uint16 LE: CD AB. 7 bytes: single frame, tail
// start|end|tid5 = 0xC5.  => 1801552A#0201000053CDABC5
TEST(GoldenFrames, NodeStatusIsOneFrame) {
  dc::NodeStatus m{258, 1, 2, 3, 0xABCD};
  expect_frames(m, dc::kNodeStatus, 24, 42, 5,
                {{0x1801552Au, {0x02, 0x01, 0x00, 0x00, 0x53, 0xCD, 0xAB, 0xC5}}});
}

// RawCommand for 12 ESCs {0, 1, -1, 8191, -8192, 100, 200, 300, 400, 500, 1000, 4096},
// priority 4, node 10, tid 7; id = 4<<24 | 1030(0x406)<<8 | 10 = 0x0404060A.
// Each int14 = low byte (8 bits) then bits 13..8 (6 bits); -1 = 0x3FFF, -8192 = 0x2000:
//   0:00000000 000000  1:00000001 000000  -1:11111111 111111  8191:11111111 011111
//   -8192:00000000 100000  100:01100100 000000  200:11001000 000000  300:00101100 000001
//   400:10010000 000001  500:11110100 000001  1000:11101000 000011  4096:00000000 010000
// Regrouped in 8s (168 bits = 21 bytes, no padding):
//   00 00 04 0F FF FF DF 00 81 90 0C 80 0B 01 90 07 D0 1E 80 C0 10
// CRC(sig 0x217F5C87D7EC951D LE + payload) = 0x1063 -> stream 63 10 + payload = 23 bytes:
// 4 frames of 7,7,7,2 bytes + tails 0x87 (start,t0,tid7), 0x27 (t1), 0x07 (t0), 0x67 (end,t1).
TEST(GoldenFrames, EscRawCommandForTwelveEscsIsFourFrames) {
  dc::RawCommand m;
  m.n = 12;
  const std::int16_t v[12] = {0, 1, -1, 8191, -8192, 100, 200, 300, 400, 500, 1000, 4096};
  for (int i = 0; i < 12; ++i) m.cmd[static_cast<std::size_t>(i)] = v[i];
  const std::uint32_t id = 0x0404060Au;
  expect_frames(m, dc::kEscRawCommand, 4, 10, 7,
                {{id, {0x63, 0x10, 0x00, 0x00, 0x04, 0x0F, 0xFF, 0x87}},
                 {id, {0xFF, 0xDF, 0x00, 0x81, 0x90, 0x0C, 0x80, 0x27}},
                 {id, {0x0B, 0x01, 0x90, 0x07, 0xD0, 0x1E, 0x80, 0x07}},
                 {id, {0xC0, 0x10, 0x67}}});
}

// ArrayCommand for 6 servos, ids 0..5, command_type POSITION(1), values (exact in float16)
// 0.0=0x0000 0.5=0x3800 -0.5=0xB800 1.0=0x3C00 -1.5=0xBE00 0.25=0x3400; priority 5, node 10,
// tid 0; id = 5<<24 | 1010(0x3F2)<<8 | 10 = 0x0503F20A. Each Command = id, type, f16 LE:
//   00 01 00 00 | 01 01 00 38 | 02 01 00 B8 | 03 01 00 3C | 04 01 00 BE | 05 01 00 34
// CRC(sig 0xD8A7486238EC3AF3 LE + payload) = 0x477C -> 26-byte stream, frames 7,7,7,5,
// tails 0x80, 0x20, 0x00, 0x60.
TEST(GoldenFrames, ActuatorArrayCommandForSixServosIsFourFrames) {
  dc::ArrayCommand m;
  m.n = 6;
  const float v[6] = {0.0f, 0.5f, -0.5f, 1.0f, -1.5f, 0.25f};
  for (int i = 0; i < 6; ++i)
    m.commands[static_cast<std::size_t>(i)] = {static_cast<std::uint8_t>(i), 1, v[i]};
  const std::uint32_t id = 0x0503F20Au;
  expect_frames(m, dc::kActuatorArrayCommand, 5, 10, 0,
                {{id, {0x7C, 0x47, 0x00, 0x01, 0x00, 0x00, 0x01, 0x80}},
                 {id, {0x01, 0x00, 0x38, 0x02, 0x01, 0x00, 0xB8, 0x20}},
                 {id, {0x03, 0x01, 0x00, 0x3C, 0x04, 0x01, 0x00, 0x00}},
                 {id, {0xBE, 0x05, 0x01, 0x00, 0x34, 0x60}}});
}

// esc.Status {error_count 3, 16.0 V (0x4C00), 2.5 A (0x4100), 300 K (0x5CB0: 2^8*1.171875),
// rpm -1000, power 50 %, index 7}, priority 16, node 20, tid 31; id = 0x10040A14.
// uint32 LE 03 00 00 00; f16s 00 4C, 00 41, B0 5C; int18 -1000 = 0x3FC18: bytes 18 FC then
// top bits 11; uint7 50 = 0110010; uint5 7 = 00111 -> 11011001 00011100 = D9 1C.
// Payload (110 bits -> 14 bytes): 03 00 00 00 00 4C 00 41 B0 5C 18 FC D9 1C.
// CRC(sig 0xA9AF28AEA2FBB254) = 0xB543 -> 16-byte stream, frames 7,7,2, tails 0x9F, 0x3F, 0x5F.
TEST(GoldenFrames, EscStatusIsThreeFrames) {
  dc::EscStatus m{3, 16.0f, 2.5f, 300.0f, -1000, 50, 7};
  const std::uint32_t id = 0x10040A14u;
  expect_frames(m, dc::kEscStatus, 16, 20, 31,
                {{id, {0x43, 0xB5, 0x03, 0x00, 0x00, 0x00, 0x00, 0x9F}},
                 {id, {0x4C, 0x00, 0x41, 0xB0, 0x5C, 0x18, 0xFC, 0x3F}},
                 {id, {0xD9, 0x1C, 0x5F}}});
  dc::EscStatus d;
  const std::uint8_t p[14] = {0x03, 0, 0, 0, 0x00, 0x4C, 0x00, 0x41, 0xB0, 0x5C, 0x18, 0xFC, 0xD9, 0x1C};
  ASSERT_TRUE(dc::decode(p, 14, d));
  EXPECT_EQ(d.error_count, 3u);
  EXPECT_EQ(d.voltage_V, 16.0f);
  EXPECT_EQ(d.current_A, 2.5f);
  EXPECT_EQ(d.temperature_K, 300.0f);
  EXPECT_EQ(d.rpm, -1000);
  EXPECT_EQ(d.power_rating_pct, 50);
  EXPECT_EQ(d.esc_index, 7);
}

// actuator.Status {id 3, position 0.5 (0x3800), force -2.0 (0xC000), speed 1.0 (0x3C00),
// power unknown 127}, priority 16, node 30, tid 1; id = 16<<24 | 1011(0x3F3)<<8 | 30 =
// 0x1003F31E. Payload: 03 | 00 38 | 00 C0 | 00 3C | void1 + 1111111 = 7F (8 bytes ->
// multi-frame). CRC(sig 0x5E9BBA44FAF1EA04) = 0xAC4E -> frames 7,3, tails 0x81, 0x61.
TEST(GoldenFrames, ActuatorStatusIsTwoFrames) {
  dc::ActuatorStatus m{3, 0.5f, -2.0f, 1.0f, 127};
  const std::uint32_t id = 0x1003F31Eu;
  expect_frames(m, dc::kActuatorStatus, 16, 30, 1,
                {{id, {0x4E, 0xAC, 0x03, 0x00, 0x38, 0x00, 0xC0, 0x81}},
                 {id, {0x00, 0x3C, 0x7F, 0x61}}});
  dc::ActuatorStatus d;
  const std::uint8_t p[8] = {0x03, 0x00, 0x38, 0x00, 0xC0, 0x00, 0x3C, 0x7F};
  ASSERT_TRUE(dc::decode(p, 8, d));
  EXPECT_EQ(d.actuator_id, 3);
  EXPECT_EQ(d.position, 0.5f);
  EXPECT_EQ(d.force, -2.0f);
  EXPECT_EQ(d.speed, 1.0f);
  EXPECT_EQ(d.power_rating_pct, 127);
}

TEST(GoldenFrames, CommandDecodersInvertTheHandDerivedPayloads) {
  const std::uint8_t raw[21] = {0x00, 0x00, 0x04, 0x0F, 0xFF, 0xFF, 0xDF, 0x00, 0x81, 0x90, 0x0C,
                                0x80, 0x0B, 0x01, 0x90, 0x07, 0xD0, 0x1E, 0x80, 0xC0, 0x10};
  dc::RawCommand r;
  ASSERT_TRUE(dc::decode(raw, 21, r));
  ASSERT_EQ(r.n, 12);
  const std::int16_t v[12] = {0, 1, -1, 8191, -8192, 100, 200, 300, 400, 500, 1000, 4096};
  for (int i = 0; i < 12; ++i) EXPECT_EQ(r.cmd[static_cast<std::size_t>(i)], v[i]);
  const std::uint8_t arr[8] = {0x04, 0x01, 0x00, 0xBE, 0x05, 0x01, 0x00, 0x34};
  dc::ArrayCommand a;
  ASSERT_TRUE(dc::decode(arr, 8, a));
  ASSERT_EQ(a.n, 2);
  EXPECT_EQ(a.commands[0].actuator_id, 4);
  EXPECT_EQ(a.commands[0].command_value, -1.5f);
  EXPECT_EQ(a.commands[1].command_value, 0.25f);
}

TEST(GoldenFrames, EncodingTwelveEscsAndSixServosDoesNotTouchTheHeap) {
  dc::RawCommand m;
  m.n = 12;
  dc::ArrayCommand a;
  a.n = 6;
  std::uint8_t buf[dc::kMaxPayloadBytes];
  dc::CanFrame frames[dc::kMaxFramesPerTransfer];
  dc::Reassembler rx;
  dc::RxTransfer t;
  omav::test::HeapGuard g;
  std::size_t n = dc::encode(m, buf, sizeof buf);
  std::size_t k = dc::make_frames({&dc::kEscRawCommand, 4, 10, 0}, buf, n, 0, frames, 10);
  for (std::size_t i = 0; i < k; ++i) (void)rx.accept(frames[i], 1, t);
  n = dc::encode(a, buf, sizeof buf);
  k = dc::make_frames({&dc::kActuatorArrayCommand, 4, 10, 0}, buf, n, 0, frames, 10);
  for (std::size_t i = 0; i < k; ++i) (void)rx.accept(frames[i], 1, t);
  EXPECT_EQ(g.count(), 0u);
  EXPECT_EQ(rx.counters().transfers, 2u);
}
