#include "drivers/dronecan/transfer.hpp"

#include "drivers/dronecan/can_id.hpp"
#include "drivers/dronecan/transfer_crc.hpp"

namespace omav::drivers::dronecan {

std::size_t make_frames(const TransferHeader& h, const std::uint8_t* payload, std::size_t n,
                        std::int64_t stamp_ns, CanFrame* out, std::size_t max_frames) noexcept {
  if (h.type == nullptr || h.priority > kMaxPriority || h.source_node == 0 ||
      h.source_node > kMaxNodeId || n > h.type->max_payload_bytes || (n > 0 && payload == nullptr))
    return 0;
  const std::size_t count = frames_for_payload(n);
  if (count > max_frames) return 0;
  const std::uint32_t id = message_id(h.priority, h.type->id, h.source_node);
  const auto tid = static_cast<std::uint8_t>(h.transfer_id & kTransferIdMask);

  if (count == 1) {
    CanFrame& f = out[0];
    f = CanFrame{};
    f.id = id;
    f.stamp_ns = stamp_ns;
    for (std::size_t i = 0; i < n; ++i) f.data[i] = payload[i];
    f.data[n] = make_tail(true, true, false, tid);
    f.dlc = static_cast<std::uint8_t>(n + 1);
    return 1;
  }

  const std::uint16_t crc = transfer_crc(h.type->signature, payload, n);
  // The byte stream to cut: CRC low byte, CRC high byte, payload.
  const std::size_t total = n + 2;
  std::size_t pos = 0;
  bool toggle = false;
  for (std::size_t k = 0; k < count; ++k) {
    CanFrame& f = out[k];
    f = CanFrame{};
    f.id = id;
    f.stamp_ns = stamp_ns;
    std::size_t len = 0;
    while (len < 7 && pos < total) {
      std::uint8_t b;
      if (pos == 0) b = static_cast<std::uint8_t>(crc & 0xFFu);
      else if (pos == 1) b = static_cast<std::uint8_t>(crc >> 8);
      else b = payload[pos - 2];
      f.data[len++] = b;
      ++pos;
    }
    f.data[len] = make_tail(k == 0, k + 1 == count, toggle, tid);
    f.dlc = static_cast<std::uint8_t>(len + 1);
    toggle = !toggle;
  }
  return count;
}

}  // namespace omav::drivers::dronecan
