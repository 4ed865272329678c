// libFuzzer target over the DroneCAN receive path (reassembler + every decoder) and the
// encode -> frames -> reassemble -> decode round trip. Built with clang++ and
// -fsanitize=fuzzer,address,undefined by tests.cmake; ctest runs it for a bounded time.
// Input layout: byte 0 selects the mode; the rest is either a frame sequence (mode even:
// 14 bytes per frame = 4 id, 1 dlc, 8 data, 1 time step in ms) or message fields (mode odd).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "drivers/dronecan/messages.hpp"
#include "drivers/dronecan/reassembler.hpp"
#include "drivers/dronecan/transfer.hpp"

namespace dc = omav::drivers::dronecan;

namespace {

bool same(float a, float b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

template <typename M>
void check_reencode(const std::uint8_t* p, std::size_t n) {
  M m;
  if (!dc::decode(p, n, m)) return;
  std::uint8_t buf[dc::kMaxPayloadBytes];
  const std::size_t k = dc::encode(m, buf, sizeof buf);
  if (k == 0) return;  // e.g. esc_index is 5 bits on the wire: cannot fail to re-encode
  M m2;
  if (!dc::decode(buf, k, m2)) std::abort();
  std::uint8_t buf2[dc::kMaxPayloadBytes];
  if (dc::encode(m2, buf2, sizeof buf2) != k || std::memcmp(buf, buf2, k) != 0) std::abort();
}

void decode_any(const dc::RxTransfer& t) {
  switch (t.type->id) {
    case dc::kEscRawCommand.id: check_reencode<dc::RawCommand>(t.payload, t.length); break;
    case dc::kActuatorArrayCommand.id: check_reencode<dc::ArrayCommand>(t.payload, t.length); break;
    case dc::kNodeStatus.id: check_reencode<dc::NodeStatus>(t.payload, t.length); break;
    case dc::kEscStatus.id: check_reencode<dc::EscStatus>(t.payload, t.length); break;
    case dc::kActuatorStatus.id: check_reencode<dc::ActuatorStatus>(t.payload, t.length); break;
    default: std::abort();
  }
}

void fuzz_frames(const std::uint8_t* d, std::size_t n) {
  dc::Reassembler rx(50'000'000);
  std::int64_t now = 0;
  dc::RxTransfer t;
  while (n >= 14) {
    dc::CanFrame f;
    std::uint32_t id;
    std::memcpy(&id, d, 4);
    // Bias ids towards the subscribed types so the fuzzer reaches deep states quickly.
    static const std::uint16_t kIds[] = {1030, 1010, 341, 1034, 1011};
    if ((id & 0x80000000u) != 0) id = (id & 0x1F00007Fu) | (std::uint32_t{kIds[(id >> 8) % 5]} << 8);
    f.id = id & 0x3FFFFFFFu;  // sometimes beyond 29 bits: must be rejected
    f.dlc = static_cast<std::uint8_t>(d[4] % 10);  // 0..9: 0 and 9 must be rejected
    std::memcpy(f.data.data(), d + 5, 8);
    now += d[13] * 1'000'000;
    if (rx.accept(f, now, t)) {
      if (t.length > t.type->max_payload_bytes) std::abort();
      decode_any(t);
    }
    d += 14;
    n -= 14;
  }
  const dc::RxCounters& c = rx.counters();
  if (c.transfers > c.frames) std::abort();
}

void fuzz_roundtrip(const std::uint8_t* d, std::size_t n) {
  if (n < 3) return;
  const std::uint8_t tid = d[0] & 31u, node = static_cast<std::uint8_t>(1 + d[1] % 127);
  d += 2;
  n -= 2;
  dc::RawCommand m;
  m.n = static_cast<int>(std::min<std::size_t>(n / 2, 20));
  for (int i = 0; i < m.n; ++i) {
    std::int16_t v;
    std::memcpy(&v, d + 2 * i, 2);
    m.cmd[static_cast<std::size_t>(i)] = v;
  }
  std::uint8_t buf[dc::kMaxPayloadBytes];
  const std::size_t k = dc::encode(m, buf, sizeof buf);
  dc::CanFrame fr[dc::kMaxFramesPerTransfer];
  const std::size_t nf = dc::make_frames({&dc::kEscRawCommand, 3, node, tid}, buf, k, 0, fr, dc::kMaxFramesPerTransfer);
  if (nf == 0) std::abort();
  dc::Reassembler rx;
  dc::RxTransfer t;
  bool done = false;
  for (std::size_t i = 0; i < nf; ++i) done = rx.accept(fr[i], 1, t);
  if (!done) std::abort();
  dc::RawCommand out;
  if (!dc::decode(t.payload, t.length, out) || out.n != m.n) std::abort();
  for (int i = 0; i < m.n; ++i) {
    const auto in = m.cmd[static_cast<std::size_t>(i)];
    const std::int16_t sat = in < -8192 ? -8192 : (in > 8191 ? 8191 : in);
    if (out.cmd[static_cast<std::size_t>(i)] != sat) std::abort();
  }
  (void)same;
  // Mutated replay: the remaining bytes flip bits, drop, repeat or truncate frames of this
  // valid transfer. Asserted: the reassembler never crashes and never returns more than the
  // type's payload; a replay with nothing changed completes exactly once with the original
  // payload; one with repeated frames at most once (a duplicate is never delivered twice)
  // and never with a corrupted payload; and a single-bit flip in a payload byte of a multi-frame transfer is
  // caught by its CRC (CRC-16-CCITT detects every single-bit error): if such a replay
  // completes at all, it returns the original payload (the flip hit a byte beyond the
  // frame's length), never a corrupted one. Single-frame transfers carry no CRC, so a flip
  // there may legitimately decode to a different payload.
  dc::Reassembler rx2;
  const std::size_t used = static_cast<std::size_t>(2 * m.n);
  const std::uint8_t* mut = d + used;
  std::size_t nm = n > used ? n - used : 0;
  int flips = 0, damaging = 0, repeats = 0, completed = 0;
  bool corrupt = false;
  auto take = [&](const dc::CanFrame& f) {
    if (!rx2.accept(f, 2, t)) return;
    ++completed;
    if (t.length > t.type->max_payload_bytes) std::abort();
    if (t.length != k || std::memcmp(t.payload, buf, k) != 0) corrupt = true;
  };
  for (std::size_t i = 0; i < nf; ++i) {
    dc::CanFrame f = fr[i];
    if (nm >= 2) {
      const std::uint8_t op = mut[0], arg = mut[1];
      mut += 2;
      nm -= 2;
      switch (op % 5) {
        case 0: break;
        case 1: {
          const std::size_t byte = arg % 8u;
          f.data[byte] = static_cast<std::uint8_t>(f.data[byte] ^ (1u << ((arg >> 3) % 8u)));
          if (byte + 1 < f.dlc) ++flips;  // a payload (or CRC) byte, not the tail byte
          else ++damaging;
          break;
        }
        case 2: ++damaging; continue;  // drop
        case 3:
          f.dlc = static_cast<std::uint8_t>(arg % 9);
          ++damaging;
          break;
        case 4:  // repeat
          ++repeats;
          take(f);
          break;
      }
    }
    take(f);
  }
  if (flips == 0 && damaging == 0 && repeats == 0 && (completed != 1 || corrupt)) std::abort();
  if (flips == 0 && damaging == 0 && (completed > 1 || corrupt)) std::abort();
  if (nf > 1 && flips == 1 && damaging == 0 && corrupt) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  if ((data[0] & 1u) == 0) fuzz_frames(data + 1, size - 1);
  else fuzz_roundtrip(data + 1, size - 1);
  return 0;
}
