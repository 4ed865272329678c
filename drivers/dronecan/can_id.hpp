#pragma once
// DroneCAN (UAVCAN v0) 29-bit CAN identifier and tail byte (specification, "CAN bus transport
// layer"). Message frame id layout, most significant bit first:
//   bits 28..24  priority (0 highest .. 31 lowest)
//   bits 23..8   message data type id (16 bits)
//   bit  7       service-not-message (0 for messages)
//   bits 6..0    source node id (1..127; 0 = anonymous)
// For service frames (bit 7 = 1): bits 23..16 service type id, bit 15 request-not-response,
// bits 14..8 destination node id.
// Tail byte (last data byte of every frame): bit 7 start of transfer, bit 6 end of transfer,
// bit 5 toggle (0 in the first frame, alternating), bits 4..0 transfer id (mod 32).
// All functions: pure, constexpr/noexcept, no heap.
#include <cstdint>

namespace omav::drivers::dronecan {

inline constexpr std::uint8_t kMaxPriority = 31;
inline constexpr std::uint8_t kMaxNodeId = 127;
inline constexpr std::uint8_t kTransferIdMask = 31;

struct FrameId {
  std::uint8_t priority{0};
  bool service{false};
  std::uint16_t data_type_id{0};   // message type id (or service type id for services)
  std::uint8_t source_node{0};
  bool request{false};             // services only
  std::uint8_t dest_node{0};       // services only
};

/// Identifier of a message frame. Out-of-range fields are masked to their width.
constexpr std::uint32_t message_id(std::uint8_t priority, std::uint16_t data_type_id,
                                   std::uint8_t source_node) noexcept {
  return (static_cast<std::uint32_t>(priority & 0x1Fu) << 24) |
         (static_cast<std::uint32_t>(data_type_id) << 8) |
         static_cast<std::uint32_t>(source_node & 0x7Fu);
}

constexpr FrameId parse_id(std::uint32_t id) noexcept {
  FrameId f;
  f.priority = static_cast<std::uint8_t>((id >> 24) & 0x1Fu);
  f.service = ((id >> 7) & 1u) != 0;
  f.source_node = static_cast<std::uint8_t>(id & 0x7Fu);
  if (f.service) {
    f.data_type_id = static_cast<std::uint16_t>((id >> 16) & 0xFFu);
    f.request = ((id >> 15) & 1u) != 0;
    f.dest_node = static_cast<std::uint8_t>((id >> 8) & 0x7Fu);
  } else {
    f.data_type_id = static_cast<std::uint16_t>((id >> 8) & 0xFFFFu);
  }
  return f;
}

struct TailByte {
  bool start{false};
  bool end{false};
  bool toggle{false};
  std::uint8_t transfer_id{0};
};

constexpr std::uint8_t make_tail(bool start, bool end, bool toggle, std::uint8_t tid) noexcept {
  return static_cast<std::uint8_t>((start ? 0x80u : 0u) | (end ? 0x40u : 0u) |
                                   (toggle ? 0x20u : 0u) | (tid & kTransferIdMask));
}

constexpr TailByte parse_tail(std::uint8_t b) noexcept {
  return TailByte{(b & 0x80u) != 0, (b & 0x40u) != 0, (b & 0x20u) != 0,
                  static_cast<std::uint8_t>(b & kTransferIdMask)};
}

}  // namespace omav::drivers::dronecan
